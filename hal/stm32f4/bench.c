/* Board bench: the real WSP unit is wired to the pins (pinout: pins.c), so there is no
 * virtual unit to run. */
#include "hal/hal_bench.h"

bool hal_bench_start(const hal_bench_config_t *cfg)
{
    (void)cfg;
    return false;
}

/* The self-test's jumper wires are real: nothing to connect. */
bool hal_bench_loopback(void) { return false; }

void hal_bench_stop(void) {}

void hal_bench_step(uint64_t now) { (void)now; }

uint32_t hal_bench_watchdog_trips(void) { return 0u; }

uint32_t hal_bench_sensor_faults(void) { return 0u; }

const char *hal_bench_name(void) { return "ascu pins"; }
