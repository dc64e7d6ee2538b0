/* QEMU bench: the virtual ASCU (firmware/vascu/vascu.c) on the virtual pin bus. It sees each pulse
 * edge at its emission time (the model tick plus the pulse latency, when a real unit would
 * see it on the pin), only once that time has come, and only channel A rising edges matter
 * to it (period measurement); its valve lines come back as drive-line events that the
 * application drains with hal_capture_pop() at the next step, as on the board. */
#include <stdbool.h>
#include <string.h>

#include "hal/hal_bench.h"
#include "hal/hal_capture.h"
#include "hal/hal_pulse.h"
#include "hal/hal_time.h"
#include "hal/hal_vpin.h"
#include "firmware/vascu/vascu.h"

static struct vascu ascu;
static bool connected;
static bool loopback;       /* outputs wired to drive lines one to one, not to the unit */
static uint32_t n_valves;
static uint8_t hold[VASCU_VALVES], vent[VASCU_VALVES];   /* levels driven so far */
/* An edge popped from the bus whose emission time is still in the future. */
static hal_vpin_edge_t held[HAL_PULSE_MAX];
static bool has_held[HAL_PULSE_MAX];

/* The unit lets go of every coil: lines it left high at the end of the last run go low (the
 * application drains these events before the next run starts). */
static void release_lines(void)
{
    for (unsigned line = 0; line < 2u * VASCU_VALVES; line++) {
        if (hal_capture_level(line)) {
            (void)hal_vpin_drive(line, 0u, false);
        }
    }
    memset(hold, 0, sizeof hold);
    memset(vent, 0, sizeof vent);
}

bool hal_bench_start(const hal_bench_config_t *cfg)
{
    struct vascu_config vc;
    n_valves = cfg->valves == 0u ? 1u : (cfg->valves < VASCU_VALVES ? cfg->valves : VASCU_VALVES);
    vascu_default_config(&vc, HAL_TICK_HZ, cfg->teeth, cfg->diameter_m, n_valves);
    vascu_init(&ascu, &vc, cfg->v0_mps);
    release_lines();
    memset(has_held, 0, sizeof has_held);
    hal_vpin_attach(true);
    connected = true;
    loopback = false;
    return true;
}

bool hal_bench_loopback(void)
{
    release_lines();
    memset(has_held, 0, sizeof has_held);
    hal_vpin_attach(true);
    connected = true;
    loopback = true;
    return true;
}

void hal_bench_stop(void)
{
    release_lines();
    hal_vpin_attach(false);
    connected = false;
    loopback = false;
}

static void take_edge(const hal_vpin_edge_t *e)
{
    if (loopback) {
        if (e->index < hal_capture_count()) {
            (void)hal_vpin_drive(e->index, e->tick, e->level != 0u);  /* full: counted there */
        }
    } else if (e->level && e->index < HAL_PULSE_CHANNEL_B(0u)) {  /* channel A: axle = index */
        vascu_pulse(&ascu, e->index, e->tick);
    }
}

static void drive(uint32_t line, uint64_t tick, uint8_t *cur, uint8_t want)
{
    if (*cur != want) {
        *cur = want;
        (void)hal_vpin_drive(line, tick, want != 0u);   /* a full queue is counted there */
    }
}

void hal_bench_step(uint64_t now)
{
    if (!connected) {
        return;
    }
    /* Every output's queue is drained (channel B too), so no push is ever refused. */
    for (unsigned o = 0; o < HAL_PULSE_MAX; o++) {
        if (has_held[o]) {
            if (held[o].tick > now) {
                continue;
            }
            take_edge(&held[o]);
            has_held[o] = false;
        }
        hal_vpin_edge_t e;
        while (hal_vpin_pulse_pop(o, &e)) {
            if (e.tick > now) {
                held[o] = e;
                has_held[o] = true;
                break;
            }
            take_edge(&e);
        }
    }
    if (!loopback && vascu_update(&ascu, now)) {
        uint64_t t = ascu.line_tick;
        for (uint32_t v = 0; v < n_valves; v++) {
            drive(2u * v, t, &hold[v], ascu.hold_line[v]);
            drive(2u * v + 1u, t, &vent[v], ascu.vent_line[v]);
        }
    }
}

uint32_t hal_bench_watchdog_trips(void)
{
    return connected && !loopback ? ascu.watchdog_trips : 0u;
}

const char *hal_bench_name(void)
{
    return !connected ? "none" : loopback ? "virtual loopback" : "virtual ascu";
}
