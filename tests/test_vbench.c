/* The virtual bench (firmware/vascu/bench.c) on the virtual pin bus (hal/common/vpin.c), as
 * the QEMU image and host-sim run it, with a fake 10 kHz time base:
 *   - a recorder sees every pulse edge once its emission time (model tick + 2 steps) has come,
 *     never earlier, and all edges of all outputs in time order, whatever order they were
 *     pushed in;
 *   - an edge on an output whose queue was empty is taken in its place in time; edges of
 *     two outputs at one tick are taken lowest output first;
 *   - the loopback drives line k at the emission time of output k's edges;
 *   - the virtual ASCU, shown a slide on axle 1 (half the others' speed), vents valve 1 at a
 *     control-cycle tick: cycle + VBENCH_PHASE_US after the start, not on a step boundary;
 *     the capture queue carries that tick; an edge emitted at a cycle's tick is seen by that
 *     cycle, one emitted one tick after it only by the next (its period would read as 1000
 *     times the speed);
 *   - with no unit and no recorder the bus is a sink (nothing queued, nothing driven). */
#include <string.h>

#include "firmware/vascu/bench.h"
#include "firmware/vascu/vascu.h"
#include "hal/hal_capture.h"
#include "hal/hal_pulse.h"
#include "hal/hal_time.h"
#include "hal/hal_vpin.h"
#include "tests/check.h"

#define P 8400u                  /* ticks per step at 10 kHz, 84 MHz */
#define HZ 84000000u

uint32_t hal_step_period_ticks(void) { return P; }
/* The pin bus's flush and priming read the time base; this test uses neither. */
uint64_t hal_ticks_now(void) { return 0u; }

struct seen {
    enum vbench_pin kind;
    unsigned index;
    uint64_t tick;
    uint8_t level;
};
static struct seen rec[4096];
static unsigned n_rec;

static void tap(void *ctx, enum vbench_pin kind, unsigned index, uint64_t tick, uint8_t level)
{
    (void)ctx;
    if (n_rec < sizeof rec / sizeof rec[0]) {
        rec[n_rec++] = (struct seen){kind, index, tick, level};
    }
}

static void drain_captures(void)
{
    hal_capture_event_t ev;
    while (hal_capture_pop(&ev)) {
    }
}

int main(void)
{
    /* Recorder only (wsp off): edges of three outputs pushed out of time order across them. */
    vbench_tap(tap, NULL);
    hal_pulse_reset();
    hal_bench_stop();
    CHECK(strcmp(hal_bench_name(), "none") == 0);
    CHECK(hal_pulse_push(2u, 300u, true) && hal_pulse_push(2u, 9000u, false));
    CHECK(hal_pulse_push(0u, 5000u, true));
    CHECK(hal_pulse_push(5u, 100u, true) && hal_pulse_push(5u, 8000u, false));
    hal_bench_step(2u * P + 299u);               /* only the edge emitted at 2P + 100 */
    CHECK(n_rec == 1u && rec[0].kind == VBENCH_PULSE && rec[0].index == 5u &&
          rec[0].tick == 100u + 2u * P && rec[0].level == 1u);
    hal_bench_step(4u * P);
    CHECK(n_rec == 5u);
    for (unsigned i = 1; i < n_rec; i++) {
        CHECK(rec[i].tick >= rec[i - 1].tick);
    }
    CHECK(rec[1].index == 2u && rec[2].index == 0u && rec[3].index == 5u && rec[4].index == 2u);
    CHECK(rec[4].tick == 9000u + 2u * P);

    /* The bench's bookkeeping (each output's oldest edge held, the earliest of them): an edge
     * on an output whose queue was empty, due before the one held, comes first; edges of two
     * outputs at one tick come lowest output first, whatever order they were pushed in; after
     * an output's edge is taken its next one takes its place in the order. */
    n_rec = 0u;
    hal_pulse_reset();
    hal_bench_stop();
    CHECK(hal_pulse_push(4u, 5000u, true));
    hal_bench_step(P);                           /* out 4's edge held: 2P + 5000 not due */
    CHECK(n_rec == 0u);
    CHECK(hal_pulse_push(6u, 1000u, true));      /* out 6: its queue was empty */
    CHECK(hal_pulse_push(5u, 5000u, true) && hal_pulse_push(2u, 5000u, true));
    CHECK(hal_pulse_push(3u, 6000u, true) && hal_pulse_push(3u, 6200u, false));
    CHECK(hal_pulse_push(1u, 6100u, true));
    hal_bench_step(2u * P + 999u);
    CHECK(n_rec == 0u);
    hal_bench_step(2u * P + 1000u);              /* out 6's edge at its emission tick */
    CHECK(n_rec == 1u && rec[0].index == 6u && rec[0].tick == 2u * P + 1000u);
    hal_bench_step(2u * P + 6199u);
    static const unsigned order[] = {6u, 2u, 4u, 5u, 3u, 1u};
    static const uint64_t at[] = {1000u, 5000u, 5000u, 5000u, 6000u, 6100u};
    CHECK(n_rec == 6u);
    for (unsigned i = 0; i < n_rec && i < 6u; i++) {
        CHECK(rec[i].kind == VBENCH_PULSE && rec[i].index == order[i] &&
              rec[i].tick == at[i] + 2u * P);
    }
    hal_bench_step(3u * P);
    CHECK(n_rec == 7u && rec[6].index == 3u && rec[6].tick == 6200u + 2u * P &&
          rec[6].level == 0u);
    hal_bench_step(4u * P);                      /* nothing held, nothing queued */
    CHECK(n_rec == 7u);

    /* Loopback: line k follows output k at the emission time. */
    n_rec = 0u;
    hal_pulse_reset();
    CHECK(hal_bench_loopback());
    drain_captures();
    CHECK(hal_pulse_push(1u, 1234u, true));
    hal_bench_step(2u * P + 1234u);
    hal_capture_event_t ev;
    CHECK(hal_capture_pop(&ev) && ev.line == 1u && ev.tick == 1234u + 2u * P && ev.level == 1u);
    CHECK(n_rec == 1u);
    vbench_tap(NULL, NULL);

    /* The unit: teeth 100, 0.86 m wheels, two valves; axles 2-4 at 20 m/s, axle 1 at 10 m/s. */
    hal_pulse_reset();
    hal_bench_config_t bc = {100u, 0.86f, 2u, 20.0f, HZ, 0u};
    CHECK(hal_bench_start(&bc));
    drain_captures();
    CHECK(strcmp(hal_bench_name(), "virtual ascu") == 0);
    const float pitch = 3.14159265f * 0.86f / 100.0f;
    const uint64_t cycle = (uint64_t)((float)HZ * 0.005f);
    const uint64_t first = cycle + (uint64_t)VBENCH_PHASE_US * (HZ / 1000000u);
    uint64_t next[4] = {0, 0, 0, 0};
    uint8_t lv[4] = {0, 0, 0, 0};
    uint64_t period[4];
    for (unsigned a = 0; a < 4u; a++) {
        period[a] = (uint64_t)((float)HZ * pitch / (a == 0u ? 10.0f : 20.0f)) / 2u;
    }
    uint64_t vent_tick = 0u;
    for (uint64_t step = 0; step < 4000u && vent_tick == 0u; step++) { /* calibration first */
        uint64_t end = (step + 1u) * P;
        for (unsigned a = 0; a < 4u; a++) {      /* this step's half-periods */
            while (next[a] < end) {
                lv[a] ^= 1u;
                CHECK(hal_pulse_push(a, next[a], lv[a] != 0u));
                next[a] += period[a];
            }
        }
        hal_bench_step(end + P);                 /* as pins_bench: up to the next step */
        while (hal_capture_pop(&ev)) {
            if (ev.line == 1u && ev.level == 1u) {
                vent_tick = ev.tick;             /* valve 1's vent coil */
            }
        }
    }
    CHECK(vent_tick != 0u);
    CHECK(vent_tick >= first && (vent_tick - first) % cycle == 0u);
    CHECK(vent_tick % P != 0u);                  /* inside a step: 37 us at 10 kHz */
    CHECK(vent_tick % P == (uint64_t)VBENCH_PHASE_US * (HZ / 1000000u) % P);
    CHECK(hal_capture_level(0u) && hal_capture_level(1u));   /* hold + vent = VENT */
    CHECK(!hal_capture_level(2u) && !hal_capture_level(3u)); /* valve 2 keeps filling */

    /* Edges and cycles in time order: a fresh unit, every axle at 20 m/s; axle 2 gets a
     * rising edge 10 or 11 ticks after its last one, emitted at the first cycle's tick or 1
     * tick after it. Its period reads as 1000 times the speed: the cycle that sees it finds
     * the reading implausible (vascu.h). An edge at a cycle's tick comes before that cycle,
     * so the cycle at `first` counts the one emitted at `first` (its reading is then about
     * 25 m/s, 20 without it), not the one 1 tick later. */
    for (uint64_t late = 0u; late < 2u; late++) {
        hal_pulse_reset();
        CHECK(hal_bench_start(&bc));
        drain_captures();
        memset(next, 0, sizeof next);
        memset(lv, 0, sizeof lv);
        period[0] = period[1];
        const uint64_t lat = 2u * P;
        const uint64_t rise2 = first - 10u - lat;  /* a regular rise of axle 2 (model tick) */
        next[1] = rise2 % (2u * period[1]);
        float seen_first = -1.0f, seen_next = -1.0f; /* axle 2's implausible readings */
        float v_first = 0.0f;                      /* its reading at the cycle at `first` */
        for (uint64_t step = 0; (step + 1u) * P <= first + cycle + P; step++) {
            uint64_t end = (step + 1u) * P;
            for (unsigned a = 0; a < 4u; a++) {
                while (next[a] < end && (a != 1u || next[a] <= rise2)) {
                    lv[a] ^= 1u;
                    CHECK(hal_pulse_push(a, next[a], lv[a] != 0u));
                    next[a] += period[a];
                }
            }
            if (next[1] > rise2 && next[1] != UINT64_MAX) { /* fall, then the early rise */
                CHECK(lv[1] == 1u);
                CHECK(hal_pulse_push(1u, first - 5u - lat, false));
                CHECK(hal_pulse_push(1u, first + late - lat, true));
                next[1] = UINT64_MAX;
            }
            hal_bench_step(end + P);
            drain_captures();
            if (end + P >= first && end + P < first + cycle && seen_first < 0.0f) {
                seen_first = vbench_unit()->suspect[1];
                v_first = vbench_unit()->v_ok[1];
            }
            if (end + P >= first + cycle && seen_next < 0.0f) {
                seen_next = vbench_unit()->suspect[1];
            }
        }
        if (late == 0u) {
            CHECK(v_first > 24.0f);              /* the cycle at `first` counted it */
        } else {
            CHECK(v_first > 19.9f && v_first < 20.1f);
            CHECK(seen_first == 0.0f);           /* the cycle at `first` did not see it */
            CHECK(seen_next > 0.5f);             /* the next cycle saw it */
        }
    }

    /* Disconnected, no recorder: a sink. */
    hal_bench_stop();
    drain_captures();
    CHECK(strcmp(hal_bench_name(), "none") == 0 && hal_bench_watchdog_trips() == 0u);
    CHECK(hal_pulse_push(0u, 500000000u, lv[0] == 0u));
    CHECK(hal_pulse_pending(0u) == 0u);
    hal_bench_step(600000000u);
    CHECK(!hal_capture_pop(&ev) && !hal_capture_level(0u));
    return check_report("test_vbench");
}
