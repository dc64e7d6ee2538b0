/* The emulator core's step (firmware/emu/sim.c, stats.h) on the cases its fast ways rest on:
 *   - the step guard sums the heave and pitch positions only and range-tests the speeds
 *     (sim.c's guard): a NaN or inf put into any value of the state before a step ends that
 *     step as an error with the full guard's text (one put into a longitudinal deflection, where
 *     no step can make one, within the next sim.slow_div steps), on the programme's physics at
 *     every phase of its multi-rate cycle (sim.slow_div 4) and on the seed's car; the guard's
 *     speed bounds against the floats' comparisons are test_limits' cases;
 *   - the valves' statistics kept from the venting valves' mask (stats_valves, stats_update)
 *     against the states counted valve by valve, step by step, over scripted valve changes;
 *   - the decoder's states taken into the valves' inputs, the FAULT steps and the venting mask
 *     (sim.c's valves_take) over drive-line edges on every line;
 *   - the run's end: with sim.stop_at_rest in the step the car comes to rest (sim_step moves
 *     the end tick there), without it at sim.t_end; the steps counted (sim_steps_done) there,
 *     and after a step the guard ended the ones before it;
 *   - the telemetry's due steps (sim_stream_due, counted down by sim_step): the multiples of
 *     the rate's step count, the rate changed mid-run at a step that is none and turned off.
 * The state is finite before each injection (the guard keeps it so), as in a run. */
#include <float.h>
#include <math.h>
#include <string.h>

#include "firmware/emu/sim.h"
#include "tests/check.h"

static struct sim s, start;

/* The state's floats the guard answers for (sim.h): index k of PLANT_STATE_VALUES. */
#define PLANT_STATE_VALUES (5 + 6 * PLANT_BOGIES + 3 * PLANT_AXLES)

static float *state_value(struct plant_state *st, int k, const char **name)
{
    static const char *const body[] = {"v_body", "z_body", "vz_body", "th_body", "om_body"};
    static const char *const bogie[] = {"dx_bogie", "v_bogie", "z_bogie", "vz_bogie",
                                        "th_bogie", "om_bogie"};
    static const char *const axle[] = {"dx_ws", "v_ws", "w_ws"};
    float *b[] = {&st->v_body, &st->z_body, &st->vz_body, &st->th_body, &st->om_body};
    if (k < 5) {
        *name = body[k];
        return b[k];
    }
    k -= 5;
    if (k < 6 * PLANT_BOGIES) {
        float *g[] = {st->dx_bogie, st->v_bogie, st->z_bogie, st->vz_bogie, st->th_bogie,
                      st->om_bogie};
        *name = bogie[k / PLANT_BOGIES];
        return &g[k / PLANT_BOGIES][k % PLANT_BOGIES];
    }
    k -= 6 * PLANT_BOGIES;
    float *a[] = {st->dx_ws, st->v_ws, st->w_ws};
    *name = axle[k / PLANT_AXLES];
    return &a[k / PLANT_AXLES][k % PLANT_AXLES];
}

/* Every state value in turn NaN, inf, -inf after `steps` sane steps of the configuration in
 * s.cfg: the next step must end as "not finite" (a deflection: one of the next slow_div
 * steps). Returns the cases that did not. */
static int inject_cases(int steps)
{
    const char *why = "";
    CHECK(sim_start(&s, &why) == 0);
    for (int i = 0; i < steps; i++) CHECK(sim_step(&s) == 0);
    start = s;
    const float bad[] = {NAN, INFINITY, -INFINITY};
    int missed = 0, n = 0;
    for (int k = 0; k < PLANT_STATE_VALUES; k++) {
        for (int b = 0; b < 3; b++) {
            s = start;
            const char *name = "";
            *state_value(&s.state, k, &name) = bad[b];
            /* a deflection dx_* no step can make non-finite (sim.c's guard): put there by
             * hand, it reaches the speeds through its connector's next refresh */
            const int dx = strncmp(name, "dx_", 3) == 0;
            const int within = dx ? s.cfg.plant.slow_div : 1;
            int rc = 0, taken = 0;
            while (rc == 0 && taken < within) {
                rc = sim_step(&s);
                taken++;
            }
            n++;
            /* the steps counted are those before the one the guard ended */
            if (rc != SIM_ERR_DIVERGED || s.error_why == NULL ||
                strstr(s.error_why, "not finite") == NULL || s.running || !s.finished ||
                sim_steps_done(&s) != s.state.step - 1u) {
                printf("guard: %s (value %d) = %g after %d steps: rc %d, %s\n", name, k,
                       (double)bad[b], steps, rc, s.error_why ? s.error_why : "no error");
                missed++;
            }
        }
    }
    printf("guard: %d injections after %d steps (slow_div %d), %d not caught in time\n",
           n, steps, s.cfg.plant.slow_div, missed);
    return missed;
}

/* stats_update's valve counts as the states give them, step by step (stats.h's definition). */
struct valve_ref {
    unsigned long steps[BRAKE_MAX_CYL], cycles[BRAKE_MAX_CYL];
    enum valve_state last[BRAKE_MAX_CYL];
};

static void valve_ref_step(struct valve_ref *r, const enum valve_state *v, int n_cyl)
{
    for (int k = 0; k < n_cyl; k++) {
        if (v[k] == VALVE_VENT) {
            r->steps[k]++;
            if (r->last[k] != VALVE_VENT) r->cycles[k]++;
        }
        r->last[k] = v[k];
    }
}

/* Scripted valve states (a fixed pseudo-random walk, changes every few steps as the decoder
 * gives them), fed as sim_step does: stats_update for a step, then stats_valves when the
 * states change. Returns the steps at which the counts differed. */
static int valve_cases(int n_cyl)
{
    struct sim v;
    sim_init(&v);
    const char *why = "";
    CHECK(sim_start(&v, &why) == 0);
    struct valve_ref r;
    memset(&r, 0, sizeof r);
    enum valve_state cur[BRAKE_MAX_CYL] = {VALVE_FILL, VALVE_FILL, VALVE_FILL, VALVE_FILL};
    uint32_t rnd = 12345u;
    int bad = 0;
    for (int step = 0; step < 20000; step++) {
        stats_update(&v.stats, &v.consts, &v.state, 1.0f);
        valve_ref_step(&r, cur, n_cyl);
        for (int k = 0; k < n_cyl; k++) {
            bad += v.stats.vent_steps[k] != r.steps[k] || v.stats.vent_cycles[k] != r.cycles[k];
        }
        rnd = rnd * 1103515245u + 12345u;
        if ((rnd >> 16) % 7u == 0u) {
            int k = (int)((rnd >> 8) % (uint32_t)n_cyl);
            cur[k] = (enum valve_state)((rnd >> 24) % 3u);
            stats_valves(&v.stats, cur, n_cyl);
        }
    }
    printf("valves (%d cylinders): vent steps %lu, cycles %lu on valve 1; %d steps differed\n",
           n_cyl, r.steps[0], r.cycles[0], bad);
    return bad;
}

/* Drive-line edges into a running sim (sim_drive_edge, line levels of a fixed pseudo-random
 * walk over every line, a vent without hold among them), stepped: after each step every
 * valve's input is its decoder state, or where that is FAULT the last legal one, the valves
 * past n_cyl FILL, fault_steps counts the FAULT valves of every step and the statistics'
 * venting mask is the inputs' VENT valves. Returns the steps that differed. */
static int take_cases(int n_cyl)
{
    struct sim v;
    sim_init(&v);
    const char *why = "";
    CHECK(param_set(&v.cfg, "brake.per_axle", n_cyl == 4 ? "1" : "0", 0, &why) == 0);
    CHECK(sim_start(&v, &why) == 0 && v.consts.n_cyl == n_cyl);
    enum valve_state want[BRAKE_MAX_CYL] = {VALVE_FILL, VALVE_FILL, VALVE_FILL, VALVE_FILL};
    uint32_t rnd = 777u, faults = 0u, vents = 0u;
    int bad = 0, seen[4] = {0};
    for (int step = 0; step < 20000 && v.running; step++) {
        rnd = rnd * 1103515245u + 12345u;
        if ((rnd >> 16) % 50u == 0u) {
            const uint32_t line = (rnd >> 8) % (2u * (uint32_t)n_cyl);
            sim_drive_edge(&v, line, sim_tick(&v) + 1u + (rnd >> 4) % v.ticks_per_step,
                           (uint8_t)((rnd >> 28) & 1u));
        }
        bad += sim_step(&v) != 0;
        uint32_t mask = 0u;
        for (uint32_t k = 0; k < BRAKE_MAX_CYL; k++) {
            const enum vdec_state st = vdec_state_of(&v.dec, k);
            seen[st]++;
            if (st == VDEC_FAULT) {
                faults++;
            } else {
                want[k] = (enum valve_state)st;
            }
            bad += v.in.valve[k] != want[k] || (k >= (uint32_t)n_cyl && want[k] != VALVE_FILL);
            mask |= (want[k] == VALVE_VENT ? 1u : 0u) << k;
        }
        vents += mask != 0u;
        bad += v.stats.vent_now != mask || v.fault_steps != faults;
    }
    printf("take (%d cylinders): valve-steps FILL %d HOLD %d VENT %d FAULT %d, %u with a valve"
           " venting; %d steps differed\n", n_cyl, seen[0], seen[1], seen[2], seen[3], vents, bad);
    return bad + (seen[VDEC_HOLD] == 0 || seen[VDEC_VENT] == 0 || seen[VDEC_FAULT] == 0);
}

/* The programme's physics (its scenarios' lines: Polach wet, the own contact, a contaminated
 * stretch with recovery, the multi-rate step) on the default car at 200 km/h. */
static void programme_physics(struct wsp_config *cfg, int slow_div)
{
    static const char *const set[][2] = {
        {"train.v0", "200"}, {"contact.model", "polach"}, {"contact.polach", "wet"},
        {"adhesion.own", "1"}, {"adhesion.recovery", "1"}};
    const char *why = "";
    for (size_t k = 0; k < sizeof set / sizeof set[0]; k++) {
        CHECK(param_set(cfg, set[k][0], set[k][1], 0, &why) == 0);
    }
    cfg->adh.stretch[0] = (struct adh_stretch){-20.0f, 4000.0f, 0.06f, 0.0f, 0.0f};
    cfg->adh.n_stretch = 1;
    cfg->plant.slow_div = slow_div;
}

/* A run of the seed's car from 10 km/h: the step it comes to rest (stats.stopped set) ends it
 * with sim.stop_at_rest, else it runs on to sim.t_end (10 s: past the stop). Returns
 * the cases that did not. */
static int end_cases(const struct wsp_config *def)
{
    int bad = 0;
    for (int at_rest = 1; at_rest >= 0; at_rest--) {
        s.cfg = *def;
        s.cfg.v0_kmh = 10.0f;
        s.cfg.t_end = 10.0f;
        s.cfg.stop_at_rest = at_rest;
        const char *why = "";
        CHECK(sim_start(&s, &why) == 0);
        uint64_t stop_step = 0, end = 0;
        while (s.running && s.state.step < 200000u) {
            bad += sim_step(&s) != 0;
            if (s.stats.stopped && stop_step == 0) stop_step = s.state.step;
            if (!s.running) end = s.state.step;
        }
        const uint64_t want = at_rest ? stop_step : 100000u;
        printf("end (stop_at_rest %d): at rest in step %llu, the run ended in step %llu\n",
               at_rest, (unsigned long long)stop_step, (unsigned long long)end);
        bad += !(stop_step > 0 && stop_step < 100000u && s.finished && end == want &&
                 sim_steps_done(&s) == end);
    }
    return bad;
}

/* sim_stream_due after each step against state.step % stream_every == 0: 100 Hz (every
 * 100th step at the default 1e-4 s), 330 Hz from step 1234 (every 30th), off from step 2500.
 * Returns the steps that differed. */
static int stream_cases(const struct wsp_config *def)
{
    s.cfg = *def;
    const char *why = "";
    CHECK(sim_set_stream(&s, 100.0f) == 0);
    CHECK(sim_start(&s, &why) == 0);
    int bad = 0, due = 0;
    for (int n = 0; n < 3000; n++) {
        if (s.state.step == 1234u) CHECK(sim_set_stream(&s, 330.0f) == 0 && s.stream_every == 30u);
        if (s.state.step == 2500u) CHECK(sim_set_stream(&s, 0.0f) == 0);
        bad += sim_step(&s) != 0;
        const int want = s.stream_every && s.state.step % s.stream_every == 0u;
        due += sim_stream_due(&s);
        bad += sim_stream_due(&s) != want;
    }
    printf("stream: %d lines due in 3000 steps, %d steps differ\n", due, bad);
    return bad + (due != 12 + 42);
}

int main(void)
{
    sim_init(&s);
    const struct wsp_config def = s.cfg;
    /* every phase of the multi-rate cycle: its held forces come from different groups */
    for (int phase = 0; phase < 4; phase++) {
        s.cfg = def;
        programme_physics(&s.cfg, 4);
        CHECK(inject_cases(100 + phase) == 0);
    }
    s.cfg = def;
    CHECK(inject_cases(100) == 0); /* the seed's car: Kalker, no track, every group a step */
    CHECK(valve_cases(2) == 0);
    CHECK(valve_cases(4) == 0);
    CHECK(take_cases(2) == 0);
    CHECK(take_cases(4) == 0);
    CHECK(end_cases(&def) == 0);
    CHECK(stream_cases(&def) == 0);
    return check_report("test_sim");
}
