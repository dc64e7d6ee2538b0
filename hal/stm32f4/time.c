/* Board time base: TIM2 as the 64-bit tick counter (its overflow interrupt, serviced in
 * pulse.c's TIM2_IRQHandler, increments the high word), TIM3/TIM4/TIM5 started by TIM2's
 * enable so all four count the same ticks of the board's timer clock (RM0090 18.3.15, "using one timer to enable
 * another": TIM2 MMS = enable, slaves SMS = trigger mode; TIM3 and TIM4 take TIM2 on ITR1,
 * TIM5 on ITR0, RM0090 table 93). Cycle counter: DWT->CYCCNT.
 * Not verifiable under QEMU (its timers are not modeled); on hardware the slaves may start a
 * fixed tick or two after TIM2 (trigger resynchronisation): a pulse output looped back to a
 * capture input measures that constant (captured tick - pushed tick - latency). */
#include "hal/common/timecalc.h"
#include "hal/hal_crit.h"
#include "hal/hal_time.h"
#include "hal/stm32f4/regs.h"
#include "hal/stm32f4/stm32f4.h"

static volatile uint32_t tb_high;
static uint64_t tb_epoch;

void stm32f4_timebase_init(void)
{
    RCC->APB1ENR |= RCC_APB1ENR_TIM2EN | RCC_APB1ENR_TIM3EN | RCC_APB1ENR_TIM4EN |
                    RCC_APB1ENR_TIM5EN;
    (void)RCC->APB1ENR;
    tim_regs_t *const all[4] = { TIM2, TIM3, TIM4, TIM5 };
    for (unsigned i = 0; i < 4u; i++) {
        tim_regs_t *t = all[i];
        t->CR1 = TIM_CR1_URS;            /* stopped; only overflows raise UIF */
        t->DIER = 0u;
        t->PSC = 0u;
        t->ARR = (t == TIM2 || t == TIM5) ? 0xFFFFFFFFu : 0xFFFFu;
        t->EGR = TIM_EGR_UG;             /* load PSC/ARR, zero the counter */
        t->CNT = 0u;
        t->SR = 0u;
    }
    /* A debugger halt stops the time base and every timer on it, so edges and captures stay
     * where they were relative to the model and nothing is emitted or lost during the halt. */
    DBGMCU_APB1_FZ |= DBGMCU_APB1_FZ_TIM2_STOP | DBGMCU_APB1_FZ_TIM3_STOP |
                      DBGMCU_APB1_FZ_TIM4_STOP | DBGMCU_APB1_FZ_TIM5_STOP;
    TIM2->CR2 = TIM_CR2_MMS_ENABLE;
    TIM3->SMCR = TIM_SMCR_TS(1) | TIM_SMCR_SMS_TRIGGER;
    TIM4->SMCR = TIM_SMCR_TS(1) | TIM_SMCR_SMS_TRIGGER;
    TIM5->SMCR = TIM_SMCR_TS(0) | TIM_SMCR_SMS_TRIGGER;
    tb_high = 0u;
    tb_epoch = 0u;
}

void stm32f4_timebase_start(void)
{
    TIM2->DIER |= TIM_DIER_UIE;
    TIM2->CR1 = TIM_CR1_URS | TIM_CR1_CEN;   /* TRGO: TIM3, TIM4, TIM5 start on this tick */
    nvic_enable(IRQN_TIM2, (uint8_t)PRIO_PULSE);
}

void stm32f4_timebase_overflow_irq(void)
{
    TIM2->SR = ~TIM_SR_UIF;
    tb_high = tb_high + 1u;
}

uint64_t stm32f4_timebase_now(void)
{
    hal_crit_t c = hal_crit_enter();
    uint32_t high = tb_high;
    uint32_t count = TIM2->CNT;
    bool pending = (TIM2->SR & TIM_SR_UIF) != 0u;
    hal_crit_exit(c);
    return timecalc_extend32(high, count, pending);
}

uint64_t stm32f4_timebase_epoch(void) { return tb_epoch; }

void stm32f4_step_epoch(void) { tb_epoch = stm32f4_timebase_now(); }

uint32_t hal_step_idle_skipped(void) { return 0u; }

uint64_t stm32f4_step_timer(void) { return stm32f4_timebase_now() - tb_epoch; }

/* Masked: the capture and pulse interrupts read the epoch (64 bit, two words). */
void stm32f4_step_epoch_shift(uint32_t ticks)
{
    hal_crit_t c = hal_crit_enter();
    tb_epoch += ticks;
    hal_crit_exit(c);
}

bool stm32f4_step_clock_ok(void)
{
    const hal_clock_info_t *ci = hal_clock_info();
    return ci->timclk_hz == HAL_TICK_HZ && ci->sysclk_hz % HAL_TICK_HZ == 0u;
}

uint64_t hal_ticks_now(void) { return stm32f4_timebase_now() - tb_epoch; }

uint32_t hal_cycles(void) { return DWT->CYCCNT; }

uint64_t hal_uptime_us(void) { return stm32f4_timebase_now() / (HAL_TICK_HZ / 1000000u); }

uint32_t hal_cycles_hz(void) { return hal_clock_info()->sysclk_hz; }
