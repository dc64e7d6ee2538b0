/* The step's profile, by part: linked into the QEMU profiling image only (make bench-profile,
 * WSP_PROFILE; empty otherwise, so the production images do not change).
 *
 * The image is the production objects relinked with `--wrap` on the step's cross-unit calls:
 * each call site's `bl f` goes to __wrap_f here, which reads the cycle counter (hal_cycles():
 * TIM2 CNT, exact instructions under QEMU -icount) around __real_f. The production code
 * between the marks is byte for byte the production image's. What the marks themselves cost
 * is taken out: K, the counter reads around a call (calibrated on an empty function, whose own
 * cost is its bl and bx: 2), and W, a wrapper's whole cost seen from its caller (calibrated
 * the same way), subtracted from every part that contains a wrapped call and from the step
 * (stats.sum's figure, firmware/app/step.c).
 *
 * Parts (inclusive; the table prints the children's sums apart):
 *   step          app_step_irq's measured work (as `cpu` counts it: no bench, no telemetry)
 *   pins_in       drive-line events into the valve decoder (pins_in)
 *   events        timed events due (scenario_dispatch)
 *   sim           sim_step: adhesion step, plant, stats, tooth engine, valve decoder
 *   adh_enter     an axle entering a rail cell (adhesion_enter, inside sim)
 *   plant         plant_step: brake pneumatics, connectors, contacts, pad solve, integration
 *   brake         brake_step (inside plant)
 *   stats         stats_update, replayed on the step's own inputs (it is inline in sim_step)
 *   tooth_healthy tooth_step with no fault set on any output
 *   tooth_faulted tooth_step with a fault set on some output
 *   vdec          the valve decoder's evaluation (vdec_evaluate; most steps skip it inline)
 *   pins_out      the step's edges to the pulse queues (pins_out)
 *   bench         the virtual ASCU (pins_bench: apart, as fw_bench_instr_*)
 * Each with its figure in the profiled step (prof_target below), its largest over the run and
 * its mean over the steps that ran it; the `cpu` command prints them first, as '# prof' lines.
 * The parts are exact to the argument moves around a call (an instruction or two); the step's
 * corrected figure is short of the production one by what K and W miss of the wrappers that
 * take arguments (about 50 a step: bench_fw.py shows both), so the production step figure is
 * the one to quote. */
/* The includes stay outside the condition: every build of this file depends on them alike. */
#include <string.h>

#include "firmware/app/app.h"
#include "firmware/emu/pins.h"
#include "firmware/emu/stats.h"
#include "firmware/link/scenario.h"
#include "firmware/signal/tooth.h"
#include "firmware/signal/valve.h"
#include "hal/hal_time.h"
#include "model/adhesion.h"
#include "model/brake.h"
#include "model/plant.h"

#if defined(WSP_PROFILE)

#define NOINLINE __attribute__((noinline))

enum part {
    P_STEP, P_PINS_IN, P_EVENTS, P_SIM, P_ADH_ENTER, P_PLANT, P_BRAKE, P_STATS, P_TOOTH_H,
    P_TOOTH_F, P_VDEC, P_PINS_OUT, P_BENCH, P_PARTS
};

static const char *const part_name[P_PARTS] = {
    "step", "pins_in", "events", "sim", "adh_enter", "plant", "brake", "stats",
    "tooth_healthy", "tooth_faulted", "vdec", "pins_out", "bench"};

/* The run's figures (cleared at its first step). */
struct prof_run {
    uint32_t worst[P_PARTS];   /* the worst step's */
    uint32_t max[P_PARTS];     /* largest over the run */
    uint64_t sum[P_PARTS];     /* over the steps that ran the part */
    uint32_t runs[P_PARTS];
    uint32_t worst_step_fig;   /* the worst step, corrected */
    uint32_t worst_step_raw;   /* as stats.sum saw it, wrappers included */
    uint32_t worst_ovh;
    uint32_t worst_at;         /* its step number (as `cpu` max_step) */
    uint32_t steps;
};

/* The step to profile: {PROF_TARGET_MAGIC, step number} planted by the host before reset
 * (QEMU -device loader: tools/bench_fw.py --profile-elf gives the production run's worst
 * step); without it the worst step by the corrected figure. .noinit: start-up leaves it. */
#define PROF_TARGET_MAGIC 0x50524F46u
__attribute__((section(".noinit"))) volatile uint32_t prof_target[2];

static struct {
    uint32_t k, w;             /* calibration: counter reads around a call; a wrapper's cost */
    bool calibrated;
    uint32_t ovh;              /* this step's wrapper costs so far, inside the step's window */
    uint32_t cur[P_PARTS];     /* this step */
    struct prof_run run;
} prof;

/* ---- the marks ------------------------------------------------------------------------------- */

/* After the real call: t1 read right after it. Its own figure into part p (the nested
 * wrappers' cost since o0 taken out), then this wrapper's cost added to the step's. */
static NOINLINE void prof_end(enum part p, uint32_t t0, uint32_t o0, uint32_t t1)
{
    uint32_t own = t1 - t0 - prof.k - (prof.ovh - o0);
    prof.cur[p] += own;
    prof.ovh += prof.w + (hal_cycles() - t1);
}

/* Bookkeeping inside a wrapper outside the marks (the stats replay), as wrapper cost. */
static NOINLINE void prof_pause_end(uint32_t t)
{
    prof.ovh += hal_cycles() - t;
}

#define PROF_BEGIN()                                                                            \
    const uint32_t prof_o0 = prof.ovh;                                                          \
    const uint32_t prof_t0 = hal_cycles()
#define PROF_END(p)                                                                             \
    do {                                                                                        \
        const uint32_t prof_t1 = hal_cycles();                                                  \
        prof_end((p), prof_t0, prof_o0, prof_t1);                                               \
    } while (0)

/* ---- calibration ------------------------------------------------------------------------------ */

static NOINLINE void prof_noop(void)
{
    __asm volatile("");
}

static NOINLINE void prof_noop_wrapped(void)
{
    PROF_BEGIN();
    prof_noop();
    PROF_END(P_STEP);
}

/* K: an empty call's marks less its own 2 instructions (bl, bx lr); W: the wrapped empty call
 * less the plain one, seen from the caller (the wrapper's reads, its prof_end, its own
 * prologue and return), with what prof_end adds for itself taken out again. */
static NOINLINE void prof_calibrate(void)
{
    prof.k = 0u;
    prof.w = 0u;
    prof.ovh = 0u;
    prof.cur[P_STEP] = 0u;
    prof_noop_wrapped();
    prof.k = prof.cur[P_STEP] - 2u;
    uint32_t a = hal_cycles();
    prof_noop();
    uint32_t plain = hal_cycles() - a;
    prof.ovh = 0u;
    a = hal_cycles();
    prof_noop_wrapped();
    uint32_t wrapped = hal_cycles() - a;
    prof.w = wrapped - plain - prof.ovh; /* prof.ovh: what prof_end measured of itself (w = 0) */
    prof.ovh = 0u;
    prof.cur[P_STEP] = 0u;
    prof.calibrated = true;
}

/* ---- the wrapped calls ------------------------------------------------------------------------ */

void __real_app_step_irq(void);
void __real_pins_in(struct sim *s, struct pins_counts *c);
void __real_scenario_dispatch(struct scenario *sc, struct sim *s, const struct cmd_out *out);
int __real_sim_step(struct sim *s);
int __real_adhesion_enter(const struct adh_consts *c, struct adh_track *t, struct adh_axles *a,
                          int64_t x);
void __real_plant_step(const struct plant_consts *c, struct plant_state *s,
                       const struct plant_inputs *in);
void __real_brake_step(const struct brake_consts *c, struct brake_state *s, int n_cyl,
                       uint64_t step, float p_demand, const enum valve_state *valve);
int __real_tooth_step(struct tooth_engine *e, const int64_t *angle, uint64_t tick,
                      struct tooth_edge *edges, size_t capacity);
bool __real_vdec_evaluate(struct vdec *d, uint64_t now);
void __real_pins_out(const struct sim *s, struct pins_counts *c);
void __real_pins_bench(const struct sim *s);
void __real_cmd_cpu(void);

void __wrap_pins_in(struct sim *s, struct pins_counts *c);
void __wrap_scenario_dispatch(struct scenario *sc, struct sim *s, const struct cmd_out *out);
int __wrap_sim_step(struct sim *s);
int __wrap_adhesion_enter(const struct adh_consts *c, struct adh_track *t, struct adh_axles *a,
                          int64_t x);
void __wrap_plant_step(const struct plant_consts *c, struct plant_state *s,
                       const struct plant_inputs *in);
void __wrap_brake_step(const struct brake_consts *c, struct brake_state *s, int n_cyl,
                       uint64_t step, float p_demand, const enum valve_state *valve);
int __wrap_tooth_step(struct tooth_engine *e, const int64_t *angle, uint64_t tick,
                      struct tooth_edge *edges, size_t capacity);
bool __wrap_vdec_evaluate(struct vdec *d, uint64_t now);
void __wrap_pins_out(const struct sim *s, struct pins_counts *c);
void __wrap_pins_bench(const struct sim *s);
void __wrap_app_step_irq(void);
void __wrap_cmd_cpu(void);

void __wrap_pins_in(struct sim *s, struct pins_counts *c)
{
    PROF_BEGIN();
    __real_pins_in(s, c);
    PROF_END(P_PINS_IN);
}

void __wrap_scenario_dispatch(struct scenario *sc, struct sim *s, const struct cmd_out *out)
{
    PROF_BEGIN();
    __real_scenario_dispatch(sc, s, out);
    PROF_END(P_EVENTS);
}

/* stats_update's replay: its inputs as sim_step gives them (before the step changes them). */
static struct run_stats stats_pre;

static struct run_stats stats_scratch; /* static: its stores must happen between the reads */

static NOINLINE void stats_replay(const struct sim *s)
{
    stats_scratch = stats_pre;
    uint32_t t0 = hal_cycles();
    stats_update(&stats_scratch, &s->consts, &s->state, s->v_stop);
    uint32_t t1 = hal_cycles();
    prof.cur[P_STATS] += t1 - t0 - prof.k; /* inline: no bl, bx of its own */
}

int __wrap_sim_step(struct sim *s)
{
    uint32_t tp = hal_cycles();
    stats_pre = s->stats;
    const uint64_t tick_pre = s->tick; /* sim_step moves it in a step that ran stats_update */
    prof_pause_end(tp);
    PROF_BEGIN();
    int r = __real_sim_step(s);
    PROF_END(P_SIM);
    if (s->tick != tick_pre) {
        tp = hal_cycles();
        stats_replay(s);
        prof_pause_end(tp);
    }
    return r;
}

int __wrap_adhesion_enter(const struct adh_consts *c, struct adh_track *t, struct adh_axles *a,
                          int64_t x)
{
    PROF_BEGIN();
    int r = __real_adhesion_enter(c, t, a, x);
    PROF_END(P_ADH_ENTER);
    return r;
}

void __wrap_plant_step(const struct plant_consts *c, struct plant_state *s,
                       const struct plant_inputs *in)
{
    PROF_BEGIN();
    __real_plant_step(c, s, in);
    PROF_END(P_PLANT);
}

void __wrap_brake_step(const struct brake_consts *c, struct brake_state *s, int n_cyl,
                       uint64_t step, float p_demand, const enum valve_state *valve)
{
    PROF_BEGIN();
    __real_brake_step(c, s, n_cyl, step, p_demand, valve);
    PROF_END(P_BRAKE);
}

static enum part tooth_part(const struct tooth_engine *e)
{
    for (uint32_t o = 0u; o < TOOTH_MAX_OUTPUTS; o++) {
        if (tooth_faulted(e, o)) {
            return P_TOOTH_F;
        }
    }
    return P_TOOTH_H;
}

int __wrap_tooth_step(struct tooth_engine *e, const int64_t *angle, uint64_t tick,
                      struct tooth_edge *edges, size_t capacity)
{
    PROF_BEGIN();
    int r = __real_tooth_step(e, angle, tick, edges, capacity);
    const uint32_t prof_t1 = hal_cycles();
    prof_end(tooth_part(e), prof_t0, prof_o0, prof_t1);
    return r;
}

bool __wrap_vdec_evaluate(struct vdec *d, uint64_t now)
{
    PROF_BEGIN();
    bool r = __real_vdec_evaluate(d, now);
    PROF_END(P_VDEC);
    return r;
}

void __wrap_pins_out(const struct sim *s, struct pins_counts *c)
{
    PROF_BEGIN();
    __real_pins_out(s, c);
    PROF_END(P_PINS_OUT);
}

void __wrap_pins_bench(const struct sim *s)
{
    PROF_BEGIN();
    __real_pins_bench(s);
    PROF_END(P_BENCH);
}

/* The step: its parts cleared, run, and if it was measured (a running step) its figure
 * corrected, the run's figures updated, the worst step's kept. */
void __wrap_app_step_irq(void)
{
    if (!prof.calibrated) {
        prof_calibrate();
    }
    const uint32_t n0 = stats.steps;
    if (n0 == 0u) {
        prof.run = (struct prof_run){0}; /* a run's first step (`run` cleared stats) */
    }
    const uint64_t sum0 = stats.sum;
    memset(prof.cur, 0, sizeof prof.cur);
    prof.ovh = 0u;
    __real_app_step_irq();
    if (stats.steps == n0) {
        return; /* not a measured step (ended, or the self-test's) */
    }
    const uint32_t raw = (uint32_t)(stats.sum - sum0);
    /* the bench ran after the step's window closed: its wrapper's cost is not in raw */
    const uint32_t in_window = prof.ovh - (prof.cur[P_BENCH] != 0u ? prof.w : 0u);
    prof.cur[P_STEP] = raw - in_window;
    prof.run.steps++;
    for (int p = 0; p < P_PARTS; p++) {
        if (prof.cur[p] != 0u) {
            prof.run.sum[p] += prof.cur[p];
            prof.run.runs[p]++;
            prof.run.max[p] = prof.cur[p] > prof.run.max[p] ? prof.cur[p] : prof.run.max[p];
        }
    }
    const bool targeted = prof_target[0] == PROF_TARGET_MAGIC;
    if (targeted ? (uint32_t)sim.state.step == prof_target[1]
                 : prof.cur[P_STEP] > prof.run.worst_step_fig) {
        prof.run.worst_step_fig = prof.cur[P_STEP];
        prof.run.worst_step_raw = raw;
        prof.run.worst_ovh = in_window;
        prof.run.worst_at = (uint32_t)sim.state.step;
        memcpy(prof.run.worst, prof.cur, sizeof prof.run.worst);
    }
}

/* `cpu` in the profiling image: the profile's lines first, then the usual reply. */
void __wrap_cmd_cpu(void)
{
    struct line l = {{0}, 0u};
    put_kv(&l, "# prof worst_step=", prof.run.worst_step_fig);
    put_kv(&l, " at_step=", prof.run.worst_at);
    put_kv(&l, " targeted=", prof_target[0] == PROF_TARGET_MAGIC ? 1u : 0u);
    put_kv(&l, " raw=", prof.run.worst_step_raw);
    put_kv(&l, " marks=", prof.run.worst_ovh);
    put_kv(&l, " k=", prof.k);
    put_kv(&l, " w=", prof.w);
    put_kv(&l, " steps=", prof.run.steps);
    put_str(&l, "\n");
    line_send(&l);
    for (int p = 0; p < P_PARTS; p++) {
        l.n = 0u;
        put_str(&l, "# prof part=");
        put_str(&l, part_name[p]);
        put_kv(&l, " worst=", prof.run.worst[p]);
        put_kv(&l, " max=", prof.run.max[p]);
        put_ratio(&l, " mean=", prof.run.sum[p], prof.run.runs[p]);
        put_kv(&l, " runs=", prof.run.runs[p]);
        put_str(&l, "\n");
        line_send(&l);
    }
    __real_cmd_cpu();
}

#endif
