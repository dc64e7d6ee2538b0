/* Host time base: steps are driven by the caller (hal_host_step()), model time is the step
 * count times the period, the cycle counter is CLOCK_MONOTONIC in ns. */
#include <time.h>

#include "hal/hal_time.h"
#include "hal/host/hal_host.h"

static uint32_t step_period;
static uint32_t step_count;
static bool step_running;

int hal_step_start(uint32_t rate_hz)
{
    if (rate_hz < HAL_STEP_RATE_MIN_HZ || rate_hz > HAL_STEP_RATE_MAX_HZ ||
        HAL_TICK_HZ % rate_hz != 0u) {
        return HAL_ERR_PARAM;
    }
    step_period = HAL_TICK_HZ / rate_hz;
    step_count = 0u;
    step_running = true;
    return HAL_OK;
}

void hal_step_stop(void) { step_running = false; }
uint32_t hal_step_period_ticks(void) { return step_period; }
uint32_t hal_step_count(void) { return step_count; }
uint32_t hal_step_overruns(void) { return 0u; }
uint64_t hal_ticks_now(void) { return (uint64_t)step_count * step_period; }

bool hal_host_step(void)
{
    if (!step_running) {
        return false;
    }
    step_count++;
    app_step_irq();
    return true;
}

uint32_t hal_cycles(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint32_t)((uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec);
}

uint32_t hal_cycles_hz(void) { return 1000000000u; }

uint64_t hal_uptime_us(void)
{
    static uint64_t t0;
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    uint64_t us = (uint64_t)ts.tv_sec * 1000000u + (uint64_t)ts.tv_nsec / 1000u;
    if (t0 == 0u) {
        t0 = us;
    }
    return us - t0;
}
