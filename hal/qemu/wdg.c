/* QEMU watchdog: the IWDG is not modeled by QEMU (writes are ignored), so there is nothing
 * to start or feed; both calls are no-ops and start reports success so the application's
 * code path is the same as on the board. */
#include "hal/hal_status.h"
#include "hal/hal_wdg.h"

int hal_wdg_start(uint32_t timeout_ms)
{
    return (timeout_ms == 0u || timeout_ms > 32000u) ? HAL_ERR_PARAM : HAL_OK;
}

void hal_wdg_kick(void) {}
