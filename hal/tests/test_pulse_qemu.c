/* The board's pulse-output driver (hal/stm32f4/pulse.c) on QEMU's TIM2, run under
 * -icount shift=0 (make hal-test-pulse): there CNT counts one per instruction and never sets
 * a compare flag, and the model keeps CCMRx and CCRx as written, so the register sequence
 * of arming an edge can be read back and its path counted exactly:
 * - an edge far ahead is armed with its level's mode (set active / set inactive on match)
 *   and its own compare value, never toggle mode; the next edge waits in the queue;
 * - an edge whose compare the counter has passed by the time it is read again (here: built
 *   with HAL_PULSE_LATE_MARGIN 2 ticks, shorter than the path) is forced to its level at
 *   once, counted late and forced, and the channel parked, with nothing left armed;
 * - the arming path (CNT read, compare computed, CCR written, CNT read) in instructions, the
 *   figure HAL_PULSE_LATE_MARGIN (64 ticks in the images) must exceed twice over;
 * - a channel with nothing armed is parked in forced mode at the level it shows (so CCMR
 *   says what the pin holds): at boot forced low;
 * - a stop (hal_pulse_flush) leaves nothing armed or queued, the interrupt off, the channel
 *   forced at the level of the last edge emitted: an armed edge whose compare the counter
 *   has not reached is dropped, one it has reached counts as emitted;
 * - hal_pulse_set_level forces the level at once, one edge or none; hal_pulse_begin keeps
 *   every level (no forced-low step at a run's start) and clears the counts. */
#include <stdio.h>

#include "hal/hal_board.h"
#include "hal/hal_pulse.h"
#include "hal/hal_time.h"
#include "hal/stm32f4/regs.h"
#include "hal/stm32f4/stm32f4.h"
#include "tests/check.h"

/* Fakes of what pulse.c and time.c use from the step and the clock code. */
uint32_t hal_step_period_ticks(void) { return 8400u; }
static const hal_clock_info_t clock = { .source = HAL_CLOCK_QEMU, .sysclk_hz = 168000000u,
                                        .pclk1_hz = 42000000u, .pclk2_hz = 84000000u,
                                        .timclk_hz = 84000000u };
const hal_clock_info_t *hal_clock_info(void) { return &clock; }
void stm32f4_timebase_overflow_irq(void);

#define IMAGE_MARGIN 64u   /* HAL_PULSE_LATE_MARGIN of the images (hal_pulse.h) */

static uint32_t oc1m(void) { return TIM2->CCMR1 & TIM_OCM_MASK; }
static uint32_t oc2m(void) { return (TIM2->CCMR1 >> 8) & TIM_OCM_MASK; }
static uint32_t oc3m(void) { return TIM2->CCMR2 & TIM_OCM_MASK; }

/* Stop and start: output 0 has an edge armed 1 ms ahead and one queued, output 2 one armed
 * whose compare the counter passes before the stop (QEMU sets no match flag: the counter
 * says it). */
static void check_stop_start(void)
{
    hal_pulse_pin_t pin;
    hal_pulse_stats_t st;
    hal_pulse_begin();
    uint64_t now = stm32f4_timebase_now();
    uint64_t tick = now + 1000000u;
    CHECK(hal_pulse_push(0u, tick, true) && hal_pulse_push(0u, tick + 4200u, false));
    uint64_t soon = now - hal_pulse_latency_ticks() + 20000u;    /* due 20000 ticks on */
    CHECK(hal_pulse_push(2u, soon, true));
    CHECK(oc1m() == TIM_OCM_ACTIVE && oc3m() == TIM_OCM_ACTIVE);
    CHECK(TIM2->CCR[2] == (uint32_t)(soon + hal_pulse_latency_ticks()));
    while (stm32f4_timebase_now() < now + 20100u) {
    }
    hal_pulse_flush();
    CHECK(hal_pulse_pending(0u) == 0u && hal_pulse_pending(2u) == 0u);
    CHECK((TIM2->DIER & (TIM_DIER_CCIE(0) | TIM_DIER_CCIE(2))) == 0u);
    CHECK(oc1m() == TIM_OCM_FORCE_LOW);             /* not reached: dropped, still low */
    hal_pulse_pin(0u, &pin);
    CHECK(pin.level == 0u && pin.edges == 0u && pin.open == 0u);
    CHECK(oc3m() == TIM_OCM_FORCE_HIGH);            /* reached: emitted, held high */
    hal_pulse_pin(2u, &pin);
    CHECK(pin.level == 1u && pin.edges == 1u);
    /* The level held: pushing it again is redundant, arms nothing. */
    CHECK(hal_pulse_push(2u, tick, true) && hal_pulse_pending(2u) == 0u);
    CHECK(oc3m() == TIM_OCM_FORCE_HIGH);
    /* Priming at a run's start: straight to the level, no forced-low step in between. */
    hal_pulse_set_level(0u, true);
    CHECK(oc1m() == TIM_OCM_FORCE_HIGH && hal_pulse_pending(0u) == 0u);
    hal_pulse_set_level(0u, true);
    hal_pulse_pin(0u, &pin);
    CHECK(pin.level == 1u && pin.edges == 1u);
    hal_pulse_begin();
    CHECK(oc1m() == TIM_OCM_FORCE_HIGH && oc3m() == TIM_OCM_FORCE_HIGH);
    hal_pulse_pin(0u, &pin);
    hal_pulse_stats(2u, &st);
    CHECK(pin.level == 1u && pin.edges == 0u && st.pushed == 0u && st.redundant == 0u);
    /* The next edge arms from the held level: a falling one. */
    CHECK(hal_pulse_push(0u, tick, false) && oc1m() == TIM_OCM_INACTIVE);
    hal_pulse_flush();
    CHECK(oc1m() == TIM_OCM_FORCE_HIGH);
}

/* A step's edges in one call (hal_pulse_push_edges), over more than one critical section:
 * each routed from its sensor signal to its output and armed or queued as hal_pulse_push
 * does, in order; refused (counted) where the signal is out of range or the queue full;
 * redundant where the level stays. */
static void check_batch(void)
{
    hal_pulse_stats_t st;
    hal_pulse_reset();                               /* every output low, nothing queued */
    uint64_t tick = stm32f4_timebase_now() + 1000000u;
    const uint32_t lat = hal_pulse_latency_ticks();
    const hal_pulse_edge_t mixed[] = {
        {tick, 0u, 1u},         /* axle 0 A: output 0, armed */
        {tick + 100u, 1u, 1u},  /* axle 0 B: output 4 */
        {tick + 200u, 0u, 1u},  /* redundant */
        {tick + 250u, 8u, 1u},  /* no such signal: refused */
        {tick + 4200u, 0u, 0u}, /* queued behind the armed one */
        {tick + 300u, 2u, 3u},  /* axle 1 A: output 1; the level is bit 0 */
    };
    CHECK(hal_pulse_push_edges(mixed, 6u) == 1u);
    CHECK(TIM2->CCR[0] == (uint32_t)(tick + lat) && oc1m() == TIM_OCM_ACTIVE &&
          hal_pulse_pending(0u) == 2u);
    hal_pulse_stats(0u, &st);
    CHECK(st.pushed == 2u && st.redundant == 1u && st.dropped == 0u);
    CHECK(TIM2->CCR[1] == (uint32_t)(tick + 300u + lat) && oc2m() == TIM_OCM_ACTIVE &&
          hal_pulse_pending(1u) == 1u);
    CHECK(hal_pulse_pending(4u) == 1u && hal_pulse_pending(2u) == 0u);
    hal_pulse_stats(4u, &st);
    CHECK(st.pushed == 1u);
    /* Output 2 (axle 2 A, signal 4): one armed, 32 queued, then low refused, high redundant. */
    hal_pulse_edge_t full[HAL_PULSE_QUEUE + 3u];
    for (unsigned i = 0; i < HAL_PULSE_QUEUE + 3u; i++) {
        full[i] = (hal_pulse_edge_t){tick + 1000u * i, 4u, (uint8_t)((i & 1u) == 0u)};
    }
    CHECK(hal_pulse_push_edges(full, HAL_PULSE_QUEUE + 3u) == 1u);
    hal_pulse_stats(2u, &st);
    CHECK(st.pushed == HAL_PULSE_QUEUE + 1u && st.dropped == 1u && st.redundant == 1u &&
          hal_pulse_pending(2u) == HAL_PULSE_QUEUE + 1u);
    CHECK(TIM2->CCR[2] == (uint32_t)(tick + lat) && oc3m() == TIM_OCM_ACTIVE);
    hal_pulse_flush();
    CHECK(hal_pulse_pending(0u) == 0u && hal_pulse_pending(2u) == 0u &&
          oc3m() == TIM_OCM_FORCE_LOW);
}

int main(void)
{
    stm32f4_timebase_init();
    stm32f4_pins_init();
    stm32f4_pulse_init();
    CHECK(hal_pulse_count() == 8u);                  /* the lqfp100 pinout: all outputs */
    CHECK(oc1m() == TIM_OCM_FORCE_LOW && oc2m() == TIM_OCM_FORCE_LOW);

    /* An edge 1 ms ahead on output 0 (TIM2 CH1): armed at its own tick, set active. */
    uint64_t now = stm32f4_timebase_now();
    uint64_t tick = now + 1000000u;
    CHECK(hal_pulse_push(0u, tick, true));
    uint32_t due = (uint32_t)(tick + hal_pulse_latency_ticks());
    CHECK(TIM2->CCR[0] == due);
    CHECK(oc1m() == TIM_OCM_ACTIVE);
    CHECK((TIM2->DIER & TIM_DIER_CCIE(0)) != 0u);
    /* The falling edge after it waits in the queue: the compare still holds the first. */
    CHECK(hal_pulse_push(0u, tick + 4200u, false));
    CHECK(hal_pulse_pending(0u) == 2u && TIM2->CCR[0] == due && oc1m() == TIM_OCM_ACTIVE);
    hal_pulse_stats_t st;
    hal_pulse_stats(0u, &st);
    CHECK(st.pushed == 2u && st.late == 0u && st.forced == 0u);
    /* The arming path in instructions: CNT counts one per instruction here. */
    printf("arming path: %u instructions from the CNT read to the CNT read after the CCR "
           "write\n", (unsigned)st.arm_ticks_max);
    CHECK(st.arm_ticks_max >= 4u);
    /* On the board a tick is 2 core cycles: even at 4 cycles per instruction (flash wait
     * states, the APB1 accesses) the path must take at most half the images' margin. */
    uint32_t worst_ticks = st.arm_ticks_max * 4u / 2u;
    CHECK(2u * worst_ticks <= IMAGE_MARGIN);

    /* A falling edge already due on output 1 (TIM2 CH2), with the margin this test is built
     * with (2 ticks, shorter than the path): the counter passes the compare before it is
     * read again and no match flag comes, so the level is forced now. */
    while (stm32f4_timebase_now() < 100000u) {
    }
    uint64_t past = stm32f4_timebase_now() - hal_pulse_latency_ticks() - 1000u;
    CHECK(hal_pulse_push(1u, past, true));           /* due 1000 ticks ago */
    hal_pulse_stats(1u, &st);
    CHECK(st.late == 1u && st.forced == 1u);
    CHECK(oc2m() == TIM_OCM_FORCE_HIGH);             /* the level forced, and held */
    CHECK(hal_pulse_pending(1u) == 0u && (TIM2->DIER & TIM_DIER_CCIE(1)) == 0u);
    /* The push after it arms again, with the mode of its own level. */
    CHECK(hal_pulse_push(1u, tick, false));
    CHECK(oc2m() == TIM_OCM_INACTIVE && TIM2->CCR[1] == due);
    hal_pulse_stats(1u, &st);
    CHECK(st.pushed == 2u && st.forced == 1u);

    check_stop_start();
    check_batch();

    /* Reset: every channel forced low, nothing pending, statistics cleared. */
    hal_pulse_reset();
    CHECK(oc1m() == TIM_OCM_FORCE_LOW && oc2m() == TIM_OCM_FORCE_LOW);
    CHECK(hal_pulse_pending(0u) == 0u && hal_pulse_pending(1u) == 0u);
    hal_pulse_stats(0u, &st);
    CHECK(st.pushed == 0u && st.arm_ticks_max == 0u);
    return check_report("test_pulse_qemu");
}
