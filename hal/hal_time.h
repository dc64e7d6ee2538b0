/* Time base: the fixed-rate step interrupt, model time in timer ticks, a cycle counter.
 *
 * One time unit for everything the application schedules or timestamps: the TICK, one period
 * of the board's timer clock HAL_TICK_HZ (84 MHz = 11.9 ns on F405/F407 boards at 168 MHz,
 * 90 MHz on the F446 at 180 MHz, 100 MHz on the F411 at 100 MHz). Model tick 0 is the moment hal_step_start() started the
 * step interrupt; step k (k = 0, 1, ...) is called about (k + 1) periods later and advances the
 * model over [k P, (k + 1) P) where P = hal_step_period_ticks(). Pulse outputs are emitted
 * hal_pulse_latency_ticks() after their model time (hal_pulse.h); captured drive-line edges
 * are timestamped in the same model ticks without latency (hal_capture.h).
 *
 * Board: the step interrupt is SysTick at HCLK (168 MHz = 2 ticks per cycle pair, reload
 * 2 P - 1), the tick counter is TIM2 (32 bit, extended to 64 bit by its overflow interrupt),
 * the cycle counter is DWT->CYCCNT (168 MHz). QEMU: SysTick as on the board (QEMU runs its
 * SysTick at 168 MHz), model ticks counted from the steps, cycle counter TIM2->CNT, which
 * QEMU counts at 1 GHz of emulated time; under -icount shift=0 that is one count per
 * instruction. Host: the caller drives the steps (hal_host_step(), hal/host/hal_host.h), the
 * cycle counter is CLOCK_MONOTONIC in ns. */
#ifndef WSP_HAL_TIME_H
#define WSP_HAL_TIME_H

#include <stdint.h>

#include "hal/hal_status.h"

/* A board build takes the timer clock from its board file (BOARD_TIMCLK_HZ,
 * hal/stm32f4/boards/NAME/board.mk); QEMU's STM32F405 model and the host run at 84 MHz. */
#ifdef BOARD_TIMCLK_HZ
#define HAL_TICK_HZ BOARD_TIMCLK_HZ
#else
#define HAL_TICK_HZ 84000000u
#endif
#define HAL_STEP_RATE_DEFAULT_HZ 10000u
#define HAL_STEP_RATE_MIN_HZ 100u
#define HAL_STEP_RATE_MAX_HZ 50000u

/* Defined by the application: called once per step from the step interrupt, which has the
 * lowest interrupt priority (pulse, capture and UART interrupts preempt it). */
void app_step_irq(void);

/* Start the step interrupt at rate_hz and set model tick 0 to now. rate_hz must divide
 * HAL_TICK_HZ exactly (so the step is a whole number of ticks) and lie in
 * [HAL_STEP_RATE_MIN_HZ, HAL_STEP_RATE_MAX_HZ]. Returns HAL_OK (the period in ticks, 8400 at
 * 10 kHz, from hal_step_period_ticks()), HAL_ERR_PARAM for a bad rate or HAL_ERR_CLOCK on the
 * degraded HSI clock (nothing started, the last period kept). Restarting resets the step
 * count. */
int hal_step_start(uint32_t rate_hz);

/* Stop the step interrupt (an interrupt already running completes). */
void hal_step_stop(void);

/* Period of the running (or last started) step in ticks; 0 before the first start. */
uint32_t hal_step_period_ticks(void);

/* Step interrupts taken since hal_step_start() (wraps after 2^32). */
uint32_t hal_step_count(void);

/* Steps that ended with the next step interrupt already pending: the step overran its period
 * (one or more periods were lost if it overran by more than one period). */
uint32_t hal_step_overruns(void);

/* Step periods lost since hal_step_start(), by the timer (board: TIM2, the pulse and capture
 * time base; QEMU: TIM2's emulated time): a step interrupt taken one or more whole periods
 * after its due time (an overrun merged the ticks in between, or the step was held off that
 * long), so those periods were never stepped. Each lost period moves model tick 0 on by one
 * period, so model time and the pins' time stay together: the edges of the next steps keep
 * their spacing instead of all falling due at once, and captures are not stamped ahead of the
 * model. The run is then no longer real time (the application says so). */
uint32_t hal_step_slips(void);

/* Step periods the platform itself skipped while the CPU slept, taken off the step's clock
 * and not counted as slips (QEMU: its WFI wakes a period late under -icount; board: 0). */
uint32_t hal_step_idle_skipped(void);

/* Model time now, in ticks since hal_step_start(). */
uint64_t hal_ticks_now(void);

/* Time since hal_init() in us (board: the TIM2 time base; QEMU: emulated time; host: the
 * process's monotonic clock). */
uint64_t hal_uptime_us(void);

/* Free-running 32-bit cycle counter (wraps) and its rate: for measuring durations only. */
uint32_t hal_cycles(void);
uint32_t hal_cycles_hz(void);

#endif
