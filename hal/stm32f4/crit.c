/* Critical sections on PRIMASK (ARMv7-M B5.2: MRS/MSR PRIMASK, CPSID i). */
#include "hal/hal_crit.h"

hal_crit_t hal_crit_enter(void)
{
    uint32_t primask;
    __asm__ volatile("mrs %0, primask\n"
                     "cpsid i"
                     : "=r"(primask)
                     :
                     : "memory");
    return primask;
}

void hal_crit_exit(hal_crit_t saved)
{
    __asm__ volatile("msr primask, %0" : : "r"(saved) : "memory");
}
