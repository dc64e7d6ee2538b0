/* Virtual pin bus: hal_pulse.h and hal_capture.h for platforms without pins (QEMU, host),
 * plus their counterpart hal_vpin.h for the virtual ASCU or a recorder. The same queues and
 * accounting as the board's drivers, so the application cannot tell the difference. */
#include "hal/hal_capture.h"
#include "hal/hal_pulse.h"
#include "hal/hal_time.h"
#include "hal/hal_vpin.h"
#include "hal/common/hal_internal.h"
#include "hal/common/capture_take.h"
#include "hal/common/ring.h"

#include <stddef.h>
#include <string.h>

/* The pin's timeline: the emission ticks of the last VPIN_HIST level changes (each one flips
 * the level), so a stop can take back those not emitted yet (an output never has more than
 * its queue's HAL_PULSE_QUEUE pending) and still show the last HAL_PULSE_QUEUE emitted. The
 * ring holds twice that: the newest change that left the timeline is still in it (a stop that
 * takes back every change shows its tick), so an edge only writes its own entry. */
#define VPIN_HIST (2u * HAL_PULSE_QUEUE)
#define VPIN_RING (2u * VPIN_HIST)
typedef struct {
    hal_vpin_edge_t queue[HAL_PULSE_QUEUE]; /* first: an entry is at o + index x 16, one add */
    hal_ring_t ring;
    hal_vpin_pin_t pin;
    hal_pulse_stats_t stats; /* its pushed read as pin.edges - unpushed (hal_pulse_stats) */
    uint32_t unpushed;       /* level changes not pushed (hal_pulse_set_level's) less those a
                                stop took back: pin.edges less the pushes accepted */
    uint64_t hist[VPIN_RING];
    uint32_t hist_lo;       /* the timeline holds changes hist_lo .. pin.edges - 1, the last
                               VPIN_HIST of them at most (hist_count()); pin.last_tick is that
                               of the newest, read from it (last_tick()) */
} vout_t;

static vout_t vout[HAL_PULSE_MAX];
/* Each sensor signal's output (hal_pulse.h), for a step's edges: one load per edge. */
#define OUT_OF(s) &vout[HAL_PULSE_OF_SIGNAL(s)]
static vout_t *const vout_of_signal[HAL_PULSE_MAX] = {OUT_OF(0u), OUT_OF(1u), OUT_OF(2u),
                                                      OUT_OF(3u), OUT_OF(4u), OUT_OF(5u),
                                                      OUT_OF(6u), OUT_OF(7u)};
#undef OUT_OF
_Static_assert(HAL_PULSE_MAX == 8u, "vout_of_signal lists HAL_PULSE_MAX signals");
static bool vattached;

/* The capture queue, with what a take reads in one place (one base address). As the board's
 * capture interrupts (hal_capture.h): a line whose event found the queue full takes no events
 * until half the queue is free again (`masked`, bit per line), then one with its last edge's
 * level. */
static struct {
    hal_capture_event_t queue[HAL_CAPTURE_QUEUE];
    hal_ring_t ring;
    uint32_t masked;
} cap;
static hal_capture_stats_t cap_stats;
static uint8_t cap_level[HAL_CAPTURE_MAX];
static uint64_t cap_masked_tick[HAL_CAPTURE_MAX];
static bool vpin_ready;

/* No asynchronous line source on this platform (QEMU has one: hal/qemu/linesrc.c). */
__attribute__((weak)) void hal_plat_capture_service(void) {}

static void vpin_init_once(void)
{
    if (!vpin_ready) {
        hal_pulse_reset();
        hal_ring_init(&cap.ring, HAL_CAPTURE_QUEUE);
        vpin_ready = true;
    }
}

unsigned hal_pulse_count(void) { return HAL_PULSE_MAX; }

uint32_t hal_pulse_latency_ticks(void)
{
    return HAL_PULSE_LATENCY_STEPS * hal_step_period_ticks();
}

/* A code-generation hint (GCC, Clang; C11 does not need it): the pointer is taken as it is,
 * so the fields are addressed from it rather than rebuilt from the array's base per access. */
#if defined(__GNUC__)
#define OPAQUE(p) __asm__("" : "+r"(p))
#else
#define OPAQUE(p) ((void)0)
#endif

/* Changes in the timeline. */
static uint32_t hist_count(const vout_t *o)
{
    const uint32_t n = o->pin.edges - o->hist_lo;
    return n < VPIN_HIST ? n : VPIN_HIST;
}

/* Emission tick of the newest change left (in the timeline or, all taken back, just out of
 * it); 0 if none since hal_pulse_begin(). */
static uint64_t last_tick(const vout_t *o)
{
    return o->pin.edges != 0u ? o->hist[(o->pin.edges - 1u) % VPIN_RING] : 0u;
}

/* A level change on the pin's timeline at emission tick t, to level (the pin's level
 * flipped: the caller compared them). */
static void change_to(vout_t *o, uint64_t t, uint8_t level)
{
    const uint32_t edges = o->pin.edges; /* read first: the 64-bit store could alias it */
    /* the entry's address from its offset in o: one add, the array's offset in the store */
    char *at = (char *)o + (size_t)(edges % VPIN_RING) * sizeof o->hist[0];
    OPAQUE(at);
    *(uint64_t *)(void *)(at + offsetof(vout_t, hist)) = t;
    o->pin.level = level;
    o->pin.edges = edges + 1u;
}

/* An edge of output o to level lv at emission tick emit: no set-up check (a ring is only used
 * once hal_vpin_attach() has set it up; before that the bus is a sink). The producer's own
 * head is read once: only this side writes it. */
static inline bool push(vout_t *o, uint64_t emit, uint8_t lv, bool attached)
{
    OPAQUE(o);
    if (lv == o->pin.level) {
        o->stats.redundant++;
        return true;
    }
    hal_ring_t *r = &o->ring;
    uint32_t head = 0u;
    if (attached) {
        head = r->head;
        if (head - r->tail >= HAL_PULSE_QUEUE) {
            o->stats.dropped++;
            return false;
        }
    }
    change_to(o, emit, lv); /* counted in stats.pushed: pin.edges - unpushed */
    if (attached) {
        /* the entry's index is the output's from hal_pulse_reset() on */
        hal_vpin_edge_t *e = &o->queue[head % HAL_PULSE_QUEUE];
        OPAQUE(e);
        e->tick = emit;
        e->level = lv;
        HAL_RING_BARRIER();
        r->head = head + 1u; /* last: the barrier makes what follows read memory again */
    }
    return true;
}

bool hal_pulse_push(unsigned out, uint64_t tick, bool level)
{
    return out < HAL_PULSE_MAX && push(&vout[out], tick + hal_pulse_latency_ticks(),
                                       (uint8_t)level, vattached);
}

/* The edges[0..n) with or without a consumer; the number refused. */
static inline unsigned push_edges(const hal_pulse_edge_t *edges, unsigned n, bool attached)
{
    const uint32_t latency = hal_pulse_latency_ticks();
    unsigned refused = 0u;
    for (const hal_pulse_edge_t *e = edges, *end = edges + n; e != end; e++) {
        const unsigned signal = e->signal;
        if (signal >= HAL_PULSE_MAX ||
            !push(vout_of_signal[signal], e->tick + latency, e->level & 1u, attached)) {
            refused++;
        }
    }
    return refused;
}

/* Called for every step with edges: a loop of its own for each case of the consumer. */
unsigned hal_pulse_push_edges(const hal_pulse_edge_t *edges, unsigned n)
{
    return vattached ? push_edges(edges, n, true) : push_edges(edges, n, false);
}

void hal_pulse_set_open(unsigned out, bool open)
{
    vpin_init_once();
    if (out < HAL_PULSE_MAX) {
        vout[out].pin.open = (uint8_t)open;
    }
}

bool hal_pulse_is_open(unsigned out)
{
    return out < HAL_PULSE_MAX && vout[out].pin.open != 0u;
}

void hal_pulse_reset(void)
{
    memset(vout, 0, sizeof vout);
    for (unsigned i = 0; i < HAL_PULSE_MAX; i++) {
        hal_ring_init(&vout[i].ring, HAL_PULSE_QUEUE);
        for (unsigned k = 0; k < HAL_PULSE_QUEUE; k++) {
            vout[i].queue[k].index = (uint8_t)i;
        }
    }
}

/* Take back every change of output out emitted after tick now: from the pin's timeline and
 * from the consumer's queue (its newest entries). */
static void flush_out(vout_t *o, uint64_t now)
{
    uint32_t n = hist_count(o);
    while (n != 0u && o->hist[(o->pin.edges - 1u) % VPIN_RING] > now) {
        n--;
        o->pin.edges--;
        o->pin.level ^= 1u;
        o->unpushed--;
    }
    o->hist_lo = o->pin.edges - n;
    uint32_t keep = 0u;
    hal_ring_t *r = &o->ring;
    while (keep < hal_ring_count(r) && o->queue[(r->tail + keep) & r->mask].tick <= now) {
        keep++;
    }
    r->head = r->tail + keep;
}

void hal_pulse_flush(void)
{
    uint64_t now = hal_ticks_now();
    for (unsigned i = 0; i < HAL_PULSE_MAX; i++) {
        flush_out(&vout[i], now);
    }
}

void hal_pulse_set_level(unsigned out, bool level)
{
    if (out >= HAL_PULSE_MAX) {
        return;
    }
    vout_t *o = &vout[out];
    uint64_t now = hal_ticks_now();
    flush_out(o, now);
    if ((uint8_t)level != o->pin.level) {
        if (vattached && hal_ring_space(&o->ring) != 0u) {
            hal_vpin_edge_t *e = &o->queue[hal_ring_wr(&o->ring)];
            *e = (hal_vpin_edge_t){now, (uint8_t)out, (uint8_t)level};
            hal_ring_push(&o->ring, 1u);
        }
        change_to(o, now, (uint8_t)level);
        o->unpushed++;
    }
}

void hal_pulse_begin(void)
{
    uint64_t now = hal_ticks_now();
    for (unsigned i = 0; i < HAL_PULSE_MAX; i++) {
        vout_t *o = &vout[i];
        flush_out(o, now);
        hal_ring_init(&o->ring, HAL_PULSE_QUEUE);
        memset(&o->stats, 0, sizeof o->stats);
        o->pin.edges = 0u;
        o->unpushed = 0u;
        o->hist_lo = 0u;
    }
}

unsigned hal_pulse_recent(unsigned out, uint64_t *ticks, unsigned max)
{
    if (out >= HAL_PULSE_MAX) {
        return 0u;
    }
    const vout_t *o = &vout[out];
    const uint32_t held = hist_count(o);
    unsigned n = held < max ? (unsigned)held : max;
    for (unsigned k = 0; k < n; k++) {
        ticks[k] = o->hist[(o->pin.edges - n + k) % VPIN_RING];
    }
    return n;
}

void hal_pulse_pin(unsigned out, hal_pulse_pin_t *pin)
{
    memset(pin, 0, sizeof *pin);
    if (out < HAL_PULSE_MAX) {
        pin->level = vout[out].pin.level;
        pin->open = vout[out].pin.open;
        pin->edges = vout[out].pin.edges;
        pin->last_tick = last_tick(&vout[out]);
    }
}

unsigned hal_pulse_pending(unsigned out)
{
    return out < HAL_PULSE_MAX ? (unsigned)hal_ring_count(&vout[out].ring) : 0u;
}

void hal_pulse_stats(unsigned out, hal_pulse_stats_t *stats)
{
    if (out < HAL_PULSE_MAX) {
        *stats = vout[out].stats;
        stats->pushed = vout[out].pin.edges - vout[out].unpushed;
    } else {
        memset(stats, 0, sizeof *stats);
    }
}

/* Fault state: every output open (high-Z), as on the board. */
void hal_plat_outputs_safe(void)
{
    for (unsigned i = 0; i < HAL_PULSE_MAX; i++) {
        vout[i].pin.open = 1u;
    }
}

void hal_vpin_attach(bool attached)
{
    vpin_init_once();
    for (unsigned i = 0; i < HAL_PULSE_MAX; i++) {
        hal_ring_init(&vout[i].ring, HAL_PULSE_QUEUE);
    }
    vattached = attached;
}

/* Output o's oldest queued edge into *edge, if its queue holds one. */
static inline bool pop_one(vout_t *o, hal_vpin_edge_t *edge)
{
    hal_ring_t *r = &o->ring;
    if (hal_ring_count(r) == 0u) {
        return false;
    }
    *edge = o->queue[hal_ring_rd(r)];
    hal_ring_pop(r, 1u);
    return true;
}

bool hal_vpin_pulse_pop(unsigned out, hal_vpin_edge_t *edge)
{
    return out < HAL_PULSE_MAX && pop_one(&vout[out], edge);
}

uint32_t hal_vpin_pulse_pop_each(uint32_t skip, hal_vpin_edge_t edge[HAL_PULSE_MAX])
{
    uint32_t popped = 0u;
    /* unrolled: every output's ring at a fixed address, its head and tail compared */
    _Pragma("GCC unroll 8") for (unsigned out = 0; out < HAL_PULSE_MAX; out++) {
        if ((skip & (1u << out)) == 0u && pop_one(&vout[out], &edge[out])) {
            popped |= 1u << out;
        }
    }
    return popped;
}

void hal_vpin_pulse_pin(unsigned out, hal_vpin_pin_t *pin)
{
    vpin_init_once();
    if (out < HAL_PULSE_MAX) {
        *pin = vout[out].pin;
        pin->last_tick = last_tick(&vout[out]);
    } else {
        memset(pin, 0, sizeof *pin);
    }
}

static void cap_queue_event(unsigned line, uint64_t tick)
{
    hal_capture_event_t *ev = &cap.queue[hal_ring_wr(&cap.ring)];
    ev->tick = tick;
    ev->line = (uint8_t)line;
    ev->level = cap_level[line];
    hal_ring_push(&cap.ring, 1u);
    cap_stats.events++;
}

bool hal_vpin_drive(unsigned line, uint64_t tick, bool level)
{
    vpin_init_once();
    if (line >= HAL_CAPTURE_MAX) {
        cap_stats.dropped++;
        return false;
    }
    cap_level[line] = (uint8_t)level;     /* the pin's level, taken or not */
    uint32_t bit = 1u << line;
    if ((cap.masked & bit) || hal_ring_space(&cap.ring) == 0u) {
        cap_stats.masked += (cap.masked & bit) ? 0u : 1u;
        cap.masked |= bit;
        cap_masked_tick[line] = tick;
        cap_stats.dropped++;
        return false;
    }
    cap_queue_event(line, tick);
    return true;
}

uint32_t hal_vpin_masked_lines(void) { return cap.masked; }

unsigned hal_capture_count(void) { return HAL_CAPTURE_MAX; }

/* No set-up check: an empty ring (zero indices) reads as empty before any set-up, and
 * hal_vpin_drive(), the only producer, sets it up. The events (hal/common/capture_take.h),
 * then each masked line's event once half the queue is free. */
static inline unsigned take(hal_capture_event_t *ev, uint32_t max)
{
    hal_plat_capture_service();
    const uint32_t n = hal_capture_queue_take(cap.queue, &cap.ring, ev, max);
    if (n != 0u && cap.masked != 0u && hal_ring_space(&cap.ring) >= HAL_CAPTURE_QUEUE / 2u) {
        for (unsigned line = 0; line < HAL_CAPTURE_MAX; line++) {
            if (cap.masked & (1u << line)) {
                cap_queue_event(line, cap_masked_tick[line]);
            }
        }
        cap.masked = 0u;
    }
    return (unsigned)n;
}

unsigned hal_capture_take(hal_capture_event_t ev[HAL_CAPTURE_TAKE])
{
    return take(ev, HAL_CAPTURE_TAKE);
}

bool hal_capture_pop(hal_capture_event_t *ev) { return take(ev, 1u) != 0u; }

bool hal_capture_level(unsigned line)
{
    hal_plat_capture_service();
    return line < HAL_CAPTURE_MAX && cap_level[line] != 0u;
}

void hal_capture_stats(hal_capture_stats_t *stats) { *stats = cap_stats; }
