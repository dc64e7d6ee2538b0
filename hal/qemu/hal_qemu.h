/* QEMU-platform extras (netduinoplus2), for test images only. */
#ifndef WSP_HAL_QEMU_H
#define WSP_HAL_QEMU_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "hal/hal_board.h"

/* What the shared STM32F4 clock code ended on (HAL_CLOCK_HSI: RCC reads 0, every wait timed
 * out) and how long it took in cycles (hal_cycles units). */
hal_clock_source_t hal_qemu_clock_fallback(void);
uint32_t hal_qemu_clock_init_cycles(void);

/* Fault policy: false (default) = report on the semihosting console and exit with
 * HAL_FAULT_EXIT_BASE + vector; true = reset like the board, keeping the record. */
void hal_qemu_fault_resets(bool reset);

/* Platform-internal (wdg.c): the reset cause kept in .noinit across a reset the firmware
 * makes (HAL_RESET_* bits), and at boot the cause of this boot (then forgotten). */
void hal_qemu_reset_mark(uint32_t cause);
uint32_t hal_qemu_reset_take(void);
/* Platform-internal (time.c): the 64-bit uptime, started by hal_init() and extended in
 * every SysTick interrupt. */
void hal_qemu_uptime_init(void);
void hal_qemu_uptime_tick(void);
/* Platform-internal (time.c, for linesrc.c; called masked): emulated ns less the periods
 * QEMU skipped in WFI during runs; the step's clock at such a time, and its epoch (both in
 * 84 MHz ticks): stm32f4_step_timer() = hal_qemu_step_clock_at(now) - hal_qemu_step_epoch(). */
uint64_t hal_qemu_vtime_ns(void);
uint64_t hal_qemu_step_clock_at(uint64_t v_ns);
uint64_t hal_qemu_step_epoch(void);

/* The RAM area standing in for flash (to corrupt it on purpose in tests). */
uint8_t *hal_qemu_nvm_area(size_t *size);

#endif
