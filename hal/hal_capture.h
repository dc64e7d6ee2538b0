/* Drive-line capture: the dump-valve coil lines coming back from the WSP unit (up to 8: a
 * hold and a vent line per valve).
 *
 * Every edge becomes an event (line, model tick, level after the edge), drained in arrival
 * order with hal_capture_take() (or one at a time, hal_capture_pop()). Ticks are in the
 * hal_time.h time base (model tick 0 = the step start), without the pulse-output latency. Step
 * k runs about (k + 1) periods after the start (hal_time.h), so an edge that arrives while it
 * runs is stamped inside [(k+1)P, (k+2)P) and is seen by step k+1, the step that advances the
 * model over that interval: within one step.
 *
 * Board: TIM3 CH1-4 (lines 0-3) and TIM4 CH1-4 (lines 4-7) in input capture on both edges,
 * input filter 8 samples at the timer clock (84 MHz: rejects glitches < 95 ns, adds a constant
 * 8 ticks).
 * TIM3/TIM4 are 16 bit; they are started by TIM2's enable (master/slave trigger mode, RM0090
 * 18.3.15) with the same prescaler, so their counters equal TIM2's low 16 bits at every tick.
 * The ISR extends a capture c to 64 bits against TIM2's extended count now:
 *         t = now - (uint16_t)(now - c)
 * which is exact while the event is serviced within 65536 ticks (780 us) of the edge; the
 * capture interrupts preempt the step, so this holds. The level is read from the pin (IDR)
 * in the ISR. A second edge on the same line before the ISR ran (overcapture, < ~1 us apart:
 * contact bounce) loses the first timestamp; it is counted, and the level read is still the
 * pin's. Filtering bounce and PWM holding current is the application's job.
 * A chattering line cannot take the CPU: an edge that finds the queue full is dropped and
 * turns its line's capture interrupt off (counted in `masked`); every edge of that line until
 * a take has freed half the queue is lost too (counted in `dropped`: at least one per
 * interrupt-off stretch in which the line moved, the board cannot tell how many more).
 * Then the interrupt is turned on again and one event with the line's level then is queued
 * (board: stamped at that moment; virtual pin bus: at the line's last edge), so the level the
 * application tracks is right again. So a line costs at most one interrupt per queue slot.
 * QEMU and host: the virtual pin bus (hal_vpin.h) supplies the events, counted the same way. */
#ifndef WSP_HAL_CAPTURE_H
#define WSP_HAL_CAPTURE_H

#include <stdbool.h>
#include <stdint.h>

#define HAL_CAPTURE_MAX 8u
#define HAL_CAPTURE_QUEUE 64u    /* events, all lines together (power of two) */

typedef struct {
    uint64_t tick;      /* model tick of the edge */
    uint8_t line;       /* 0 .. HAL_CAPTURE_MAX-1 */
    uint8_t level;      /* 1 = line high (energised) after the edge */
} hal_capture_event_t;

typedef struct {
    uint32_t events;        /* events queued */
    uint32_t dropped;       /* events lost: queue full */
    uint32_t overcaptures;  /* edges lost: a second edge before the first was serviced */
    uint32_t masked;        /* a line's interrupt turned off: its event found the queue full */
} hal_capture_stats_t;

unsigned hal_capture_count(void);

/* Take the oldest events, up to HAL_CAPTURE_TAKE, into ev[0..n) in arrival order; returns n
 * (0: none). Events that arrive while it copies are left for the next call; a masked line's
 * interrupt is turned on again once the take has left half the queue free. Call from one
 * context only (the step). */
#define HAL_CAPTURE_TAKE 8u
unsigned hal_capture_take(hal_capture_event_t ev[HAL_CAPTURE_TAKE]);

/* As hal_capture_take(), one event at most: false if none. */
bool hal_capture_pop(hal_capture_event_t *ev);

/* Current level of a line (board: the pin now; virtual bus: the last level driven). */
bool hal_capture_level(unsigned line);

void hal_capture_stats(hal_capture_stats_t *stats);

#endif
