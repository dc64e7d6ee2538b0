#include "host-sim/bench.h"

#include "firmware/vascu/bench.h"
#include "hal/hal_capture.h"
#include "hal/hal_time.h"
#include "hal/hal_vpin.h"

/* host-sim is its own time base: it steps the model itself, at any sim.dt and --timer-hz
 * (the host HAL's step timer, hal/host/time.c, takes only the whole rates a board runs), so
 * the pulse latency of the pin bus is two of the sim's own steps. */
static uint32_t step_ticks;
static const struct sim *clock_sim;   /* the run whose model time is the time base's */

uint32_t hal_step_period_ticks(void) { return step_ticks; }

/* The time base's tick now: the model's (the pins' flush at a stop, their priming at 0). */
uint64_t hal_ticks_now(void) { return clock_sim ? sim_tick(clock_sim) : 0u; }

/* VCD signals: axleN_a, axleN_b (tooth-engine output order), then valveN_hold, valveN_vent. */
static int sig_of_pulse(unsigned out)
{
    return out >= HAL_PULSE_CHANNEL_B(0u) ? 2 * (int)(out - HAL_PULSE_CHANNEL_B(0u)) + 1
                                          : 2 * (int)out;
}

static void record(void *ctx, enum vbench_pin kind, unsigned index, uint64_t tick,
                   uint8_t level)
{
    struct vcd *v = ctx;
    int sig = kind == VBENCH_PULSE ? sig_of_pulse(index) : (int)TOOTH_MAX_OUTPUTS + (int)index;
    vcd_change(v, tick, sig, level);
}

int bench_init(struct bench *b, struct sim *s, struct vcd *vcd, const char *path,
               uint64_t timescale_ps)
{
    static const char *const all[] = {
        "axle1_a", "axle1_b", "axle2_a", "axle2_b", "axle3_a", "axle3_b", "axle4_a", "axle4_b",
        "valve1_hold", "valve1_vent", "valve2_hold", "valve2_vent",
        "valve3_hold", "valve3_vent", "valve4_hold", "valve4_vent"};
    *b = (struct bench){0};
    step_ticks = (uint32_t)s->ticks_per_step;
    clock_sim = s;
    /* The recorder goes on the bus before it is connected (with wsp off it alone takes the
     * edges); it writes nothing until the trace is open. */
    vbench_tap(vcd ? record : NULL, vcd);
    pins_connect(s);
    pins_capture_start(s);
    if (!vcd) {
        (void)pins_prime(s);  /* host-sim has no open-circuit outputs to follow: tooth.c's */
        return 0;
    }
    /* The pins' levels at the run's start: the outputs as held (their priming edges leave
     * with the latency), the lines as the unit left them. */
    uint8_t init[VCD_MAX_SIGNALS] = {0};
    const char *names[VCD_MAX_SIGNALS];
    int n = (int)TOOTH_MAX_OUTPUTS + 2 * s->consts.n_cyl;
    for (int i = 0; i < n; i++) {
        /* channel B outputs only with tooth.channel_b 1 */
        names[i] = i < (int)TOOTH_MAX_OUTPUTS && i % 2 && !s->cfg.channel_b ? NULL : all[i];
        if (i < (int)TOOTH_MAX_OUTPUTS) {
            hal_vpin_pin_t pin;
            hal_vpin_pulse_pin(pins_pulse_out((uint32_t)i), &pin);
            init[i] = pin.level;
        } else {
            init[i] = hal_capture_level((unsigned)(i - (int)TOOTH_MAX_OUTPUTS));
        }
    }
    if (vcd_open(vcd, path, s->timer_hz, timescale_ps, n, names, init) != 0) {
        vbench_tap(NULL, NULL);  /* connected again without it */
        pins_connect(s);
        pins_capture_start(s);
        (void)pins_prime(s);
        return -1;
    }
    (void)pins_prime(s);
    return 0;
}

int bench_step(struct bench *b, struct sim *s, struct scenario *sc, const struct cmd_out *out)
{
    pins_in(s, &b->counts);
    scenario_dispatch(sc, s, out);
    int rc = sim_step(s);
    pins_out(s, &b->counts);
    pins_bench(s);
    return rc;
}
