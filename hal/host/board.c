/* Host "board": nothing to bring up. The tick unit is HAL_TICK_HZ (hal/hal_time.h: the
 * F405/F407 boards' 84 MHz), so model time means the same thing on the host, QEMU and the
 * default board. */
#include <stdlib.h>

#include "hal/hal_board.h"
#include "hal/hal_status.h"
#include "hal/hal_time.h"

static const hal_clock_info_t host_clock = { .source = HAL_CLOCK_HOST, .sysclk_hz = 168000000u,
    .pclk1_hz = 42000000u, .pclk2_hz = 84000000u, .timclk_hz = HAL_TICK_HZ };

int hal_init(void) { return HAL_OK; }
const hal_clock_info_t *hal_clock_info(void) { return &host_clock; }
uint32_t hal_reset_flags(void) { return 0u; }
const char *hal_platform(void) { return "host"; }
void hal_idle(void) {}
void hal_reset(void) { exit(0); }
