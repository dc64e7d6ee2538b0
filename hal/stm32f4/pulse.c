/* Board pulse outputs: TIM2 CH1-4 and TIM5 CH1-4 (the pinout, pins.c, says which channel
 * each output uses), output compare without CCR preload (a write takes effect at once;
 * RM0090 18.3.8), one queue of (compare value, level) per output.
 * Each edge is armed with the level it must give: OCxM = "set active on match" for a rising
 * edge, "set inactive on match" for a falling one (RM0090 18.4.7), so a compare that never
 * matches cannot invert the train for the rest of the run, as one missed toggle would. After
 * writing CCR the counter is read again: if it is already at or past the compare and the
 * match flag is not set, the write landed too late (the match would come 2^32 ticks later),
 * so the level is forced at once and the edge counted late and forced. A channel with nothing
 * queued is parked in forced mode at the level it shows (OCxREF unchanged: it already has that
 * level), its interrupt off, so CCMR says what the pin holds. A stop drops what is queued and
 * armed: the armed edge counts as emitted if its compare is reached by then (it was, or is
 * within the few ticks of the flush), and the channel is parked at that level.
 * Not verifiable under QEMU (no output compare there): kept to the register sequence. */
#include <string.h>

#include "hal/common/hal_internal.h"
#include "hal/common/ring.h"
#include "hal/common/timecalc.h"
#include "hal/hal_crit.h"
#include "hal/hal_pulse.h"
#include "hal/hal_time.h"
#include "hal/stm32f4/regs.h"
#include "hal/stm32f4/stm32f4.h"

typedef struct {
    uint32_t due;                     /* compare value: low 32 bits of the emission time */
    bool level;                       /* the output's level after the edge */
} pulse_edge_t;

typedef struct {
    hal_ring_t ring;
    pulse_edge_t queue[HAL_PULSE_QUEUE];
    bool armed;                       /* CCR holds an edge not yet emitted */
    bool armed_level;                 /* ... with this level */
    bool level;                       /* level after the last edge accepted */
    bool shown;                       /* level emitted last: what OCxREF holds */
    bool open;
    uint32_t edges;                   /* level changes emitted (hal_pulse_pin) */
    uint32_t last_cnt;                /* counter at the last of them */
    hal_pulse_stats_t stats;
} pulse_chan_t;

static pulse_chan_t chans[HAL_PULSE_MAX];

static tim_regs_t *chan_tim(unsigned out) { return stm32f4_pulse_pins[out].tim == 5u ? TIM5 : TIM2; }
static unsigned chan_ch(unsigned out) { return stm32f4_pulse_pins[out].ch; }

static void set_ocm(tim_regs_t *t, unsigned ch, uint32_t ocm)
{
    volatile uint32_t *ccmr = ch < 2u ? &t->CCMR1 : &t->CCMR2;
    unsigned shift = TIM_CCMR_SHIFT(ch);
    *ccmr = (*ccmr & ~(0xFFu << shift)) | (ocm << shift);   /* CCxS = 00: output; no preload */
}

static uint32_t force_ocm(bool level) { return level ? TIM_OCM_FORCE_HIGH : TIM_OCM_FORCE_LOW; }

/* The pin record: `level` emitted at counter value cnt. */
static void emitted(pulse_chan_t *c, bool level, uint32_t cnt)
{
    if (level != c->shown) {
        c->shown = level;
        c->edges++;
        c->last_cnt = cnt;
    }
}

/* Arm one edge: the channel takes `level` when the counter reaches `due`, or HAL_PULSE_LATE_MARGIN
 * ticks after now if it is (nearly) due already (counted late). Returns true when the match is
 * ahead (its CC interrupt will come); false when the counter passed the compare before the
 * write landed: the level is then forced now and the edge counted late and forced.
 * The match flag must be clear on entry (the caller cleared it). */
static bool arm_edge(pulse_chan_t *c, tim_regs_t *t, unsigned ch, pulse_edge_t e)
{
    set_ocm(t, ch, e.level ? TIM_OCM_ACTIVE : TIM_OCM_INACTIVE);
    bool late;
    uint32_t before = t->CNT;
    uint32_t ccr = timecalc_arm(e.due, before, HAL_PULSE_LATE_MARGIN, &late);
    t->CCR[ch] = ccr;
    uint32_t after = t->CNT;
    if (after - before > c->stats.arm_ticks_max) {
        c->stats.arm_ticks_max = after - before;
    }
    bool missed = timecalc_missed(ccr, after, (t->SR & TIM_SR_CCIF(ch)) != 0u);
    if (late || missed) {
        c->stats.late++;
    }
    if (missed) {
        set_ocm(t, ch, force_ocm(e.level));
        c->stats.forced++;
        emitted(c, e.level, after);
    } else {
        c->armed_level = e.level;
    }
    return !missed;
}

/* Arm the next queued edge whose match is still ahead (edges found already past are forced in
 * order); park the channel when the queue runs dry. */
static void next_edge(unsigned out)
{
    pulse_chan_t *c = &chans[out];
    tim_regs_t *t = chan_tim(out);
    unsigned ch = chan_ch(out);
    while (hal_ring_count(&c->ring) != 0u) {
        pulse_edge_t e = c->queue[hal_ring_rd(&c->ring)];
        hal_ring_pop(&c->ring, 1u);
        if (arm_edge(c, t, ch, e)) {
            c->armed = true;
            return;
        }
    }
    set_ocm(t, ch, force_ocm(c->shown)); /* the level it has: parked, readable in CCMR */
    t->DIER &= ~TIM_DIER_CCIE(ch);
    c->armed = false;
}

/* Output on each timer channel (pinout), 0xFF where none. */
static uint8_t tim2_out[4] = { 0xFFu, 0xFFu, 0xFFu, 0xFFu };
static uint8_t tim5_out[4] = { 0xFFu, 0xFFu, 0xFFu, 0xFFu };

static void service(tim_regs_t *t, const uint8_t *outs)
{
    uint32_t flags = t->SR & t->DIER & (TIM_SR_CCIF(0) | TIM_SR_CCIF(1) | TIM_SR_CCIF(2) |
                                        TIM_SR_CCIF(3));
    t->SR = ~flags;                      /* rc_w0: clears exactly these */
    for (unsigned ch = 0; ch < 4u; ch++) {
        if ((flags & TIM_SR_CCIF(ch)) && outs[ch] != 0xFFu) {
            pulse_chan_t *c = &chans[outs[ch]];
            if (c->armed) {
                emitted(c, c->armed_level, t->CCR[ch]);   /* the match set the level */
            }
            next_edge(outs[ch]);
        }
    }
}

void TIM2_IRQHandler(void)
{
    if (TIM2->SR & TIM_SR_UIF) {
        stm32f4_timebase_overflow_irq();
    }
    service(TIM2, tim2_out);
}

void TIM5_IRQHandler(void) { service(TIM5, tim5_out); }

unsigned hal_pulse_count(void) { return stm32f4_pulse_pin_count; }

uint32_t hal_pulse_latency_ticks(void)
{
    return HAL_PULSE_LATENCY_STEPS * hal_step_period_ticks();
}

/* An edge of output out (on this pinout), due at compare value due, with every interrupt
 * masked: redundant, armed at once on an idle channel, queued behind the armed edge, or
 * refused (queue full). */
static inline bool push_locked(unsigned out, uint32_t due, bool level)
{
    pulse_chan_t *c = &chans[out];
    pulse_edge_t e = { due, level };
    bool ok = true;
    if (level == c->level) {
        c->stats.redundant++;
    } else if (!c->armed) {
        tim_regs_t *t = chan_tim(out);
        unsigned ch = chan_ch(out);
        /* Flag and interrupt first, compare last: the stale CCR is in the past, so nothing
         * matches until the new value is written. */
        t->SR = ~TIM_SR_CCIF(ch);
        t->DIER |= TIM_DIER_CCIE(ch);
        c->armed = arm_edge(c, t, ch, e);
        if (!c->armed) {
            t->DIER &= ~TIM_DIER_CCIE(ch);
        }
    } else if (hal_ring_space(&c->ring) != 0u) {
        c->queue[hal_ring_wr(&c->ring)] = e;
        hal_ring_push(&c->ring, 1u);
    } else {
        ok = false;
        c->stats.dropped++;
    }
    if (ok && level != c->level) {
        c->level = level;
        c->stats.pushed++;
    }
    return ok;
}

/* Model tick -> compare value: the timer's epoch and the latency added (low 32 bits). */
static uint32_t due_offset(void)
{
    return (uint32_t)stm32f4_timebase_epoch() + hal_pulse_latency_ticks();
}

bool hal_pulse_push(unsigned out, uint64_t tick, bool level)
{
    if (out >= stm32f4_pulse_pin_count) {
        return false;
    }
    hal_crit_t s = hal_crit_enter();
    bool ok = push_locked(out, (uint32_t)tick + due_offset(), level);
    hal_crit_exit(s);
    return ok;
}

/* The batch in critical sections of up to HAL_PULSE_BATCH_CRIT edges, so the capture
 * interrupts wait no longer than a few edges' arming; the epoch and latency read once in
 * each, the arming of each edge as hal_pulse_push's. */
unsigned hal_pulse_push_edges(const hal_pulse_edge_t *edges, unsigned n)
{
    unsigned refused = 0u;
    for (unsigned k = 0u; k < n;) {
        const unsigned end = n - k > HAL_PULSE_BATCH_CRIT ? k + HAL_PULSE_BATCH_CRIT : n;
        hal_crit_t s = hal_crit_enter();
        const uint32_t offset = due_offset();
        for (; k < end; k++) {
            const hal_pulse_edge_t *e = &edges[k];
            const unsigned out =
                e->signal < HAL_PULSE_MAX ? HAL_PULSE_OF_SIGNAL(e->signal) : HAL_PULSE_MAX;
            if (out >= stm32f4_pulse_pin_count ||
                !push_locked(out, (uint32_t)e->tick + offset, (e->level & 1u) != 0u)) {
                refused++;
            }
        }
        hal_crit_exit(s);
    }
    return refused;
}

/* Open: the series switch opened first, then the pin high-Z (pulled down); closed: the pin
 * driven again first, then the switch closed, so the unit never sees a floating line. */
void hal_pulse_set_open(unsigned out, bool open)
{
    if (out < stm32f4_pulse_pin_count) {
        hal_crit_t s = hal_crit_enter();
        chans[out].open = open;
        if (open) {
            stm32f4_pin_write(&stm32f4_connect_pins[out], false);
            stm32f4_pin_mode(&stm32f4_pulse_pins[out], GPIO_MODE_INPUT);
        } else {
            stm32f4_pin_mode(&stm32f4_pulse_pins[out], GPIO_MODE_AF);
            stm32f4_pin_write(&stm32f4_connect_pins[out], true);
        }
        hal_crit_exit(s);
    }
}

bool hal_pulse_is_open(unsigned out)
{
    return out < stm32f4_pulse_pin_count && chans[out].open;
}

void hal_pulse_reset(void)
{
    hal_crit_t s = hal_crit_enter();
    for (unsigned out = 0; out < stm32f4_pulse_pin_count; out++) {
        tim_regs_t *t = chan_tim(out);
        unsigned ch = chan_ch(out);
        t->DIER &= ~TIM_DIER_CCIE(ch);
        set_ocm(t, ch, TIM_OCM_FORCE_LOW);   /* OCxREF low now, parked there */
        t->SR = ~TIM_SR_CCIF(ch);
        memset(&chans[out], 0, sizeof chans[out]);
        hal_ring_init(&chans[out].ring, HAL_PULSE_QUEUE);
        stm32f4_pin_mode(&stm32f4_pulse_pins[out], GPIO_MODE_AF);
        stm32f4_pin_write(&stm32f4_connect_pins[out], true);
    }
    hal_crit_exit(s);
}

/* One output's queue dropped (with every interrupt masked): the armed edge is emitted if its
 * compare is reached by now, else dropped; the channel parked at the level it then shows. The
 * mode is frozen first, so no match changes the pin while this looks at it. */
static void flush_out(unsigned out)
{
    pulse_chan_t *c = &chans[out];
    tim_regs_t *t = chan_tim(out);
    unsigned ch = chan_ch(out);
    t->DIER &= ~TIM_DIER_CCIE(ch);
    set_ocm(t, ch, TIM_OCM_FROZEN);
    if (c->armed) {
        uint32_t ccr = t->CCR[ch];
        if ((t->SR & TIM_SR_CCIF(ch)) != 0u || (int32_t)(t->CNT - ccr) >= 0) {
            emitted(c, c->armed_level, ccr);
        }
    }
    set_ocm(t, ch, force_ocm(c->shown));
    t->SR = ~TIM_SR_CCIF(ch);
    hal_ring_init(&c->ring, HAL_PULSE_QUEUE);
    c->armed = false;
    c->level = c->shown;
}

void hal_pulse_flush(void)
{
    for (unsigned out = 0; out < stm32f4_pulse_pin_count; out++) {
        hal_crit_t s = hal_crit_enter();
        flush_out(out);
        hal_crit_exit(s);
    }
}

void hal_pulse_set_level(unsigned out, bool level)
{
    if (out < stm32f4_pulse_pin_count) {
        hal_crit_t s = hal_crit_enter();
        flush_out(out);
        tim_regs_t *t = chan_tim(out);
        set_ocm(t, chan_ch(out), force_ocm(level));
        emitted(&chans[out], level, t->CNT);
        chans[out].level = level;
        hal_crit_exit(s);
    }
}

void hal_pulse_begin(void)
{
    for (unsigned out = 0; out < stm32f4_pulse_pin_count; out++) {
        hal_crit_t s = hal_crit_enter();
        flush_out(out);
        pulse_chan_t *c = &chans[out];
        memset(&c->stats, 0, sizeof c->stats);
        c->edges = 0u;
        c->last_cnt = chan_tim(out)->CNT;
        hal_crit_exit(s);
    }
}

void hal_pulse_pin(unsigned out, hal_pulse_pin_t *pin)
{
    memset(pin, 0, sizeof *pin);
    if (out < stm32f4_pulse_pin_count) {
        hal_crit_t s = hal_crit_enter();
        const pulse_chan_t *c = &chans[out];
        uint64_t now = hal_ticks_now();
        uint32_t ago = (uint32_t)(stm32f4_timebase_now()) - c->last_cnt;
        pin->level = c->shown;
        pin->open = c->open;
        pin->edges = c->edges;
        pin->last_tick = c->edges != 0u && ago <= now ? now - ago : 0u;
        hal_crit_exit(s);
    }
}

unsigned hal_pulse_recent(unsigned out, uint64_t *ticks, unsigned max)
{
    (void)out;
    (void)ticks;
    (void)max;
    return 0u;                            /* no record kept: the counts are in hal_pulse_pin */
}

unsigned hal_pulse_pending(unsigned out)
{
    if (out >= stm32f4_pulse_pin_count) {
        return 0u;
    }
    return (unsigned)hal_ring_count(&chans[out].ring) + (chans[out].armed ? 1u : 0u);
}

void hal_pulse_stats(unsigned out, hal_pulse_stats_t *stats)
{
    if (out < stm32f4_pulse_pin_count) {
        *stats = chans[out].stats;
    } else {
        memset(stats, 0, sizeof *stats);
    }
}

/* Called by hal_init() with the timers stopped: channels as outputs, enabled, active high,
 * driven low, then the pins switched from input to the timer. */
void stm32f4_pulse_init(void)
{
    TIM2->CCER = 0u;
    TIM5->CCER = 0u;
    for (unsigned out = 0; out < stm32f4_pulse_pin_count; out++) {
        chan_tim(out)->CCER |= TIM_CCER_CCE << TIM_CCER_SHIFT(chan_ch(out));
        (chan_tim(out) == TIM5 ? tim5_out : tim2_out)[chan_ch(out)] = (uint8_t)out;
    }
    hal_pulse_reset();
    nvic_enable(IRQN_TIM5, (uint8_t)PRIO_PULSE);
}

/* Fault state: every series switch open, every pulse pin to input (high-Z, pulled down).
 * Uses only the const pin tables. */
void hal_plat_outputs_safe(void)
{
    for (unsigned out = 0; out < stm32f4_pulse_pin_count; out++) {
        stm32f4_pin_write(&stm32f4_connect_pins[out], false);
        stm32f4_pin_mode(&stm32f4_pulse_pins[out], GPIO_MODE_INPUT);
    }
}
