/* Step interrupt on SysTick (ARMv7-M B3.3), shared by the board and QEMU. SysTick counts
 * HCLK (CLKSOURCE = 1); at 168 MHz that is two cycles per 84 MHz tick, so the reload is an
 * exact whole number of ticks. */
#include "hal/hal_crit.h"
#include "hal/hal_time.h"
#include "hal/stm32f4/regs.h"
#include "hal/stm32f4/stm32f4.h"

static volatile uint32_t step_count;
static volatile uint32_t step_overruns;
static uint32_t step_period;

uint32_t hal_step_start(uint32_t rate_hz)
{
    if (rate_hz < HAL_STEP_RATE_MIN_HZ || rate_hz > HAL_STEP_RATE_MAX_HZ ||
        HAL_TICK_HZ % rate_hz != 0u || !stm32f4_step_clock_ok()) {
        return 0u;
    }
    uint32_t period = HAL_TICK_HZ / rate_hz;
    uint32_t cycles_per_tick = hal_clock_info()->sysclk_hz / HAL_TICK_HZ;

    SYSTICK->CTRL = 0u;
    SCB->SHPR[SCB_SHPR_SYSTICK] = (uint8_t)PRIO_STEP;
    SYSTICK->LOAD = cycles_per_tick * period - 1u;
    hal_crit_t c = hal_crit_enter();
    SYSTICK->VAL = 0u;                   /* any write clears the count: a full first period */
    step_count = 0u;
    step_overruns = 0u;
    step_period = period;
    stm32f4_step_epoch();
    SYSTICK->CTRL = SYSTICK_CTRL_CLKSOURCE | SYSTICK_CTRL_TICKINT | SYSTICK_CTRL_ENABLE;
    hal_crit_exit(c);
    return period;
}

void hal_step_stop(void)
{
    SYSTICK->CTRL = 0u;
    SCB->ICSR = 1u << 25;                /* PENDSTCLR: drop a step already pending */
}

uint32_t hal_step_period_ticks(void) { return step_period; }
uint32_t hal_step_count(void) { return step_count; }
uint32_t hal_step_overruns(void) { return step_overruns; }

void SysTick_Handler(void)
{
    step_count = step_count + 1u;
    app_step_irq();
    /* The next tick arrived while this step ran: it will be taken late (or merged). */
    if (SCB->ICSR & SCB_ICSR_PENDSTSET) {
        step_overruns = step_overruns + 1u;
    }
}
