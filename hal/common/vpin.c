/* Virtual pin bus: hal_pulse.h and hal_capture.h for platforms without pins (QEMU, host),
 * plus their counterpart hal_vpin.h for the virtual ASCU or a recorder. The same queues and
 * accounting as the board's drivers, so the application cannot tell the difference. */
#include "hal/hal_capture.h"
#include "hal/hal_pulse.h"
#include "hal/hal_time.h"
#include "hal/hal_vpin.h"
#include "hal/common/hal_internal.h"
#include "hal/common/ring.h"

#include <string.h>

/* The pin's timeline: the emission ticks of the last VPIN_HIST level changes (each one flips
 * the level), so a stop can take back those not emitted yet (an output never has more than
 * its queue's HAL_PULSE_QUEUE pending) and still show the last HAL_PULSE_QUEUE emitted. The
 * ring holds twice that: the newest change that left the timeline is still in it (a stop that
 * takes back every change shows its tick), so an edge only writes its own entry. */
#define VPIN_HIST (2u * HAL_PULSE_QUEUE)
#define VPIN_RING (2u * VPIN_HIST)
typedef struct {
    hal_ring_t ring;
    hal_vpin_edge_t queue[HAL_PULSE_QUEUE];
    hal_vpin_pin_t pin;
    hal_pulse_stats_t stats;
    uint64_t hist[VPIN_RING];
    uint32_t hist_n;        /* changes in the timeline, at most VPIN_HIST (newest at
                               pin.edges - 1) */
} vout_t;

static vout_t vout[HAL_PULSE_MAX];
static bool vattached;

static hal_ring_t cap_ring;
static hal_capture_event_t cap_queue[HAL_CAPTURE_QUEUE];
static hal_capture_stats_t cap_stats;
static uint8_t cap_level[HAL_CAPTURE_MAX];
/* As the board's capture interrupts (hal_capture.h): a line whose event found the queue full
 * takes no events until half the queue is free again, then one with its last edge's level. */
static uint32_t cap_masked;
static uint64_t cap_masked_tick[HAL_CAPTURE_MAX];
static bool vpin_ready;

/* No asynchronous line source on this platform (QEMU has one: hal/qemu/linesrc.c). */
__attribute__((weak)) void hal_plat_capture_service(void) {}

static void vpin_init_once(void)
{
    if (!vpin_ready) {
        hal_pulse_reset();
        hal_ring_init(&cap_ring, HAL_CAPTURE_QUEUE);
        vpin_ready = true;
    }
}

unsigned hal_pulse_count(void) { return HAL_PULSE_MAX; }

uint32_t hal_pulse_latency_ticks(void)
{
    return HAL_PULSE_LATENCY_STEPS * hal_step_period_ticks();
}

/* A level change on the pin's timeline at emission tick t, to level (the pin's level
 * flipped: the caller compared them). */
static void change_to(vout_t *o, uint64_t t, uint8_t level)
{
    /* read first: the 64-bit stores could alias them and force reloads */
    const uint32_t edges = o->pin.edges, hist_n = o->hist_n;
    o->hist[edges % VPIN_RING] = t;
    o->hist_n = hist_n + (hist_n < VPIN_HIST ? 1u : 0u);
    o->pin.level = level;
    o->pin.edges = edges + 1u;
    o->pin.last_tick = t;
}

/* Called for every edge of every step: no set-up check (a ring is only used once
 * hal_vpin_attach() has set it up; before that the bus is a sink). The producer's own head is
 * read once: only this side writes it. */
bool hal_pulse_push(unsigned out, uint64_t tick, bool level)
{
    if (out >= HAL_PULSE_MAX) {
        return false;
    }
    vout_t *o = &vout[out];
    const uint8_t lv = (uint8_t)level;
    if (lv == o->pin.level) {
        o->stats.redundant++;
        return true;
    }
    const uint64_t emit = tick + hal_pulse_latency_ticks();
    if (vattached) {
        hal_ring_t *r = &o->ring;
        const uint32_t head = r->head;
        if (head - r->tail > r->mask) {
            o->stats.dropped++;
            return false;
        }
        hal_vpin_edge_t *e = &o->queue[head & r->mask];
        e->tick = emit;
        e->index = (uint8_t)out;
        e->level = lv;
        HAL_RING_BARRIER();
        r->head = head + 1u;
    }
    o->stats.pushed++;
    change_to(o, emit, lv);
    return true;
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
    }
}

/* Take back every change of output out emitted after tick now: from the pin's timeline and
 * from the consumer's queue (its newest entries). */
static void flush_out(vout_t *o, uint64_t now)
{
    while (o->hist_n != 0u && o->hist[(o->pin.edges - 1u) % VPIN_RING] > now) {
        o->hist_n--;
        o->pin.edges--;
        o->pin.level ^= 1u;
    }
    /* the newest change left, in the timeline or (all taken back) just out of it */
    o->pin.last_tick = o->pin.edges != 0u ? o->hist[(o->pin.edges - 1u) % VPIN_RING] : 0u;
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
        o->pin.last_tick = 0u;
        o->hist_n = 0u;
    }
}

unsigned hal_pulse_recent(unsigned out, uint64_t *ticks, unsigned max)
{
    if (out >= HAL_PULSE_MAX) {
        return 0u;
    }
    const vout_t *o = &vout[out];
    unsigned n = o->hist_n < max ? (unsigned)o->hist_n : max;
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
        pin->last_tick = vout[out].pin.last_tick;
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

bool hal_vpin_pulse_pop(unsigned out, hal_vpin_edge_t *edge)
{
    if (out >= HAL_PULSE_MAX || hal_ring_count(&vout[out].ring) == 0u) {
        return false;
    }
    hal_ring_t *r = &vout[out].ring;
    *edge = vout[out].queue[hal_ring_rd(r)];
    hal_ring_pop(r, 1u);
    return true;
}

void hal_vpin_pulse_pin(unsigned out, hal_vpin_pin_t *pin)
{
    vpin_init_once();
    if (out < HAL_PULSE_MAX) {
        *pin = vout[out].pin;
    } else {
        memset(pin, 0, sizeof *pin);
    }
}

static void cap_queue_event(unsigned line, uint64_t tick)
{
    hal_capture_event_t *ev = &cap_queue[hal_ring_wr(&cap_ring)];
    ev->tick = tick;
    ev->line = (uint8_t)line;
    ev->level = cap_level[line];
    hal_ring_push(&cap_ring, 1u);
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
    if ((cap_masked & bit) || hal_ring_space(&cap_ring) == 0u) {
        cap_stats.masked += (cap_masked & bit) ? 0u : 1u;
        cap_masked |= bit;
        cap_masked_tick[line] = tick;
        cap_stats.dropped++;
        return false;
    }
    cap_queue_event(line, tick);
    return true;
}

uint32_t hal_vpin_masked_lines(void) { return cap_masked; }

unsigned hal_capture_count(void) { return HAL_CAPTURE_MAX; }

/* No set-up check: an empty ring (zero indices) reads as empty before any set-up, and
 * hal_vpin_drive(), the only producer, sets it up. */
bool hal_capture_pop(hal_capture_event_t *ev)
{
    hal_plat_capture_service();
    if (hal_ring_count(&cap_ring) == 0u) {
        return false;
    }
    *ev = cap_queue[hal_ring_rd(&cap_ring)];
    hal_ring_pop(&cap_ring, 1u);
    if (cap_masked != 0u && hal_ring_space(&cap_ring) >= HAL_CAPTURE_QUEUE / 2u) {
        for (unsigned line = 0; line < HAL_CAPTURE_MAX; line++) {
            if (cap_masked & (1u << line)) {
                cap_queue_event(line, cap_masked_tick[line]);
            }
        }
        cap_masked = 0u;
    }
    return true;
}

bool hal_capture_level(unsigned line)
{
    hal_plat_capture_service();
    return line < HAL_CAPTURE_MAX && cap_level[line] != 0u;
}

void hal_capture_stats(hal_capture_stats_t *stats) { *stats = cap_stats; }
