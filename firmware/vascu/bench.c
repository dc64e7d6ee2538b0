/* The virtual bench (bench.h): the virtual ASCU on the virtual pin bus, or the self-test's
 * loopback. Every pulse edge reaches the unit at its emission time (the model tick plus the
 * pulse latency, when a real unit would see it on the pin), once that time has come; edges
 * and the unit's control cycles are taken in time order, so a cycle measures only the edges
 * that came before it; only channel A rising edges matter to it (period measurement). Its
 * valve lines come back as drive-line events stamped with the cycle's tick, which the
 * application drains with hal_capture_pop() at the next step, as on the board. */
#include <stdio.h>
#include <string.h>

#include "firmware/vascu/bench.h"
#include "firmware/vascu/vascu.h"
#include "hal/hal_capture.h"
#include "hal/hal_pulse.h"
#include "hal/hal_vpin.h"

static struct vascu ascu;
static bool unit;           /* the virtual ASCU is on the pins */
static bool loopback;       /* outputs wired to drive lines one to one, not to the unit */
static uint32_t n_valves;
static uint8_t hold[VASCU_VALVES], vent[VASCU_VALVES];   /* levels driven so far */
static vbench_tap_fn tap;
static void *tap_ctx;
/* Per output, the oldest edge popped from the bus and not yet taken (bit out of `held` set),
 * and the earliest of them: its tick and the lowest output that holds one at that tick (the
 * one taken first). */
static hal_vpin_edge_t head[HAL_PULSE_MAX];
static uint32_t held;
static uint64_t earliest = UINT64_MAX;
static unsigned first = HAL_PULSE_MAX;

void vbench_tap(vbench_tap_fn fn, void *ctx)
{
    tap = fn;
    tap_ctx = ctx;
}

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

static void connect(bool with_unit, bool with_loopback)
{
    release_lines();
    held = 0u;
    earliest = UINT64_MAX;
    first = HAL_PULSE_MAX;
    unit = with_unit;
    loopback = with_loopback;
    hal_vpin_attach(unit || loopback || tap != NULL);
}

bool hal_bench_start(const hal_bench_config_t *cfg)
{
    struct vascu_config vc;
    n_valves = cfg->valves == 0u ? 1u : (cfg->valves < VASCU_VALVES ? cfg->valves : VASCU_VALVES);
    vascu_default_config(&vc, cfg->timer_hz, cfg->teeth, cfg->diameter_m, n_valves);
    vascu_variant(&vc, cfg->variant);
    vascu_init(&ascu, &vc, cfg->v0_mps);
    ascu.next_cycle += (uint64_t)VBENCH_PHASE_US * (cfg->timer_hz / 1000000u);
    connect(true, false);
    return true;
}

bool hal_bench_loopback(void)
{
    connect(false, true);
    return true;
}

void hal_bench_stop(void) { connect(false, false); }

static void drive(uint32_t line, uint64_t tick, uint8_t *cur, uint8_t want)
{
    if (*cur != want) {
        *cur = want;
        (void)hal_vpin_drive(line, tick, want != 0u);   /* a full queue is counted there */
        if (tap) {
            tap(tap_ctx, VBENCH_LINE, line, tick, want);
        }
    }
}

static void take_edge(const hal_vpin_edge_t *e)
{
    if (tap) {
        tap(tap_ctx, VBENCH_PULSE, e->index, e->tick, e->level);
    }
    if (loopback) {
        if (e->index < hal_capture_count()) {
            (void)hal_vpin_drive(e->index, e->tick, e->level != 0u);  /* full: counted there */
        }
    } else if (unit && e->level && e->index < HAL_PULSE_CHANNEL_B(0u)) {  /* A: axle = index */
        vascu_pulse(&ascu, e->index, e->tick);
    }
}

/* One control cycle of the unit, at its own tick t; changed lines are driven at t. Out of
 * line: the step and its edges, many more than the cycles, do not set up its registers. */
__attribute__((noinline)) static void cycle(uint64_t t)
{
    if (vascu_update(&ascu, t)) {
        for (uint32_t v = 0; v < n_valves; v++) {
            drive(2u * v, t, &hold[v], ascu.hold_line[v]);
            drive(2u * v + 1u, t, &vent[v], ascu.vent_line[v]);
        }
    }
}

/* The earliest of the held edges (none held: UINT64_MAX and HAL_PULSE_MAX). */
static void find_earliest(void)
{
    uint64_t t = UINT64_MAX;
    unsigned f = HAL_PULSE_MAX;
    for (uint32_t m = held; m != 0u; m &= m - 1u) {
        const unsigned o = (unsigned)__builtin_ctz(m);
        if (head[o].tick < t) {
            t = head[o].tick;
            f = o;
        }
    }
    earliest = t;
    first = f;
}

/* Edges and cycles in time order, up to now: the earliest due edge (at equal ticks the lowest
 * output's) before a cycle at its tick or later. The queues change only between calls
 * (nothing taken here pushes a pulse edge), so an output is popped again only when its edge
 * is taken. */
static void take_due(uint64_t now)
{
    for (;;) {
        const uint64_t next_cycle = unit ? ascu.next_cycle : UINT64_MAX;
        if (earliest <= now && held != 0u && earliest <= next_cycle) {
            const unsigned o = first;
            take_edge(&head[o]);
            if (!hal_vpin_pulse_pop(o, &head[o])) {
                held &= ~(1u << o);
            }
            find_earliest();
        } else if (next_cycle <= now) {
            cycle(next_cycle);
        } else {
            return;
        }
    }
}

/* Each output holds its oldest queued edge: the outputs holding none are popped, and the
 * usual step, where neither an edge nor a cycle is due, ends there. */
void hal_bench_step(uint64_t now)
{
    if (!unit && !loopback && tap == NULL) {
        return;
    }
    /* Every output's queue is drained as its edges come due (channel B too), so no push is
     * ever refused. */
    const uint32_t fresh = hal_vpin_pulse_pop_each(held, head);
    if (fresh != 0u) {
        held |= fresh;
        find_earliest();
    }
    if (earliest <= now || (unit && ascu.next_cycle <= now)) {
        take_due(now);
    }
}

uint32_t hal_bench_watchdog_trips(void)
{
    return unit ? ascu.watchdog_trips : 0u;
}

uint32_t hal_bench_sensor_faults(void)
{
    return unit ? ascu.sensor_faults : 0u;
}

const char *hal_bench_name(void)
{
    return unit ? "virtual ascu" : loopback ? "virtual loopback" : "none";
}

const struct vascu *vbench_unit(void)
{
    return unit ? &ascu : NULL;
}

size_t vbench_sensor_line(uint32_t axle, char *buf, size_t cap)
{
    if (!unit || axle >= VASCU_AXLES || !ascu.failed[axle] || cap == 0u) return 0u;
    static const char *const why[] = {"", "its reading changed faster than a wheelset can",
                                      "its reading is out of the diameter calibration range"};
    const uint32_t per = VASCU_AXLES / ascu.cfg.valves;
    const uint32_t other = axle ^ 1u;
    const uint32_t valve = axle / per;
    int n;
    if (ascu.failed[other]) {
        n = snprintf(buf, cap, "# wsp: speed sensor of axle %u failed at %.3f s: %s; valve %u "
                     "kept in fill (its bogie has no plausible sensor)\n", (unsigned)axle + 1u,
                     (double)ascu.t_failed[axle], why[ascu.fail_why[axle] % 3u],
                     (unsigned)valve + 1u);
    } else {
        n = snprintf(buf, cap, "# wsp: speed sensor of axle %u failed at %.3f s: %s; valve %u "
                     "run from axle %u\n", (unsigned)axle + 1u, (double)ascu.t_failed[axle],
                     why[ascu.fail_why[axle] % 3u], (unsigned)valve + 1u, (unsigned)other + 1u);
    }
    return n < 0 ? 0u : ((size_t)n < cap ? (size_t)n : cap - 1u);
}
