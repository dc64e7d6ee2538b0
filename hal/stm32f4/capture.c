/* Board drive-line capture: TIM3 CH1-4 = lines 0-3, TIM4 CH1-4 = lines 4-7, input capture on
 * both edges (CCxP = CCxNP = 1, RM0090 18.4.9), filter N = 8 at fCK_INT. TIM3/TIM4 count in
 * step with TIM2's low 16 bits (time.c), so a capture extends against TIM2 (timecalc.h).
 * Both interrupts share one priority, so they never preempt each other and the event queue
 * keeps a single producer; a line whose event finds the queue full has its CCxIE off until
 * the consumer has freed half of it (hal_capture.h). Not verifiable under QEMU (no input
 * capture there); the virtual pin bus (hal/common/vpin.c) counts the same way. */
#include "hal/common/capture_take.h"
#include "hal/common/ring.h"
#include "hal/common/timecalc.h"
#include "hal/hal_capture.h"
#include "hal/hal_crit.h"
#include "hal/stm32f4/regs.h"
#include "hal/stm32f4/stm32f4.h"

/* The event queue, with what a take reads in one place (one base address). */
static struct {
    hal_capture_event_t queue[HAL_CAPTURE_QUEUE];
    hal_ring_t ring;
    volatile uint32_t masked;   /* bit per line: capture interrupt off, queue was full */
} cap;
static hal_capture_stats_t cap_stats;

static tim_regs_t *line_timer(unsigned line) { return line < 4u ? TIM3 : TIM4; }

static void queue_event(unsigned line, uint64_t tick)
{
    hal_capture_event_t *ev = &cap.queue[hal_ring_wr(&cap.ring)];
    ev->tick = tick;
    ev->line = (uint8_t)line;
    ev->level = (uint8_t)stm32f4_pin_read(&stm32f4_capture_pins[line]);
    hal_ring_push(&cap.ring, 1u);
    cap_stats.events++;
}

/* Overcapture (RM0090 18.4.5): CCxOF is set when a capture arrives while CCxIF is still
 * set, and only reading CCR clears CCxIF. So the overcapture flag is read again after the
 * CCR read: one set between the first SR read and the CCR read (an edge in that window
 * replaced the capture being read) is counted now, with this edge, instead of being missed
 * and counted against a later one. An edge after the CCR read sets CCxIF only (the flag was
 * just cleared) and is serviced by the next interrupt. CCxOF is cleared by writing 0 to it
 * alone (rc_w0: the 1s leave the other flags as they are). */
static void service(tim_regs_t *t, unsigned first_line)
{
    /* Only the channels whose interrupt is on: a line masked for a full queue still sets
     * CCxIF (and CCxOF) on its edges, and its capture may be older than the 16-bit extension
     * reaches; unmask() discards it. CCxIE and CCxIF share bit positions 1-4 (CMSIS
     * stm32f407xx.h: TIM_DIER_CC1IE_Pos 1U, TIM_SR_CC1IF_Pos 1U ... CC4 4U). */
    uint32_t sr = t->SR & t->DIER;
    uint16_t capture[4];
    unsigned n = 0;
    unsigned which[4];
    for (unsigned ch = 0; ch < 4u; ch++) {
        if (sr & TIM_SR_CCIF(ch)) {
            capture[n] = (uint16_t)t->CCR[ch];   /* reading CCR clears CCxIF (18.4.5) */
            which[n++] = ch;
            if (t->SR & TIM_SR_CCOF(ch)) {       /* read after the CCR read, not from sr */
                t->SR = ~TIM_SR_CCOF(ch);
                cap_stats.overcaptures++;
            }
        }
    }
    uint64_t now = stm32f4_timebase_now();       /* read after every capture it extends */
    uint64_t epoch = stm32f4_timebase_epoch();
    for (unsigned i = 0; i < n; i++) {
        unsigned line = first_line + which[i];
        if (hal_ring_space(&cap.ring) == 0u) {
            /* Full: this line's interrupt off until the step has made room (unmask()). */
            t->DIER &= ~TIM_DIER_CCIE(which[i]);
            cap.masked |= 1u << line;
            cap_stats.dropped++;
            cap_stats.masked++;
            continue;
        }
        queue_event(line, timecalc_since(timecalc_extend16(now, capture[i]), epoch));
    }
}

/* From hal_capture_take() once half the queue is free: each masked line's interrupt on again.
 * An edge captured while it was off (CCxIF, and CCxOF for a second one) is lost: counted, its
 * capture discarded (it may be older than the 16-bit extension reaches); then the line's level
 * now, stamped now, so the application's level is right again (the edge that found the queue
 * full was dropped too). Masked: the capture interrupts write DIER and cap.masked. */
/* A pending capture of `line` discarded (counted), then its level now, stamped `now`. */
static bool restart_line(unsigned line, uint64_t now)
{
    tim_regs_t *t = line_timer(line);
    unsigned ch = line % 4u;
    if (!(t->SR & TIM_SR_CCIF(ch))) {
        return false;
    }
    (void)t->CCR[ch];                            /* clears CCxIF */
    cap_stats.dropped++;
    if (t->SR & TIM_SR_CCOF(ch)) {
        t->SR = ~TIM_SR_CCOF(ch);
        cap_stats.dropped++;
    }
    if (hal_ring_space(&cap.ring) != 0u) {
        queue_event(line, now);
    }
    return true;
}

__attribute__((noinline)) static void unmask(void)
{
    hal_crit_t c = hal_crit_enter();
    uint64_t now = timecalc_since(stm32f4_timebase_now(), stm32f4_timebase_epoch());
    for (unsigned line = 0; line < HAL_CAPTURE_MAX; line++) {
        if (!(cap.masked & (1u << line))) {
            continue;
        }
        if (!restart_line(line, now)) {
            queue_event(line, now);
        }
        line_timer(line)->DIER |= TIM_DIER_CCIE(line % 4u);
    }
    cap.masked = 0u;
    hal_crit_exit(c);
}

/* After interrupts were masked far longer than the 16-bit extension reaches (a flash erase,
 * 1-2 s): every capture pending then is of unknown age. Each is discarded and counted, and
 * its line's level now queued instead, as unmask() does; lines with nothing pending are left
 * alone. Called with interrupts still masked (hal/stm32f4/nvm.c). */
void stm32f4_capture_resync(void)
{
    uint64_t now = timecalc_since(stm32f4_timebase_now(), stm32f4_timebase_epoch());
    for (unsigned line = 0; line < HAL_CAPTURE_MAX; line++) {
        if (!(cap.masked & (1u << line))) {
            (void)restart_line(line, now);
        }
    }
}

void TIM3_IRQHandler(void) { service(TIM3, 0u); }
void TIM4_IRQHandler(void) { service(TIM4, 4u); }

unsigned hal_capture_count(void) { return HAL_CAPTURE_MAX; }

/* The events (hal/common/capture_take.h), then each masked line's interrupt on again once
 * half the queue is free. */
static inline unsigned take(hal_capture_event_t *ev, uint32_t max)
{
    const uint32_t n = hal_capture_queue_take(cap.queue, &cap.ring, ev, max);
    if (n != 0u && cap.masked != 0u && hal_ring_space(&cap.ring) >= HAL_CAPTURE_QUEUE / 2u) {
        unmask();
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
    return line < HAL_CAPTURE_MAX && stm32f4_pin_read(&stm32f4_capture_pins[line]);
}

void hal_capture_stats(hal_capture_stats_t *stats) { *stats = cap_stats; }

/* Called by hal_init() with the timers stopped. */
void stm32f4_capture_init(void)
{
    hal_ring_init(&cap.ring, HAL_CAPTURE_QUEUE);
    cap.masked = 0u;
    tim_regs_t *const tims[2] = { TIM3, TIM4 };
    for (unsigned i = 0; i < 2u; i++) {
        tim_regs_t *t = tims[i];
        uint32_t ic = TIM_CCS_INPUT_TI | TIM_ICF_N8;        /* IC prescaler 1: every edge */
        t->CCER = 0u;                                       /* CCxS writable only with CCxE=0 */
        t->CCMR1 = ic | (ic << 8);
        t->CCMR2 = ic | (ic << 8);
        uint32_t ccer = 0u;
        for (unsigned ch = 0; ch < 4u; ch++) {
            ccer |= (TIM_CCER_CCE | TIM_CCER_BOTH_EDGES) << TIM_CCER_SHIFT(ch);
        }
        t->CCER = ccer;
        t->SR = 0u;
        t->DIER = TIM_DIER_CCIE(0) | TIM_DIER_CCIE(1) | TIM_DIER_CCIE(2) | TIM_DIER_CCIE(3);
    }
    nvic_enable(IRQN_TIM3, (uint8_t)PRIO_CAPTURE);
    nvic_enable(IRQN_TIM4, (uint8_t)PRIO_CAPTURE);
}
