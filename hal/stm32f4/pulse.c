/* Board pulse outputs: TIM2 CH1-4 = outputs 0-3, TIM5 CH1-4 = outputs 4-7, output compare
 * toggle mode, no CCR preload (a write takes effect at once; RM0090 18.3.8), one queue of
 * compare values per output. A channel with nothing queued is parked in frozen mode with its
 * interrupt off, so the counter passing a stale compare 51 s later toggles nothing.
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
    hal_ring_t ring;
    uint32_t queue[HAL_PULSE_QUEUE];  /* compare values: low 32 bits of the emission time */
    bool armed;                       /* CCR holds an edge not yet emitted */
    bool level;                       /* level after the last edge accepted */
    bool open;
    hal_pulse_stats_t stats;
} pulse_chan_t;

static pulse_chan_t chans[HAL_PULSE_MAX];

static tim_regs_t *chan_tim(unsigned out) { return out < 4u ? TIM2 : TIM5; }

static void set_ocm(tim_regs_t *t, unsigned ch, uint32_t ocm)
{
    volatile uint32_t *ccmr = ch < 2u ? &t->CCMR1 : &t->CCMR2;
    unsigned shift = TIM_CCMR_SHIFT(ch);
    *ccmr = (*ccmr & ~(0xFFu << shift)) | (ocm << shift);   /* CCxS = 00: output; no preload */
}

/* Write the compare for an edge due at `due`, or shortly after now if it is already due. */
static void write_compare(pulse_chan_t *c, tim_regs_t *t, unsigned ch, uint32_t due)
{
    bool late;
    uint32_t ccr = timecalc_arm(due, t->CNT, HAL_PULSE_LATE_MARGIN, &late);
    t->CCR[ch] = ccr;
    if (late) {
        c->stats.late++;
    }
}

/* CC interrupt of one channel: its armed edge was just emitted. */
static void next_edge(unsigned out)
{
    pulse_chan_t *c = &chans[out];
    tim_regs_t *t = chan_tim(out);
    unsigned ch = out & 3u;
    if (hal_ring_count(&c->ring) != 0u) {
        uint32_t due = c->queue[hal_ring_rd(&c->ring)];
        hal_ring_pop(&c->ring, 1u);
        write_compare(c, t, ch, due);
    } else {
        set_ocm(t, ch, TIM_OCM_FROZEN);
        t->DIER &= ~TIM_DIER_CCIE(ch);
        c->armed = false;
    }
}

static void service(tim_regs_t *t, unsigned first_out)
{
    uint32_t flags = t->SR & t->DIER & (TIM_SR_CCIF(0) | TIM_SR_CCIF(1) | TIM_SR_CCIF(2) |
                                        TIM_SR_CCIF(3));
    t->SR = ~flags;                      /* rc_w0: clears exactly these */
    for (unsigned ch = 0; ch < 4u; ch++) {
        if (flags & TIM_SR_CCIF(ch)) {
            next_edge(first_out + ch);
        }
    }
}

void TIM2_IRQHandler(void)
{
    if (TIM2->SR & TIM_SR_UIF) {
        stm32f4_timebase_overflow_irq();
    }
    service(TIM2, 0u);
}

void TIM5_IRQHandler(void) { service(TIM5, 4u); }

unsigned hal_pulse_count(void) { return stm32f4_pulse_pin_count; }

uint32_t hal_pulse_latency_ticks(void)
{
    return HAL_PULSE_LATENCY_STEPS * hal_step_period_ticks();
}

bool hal_pulse_push(unsigned out, uint64_t tick, bool level)
{
    if (out >= stm32f4_pulse_pin_count) {
        return false;
    }
    pulse_chan_t *c = &chans[out];
    uint32_t due = (uint32_t)(tick + stm32f4_timebase_epoch() + hal_pulse_latency_ticks());
    bool ok = true;
    hal_crit_t s = hal_crit_enter();
    if (level == c->level) {
        c->stats.redundant++;
    } else if (!c->armed) {
        tim_regs_t *t = chan_tim(out);
        unsigned ch = out & 3u;
        /* Mode and interrupt first, compare last: the stale CCR is in the past, so nothing
         * matches until the new value is written. */
        set_ocm(t, ch, TIM_OCM_TOGGLE);
        t->SR = ~TIM_SR_CCIF(ch);
        t->DIER |= TIM_DIER_CCIE(ch);
        write_compare(c, t, ch, due);
        c->armed = true;
    } else if (hal_ring_space(&c->ring) != 0u) {
        c->queue[hal_ring_wr(&c->ring)] = due;
        hal_ring_push(&c->ring, 1u);
    } else {
        ok = false;
        c->stats.dropped++;
    }
    if (ok && level != c->level) {
        c->level = level;
        c->stats.pushed++;
    }
    hal_crit_exit(s);
    return ok;
}

void hal_pulse_set_open(unsigned out, bool open)
{
    if (out < stm32f4_pulse_pin_count) {
        hal_crit_t s = hal_crit_enter();
        chans[out].open = open;
        stm32f4_pin_mode(&stm32f4_pulse_pins[out], open ? GPIO_MODE_INPUT : GPIO_MODE_AF);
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
        unsigned ch = out & 3u;
        t->DIER &= ~TIM_DIER_CCIE(ch);
        set_ocm(t, ch, TIM_OCM_FORCE_LOW);   /* OCxREF low now ... */
        set_ocm(t, ch, TIM_OCM_FROZEN);      /* ... and held there */
        t->SR = ~TIM_SR_CCIF(ch);
        memset(&chans[out], 0, sizeof chans[out]);
        hal_ring_init(&chans[out].ring, HAL_PULSE_QUEUE);
        stm32f4_pin_mode(&stm32f4_pulse_pins[out], GPIO_MODE_AF);
    }
    hal_crit_exit(s);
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
        chan_tim(out)->CCER |= TIM_CCER_CCE << TIM_CCER_SHIFT(out & 3u);
    }
    hal_pulse_reset();
    nvic_enable(IRQN_TIM5, (uint8_t)PRIO_PULSE);
}

/* Fault state: every pulse pin to input (high-Z). Uses only the const pin table. */
void hal_plat_outputs_safe(void)
{
    for (unsigned out = 0; out < stm32f4_pulse_pin_count; out++) {
        stm32f4_pin_mode(&stm32f4_pulse_pins[out], GPIO_MODE_INPUT);
    }
}
