/* Clock tree, RM0090 section 6: 8 MHz HSE -> PLL -> 168 MHz, with bounded waits and the HSI
 * fallback described in hal_board.h. Loop bounds are iterations of a register poll (a few
 * cycles each, at the 16 MHz HSI the code runs on here): generous on hardware, and about
 * 0.3 ms of emulated time under QEMU, where RCC reads 0 and every wait expires. */
#include "hal/stm32f4/regs.h"
#include "hal/stm32f4/stm32f4.h"

#define HSI_HZ 16000000u
#define HSE_HZ 8000000u
#define SYSCLK_HZ 168000000u

#define WAIT_HSE 50000u     /* HSE crystal start-up: 2 ms typical (datasheet), ~12 ms bound */
#define WAIT_PLL 20000u     /* PLL lock: ~100 us typical */
#define WAIT_SWITCH 5000u

static bool wait_bits(volatile uint32_t *reg, uint32_t mask, uint32_t value, uint32_t tries)
{
    while (tries-- > 0u) {
        if ((*reg & mask) == value) {
            return true;
        }
    }
    return false;
}

static hal_clock_source_t stay_on_hsi(hal_clock_info_t *info)
{
    RCC->CFGR = (RCC->CFGR & ~(RCC_CFGR_SW_MASK | RCC_CFGR_PRE_MASK)) | RCC_CFGR_SW_HSI;
    RCC->CR &= ~(RCC_CR_PLLON | RCC_CR_HSEON);
    *info = (hal_clock_info_t){ HAL_CLOCK_HSI, HSI_HZ, HSI_HZ, HSI_HZ, HSI_HZ };
    return HAL_CLOCK_HSI;
}

hal_clock_source_t stm32f4_clock_init(hal_clock_info_t *info)
{
    /* After reset the core runs on HSI with all prescalers /1 (RM0090 6.2). */
    RCC->APB1ENR |= RCC_APB1ENR_PWREN;
    PWR->CR |= PWR_CR_VOS;               /* regulator scale 1: required above 144 MHz */

    RCC->CR |= RCC_CR_HSEON;
    bool hse = wait_bits(&RCC->CR, RCC_CR_HSERDY, RCC_CR_HSERDY, WAIT_HSE);
    if (!hse) {
        RCC->CR &= ~RCC_CR_HSEON;
    }

    /* VCO input 1 MHz (M = 8 from HSE, 16 from HSI), VCO 336 MHz, P = 2 -> 168 MHz,
     * Q = 7 -> 48 MHz (USB, SDIO). PLLCFGR may only change while the PLL is off. */
    RCC->CR &= ~RCC_CR_PLLON;
    uint32_t fields = (hse ? (8u | RCC_PLLCFGR_PLLSRC_HSE) : 16u) | (336u << 6) | (0u << 16) |
                      (7u << 24);
    /* M [5:0], N [14:6], P [17:16], SRC [22], Q [27:24]; the reserved bits keep their reset
     * value (bit 29 resets to 1), as RM0090 6.3.2 asks. */
    RCC->PLLCFGR = (RCC->PLLCFGR & ~0x0F437FFFu) | fields;
    RCC->CR |= RCC_CR_PLLON;
    if (!wait_bits(&RCC->CR, RCC_CR_PLLRDY, RCC_CR_PLLRDY, WAIT_PLL)) {
        return stay_on_hsi(info);
    }

    /* 5 wait states at 168 MHz and 2.7-3.6 V (RM0090 table 10); read it back before raising
     * the clock, as RM0090 3.5.1 asks. */
    FLASH_IF->ACR = 5u | FLASH_ACR_PRFTEN | FLASH_ACR_ICEN | FLASH_ACR_DCEN;
    if ((FLASH_IF->ACR & FLASH_ACR_LATENCY_MASK) != 5u) {
        return stay_on_hsi(info);
    }
    RCC->CFGR = (RCC->CFGR & ~RCC_CFGR_PRE_MASK) | RCC_CFGR_HPRE_DIV1 | RCC_CFGR_PPRE1_DIV4 |
                RCC_CFGR_PPRE2_DIV2;
    RCC->CFGR = (RCC->CFGR & ~RCC_CFGR_SW_MASK) | RCC_CFGR_SW_PLL;
    if (!wait_bits(&RCC->CFGR, RCC_CFGR_SWS_MASK, RCC_CFGR_SWS_PLL, WAIT_SWITCH)) {
        return stay_on_hsi(info);
    }
    /* APB1 prescaler != 1, so its timers run at 2 x PCLK1 (RM0090 6.2). */
    *info = (hal_clock_info_t){ hse ? HAL_CLOCK_HSE_PLL : HAL_CLOCK_HSI_PLL, SYSCLK_HZ,
                                SYSCLK_HZ / 4u, SYSCLK_HZ / 2u, SYSCLK_HZ / 2u };
    return info->source;
}
