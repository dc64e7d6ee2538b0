/* QEMU netduinoplus2 bring-up. QEMU models the core, NVIC, SysTick, FPU and USARTs, not
 * RCC/GPIO/timers (see the project notes), so this runs the shared clock code only to show
 * that its bounded waits fall back quickly, then reports QEMU's fixed 168 MHz. */
#include "hal/common/hal_internal.h"
#include "hal/hal_board.h"
#include "hal/hal_fault.h"
#include "hal/hal_pulse.h"
#include "hal/hal_semihost.h"
#include "hal/hal_status.h"
#include "hal/hal_time.h"
#include "hal/hal_uart.h"
#include "hal/qemu/hal_qemu.h"
#include "hal/stm32f4/regs.h"
#include "hal/stm32f4/stm32f4.h"

static const hal_clock_info_t qemu_clock = { .source = HAL_CLOCK_QEMU, .sysclk_hz = 168000000u,
    .pclk1_hz = 42000000u, .pclk2_hz = 84000000u, .timclk_hz = HAL_TICK_HZ };
static hal_clock_source_t fallback_source;
static uint32_t fallback_cycles;
static uint32_t reset_flags;

int hal_init(void)
{
    reset_flags = hal_qemu_reset_take();
    hal_qemu_uptime_init();
    hal_clock_info_t probed;
    uint32_t t0 = hal_cycles();
    fallback_source = stm32f4_clock_init(&probed);
    fallback_cycles = hal_cycles() - t0;
    hal_pulse_reset();
    (void)hal_uart_init(HAL_UART_BAUD_DEFAULT);
    stm32f4_idle_tick_start();
    __asm__ volatile("cpsie i" ::: "memory");
    return HAL_OK;
}

const hal_clock_info_t *hal_clock_info(void) { return &qemu_clock; }
uint32_t hal_reset_flags(void) { return reset_flags; }
const char *hal_platform(void) { return "qemu"; }
/* hal_idle(): time.c (it corrects the step's clock for QEMU's WFI). */

void hal_reset(void)
{
    hal_qemu_reset_mark(HAL_RESET_SOFTWARE);
    DSB();
    SCB->AIRCR = SCB_AIRCR_SYSRESET;     /* QEMU resets the machine; RAM keeps its contents */
    DSB();
    for (;;) {
    }
}

hal_clock_source_t hal_qemu_clock_fallback(void) { return fallback_source; }
uint32_t hal_qemu_clock_init_cycles(void) { return fallback_cycles; }

