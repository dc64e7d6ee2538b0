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

/* The RAM area standing in for flash (to corrupt it on purpose in tests). */
uint8_t *hal_qemu_nvm_area(size_t *size);

#endif
