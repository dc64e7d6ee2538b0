/* Every registry parameter at its min and at its max, alone and in combined corners: each
 * configuration is refused at `run` (sim_start's ERR) or its run is sane. Built with ASan and
 * UBSan including float-cast-overflow (tests/tests.mk), so a float-to-int overflow anywhere on
 * the way is a failure too. Sane, checked here from the state after every step and not by the
 * step guard's own test (sim.h):
 *   - every step accepted (no SIM_ERR_DIVERGED, no tooth engine error);
 *   - the state finite; train, bogie and wheelset speeds within [-0.3, 1.05 v0 + 0.3] m/s;
 *   - the train's deceleration over every 50 ms at most 1.2 g: the rail's friction (mu <= 1)
 *     brakes at most 1 g; 20 % for the suspension's oscillation within a window;
 *   - carbody and bogie pitch within 0.2 rad, heave within 0.5 m, the bogies' and wheelsets'
 *     longitudinal deflection within 0.5 m: the small-angle connectors (model/plant.c) mean
 *     nothing beyond.
 * A run is watched for SIM_T s of simulated time at most (long enough for every divergence
 * seen in issue 30: 0.15 s). Then the step limit itself, against the integrator: the plant
 * at 0.95 of config_step_limit stays bounded, at 1.1 of it the same configuration diverges,
 * for each suspension element that dominates in turn. */
#include <float.h>
#include <math.h>
#include <string.h>

#include "firmware/emu/sim.h"
#include "firmware/link/telemetry.h"
#include "tests/check.h"

#define SIM_T 2.0f

static struct sim s;

/* Set NAME to its min (lo = 1) or max, as text through the registry, as a user would. */
static int set_limit(struct wsp_config *cfg, const struct param_desc *d, int lo)
{
    char v[32];
    const char *why;
    if (d->type == PARAM_ENUM) {
        int last = 0;
        while (d->choices[last + 1]) last++;
        return param_set(cfg, d->name, d->choices[lo ? 0 : last], 0, &why);
    }
    format_float(lo ? d->min : d->max, v, sizeof v);
    return param_set(cfg, d->name, v, 0, &why);
}

struct verdict {
    int refused, sane;
    const char *why;
    float worst_decel, worst_pitch;
};

static int finite_state(const struct plant_state *st)
{
    float v[] = {st->v_body, st->vz_body, st->om_body, st->z_body, st->th_body};
    for (size_t k = 0; k < sizeof v / sizeof v[0]; k++) {
        if (!isfinite(v[k])) return 0;
    }
    for (int j = 0; j < PLANT_BOGIES; j++) {
        if (!isfinite(st->v_bogie[j]) || !isfinite(st->z_bogie[j]) || !isfinite(st->th_bogie[j]) ||
            !isfinite(st->dx_bogie[j])) {
            return 0;
        }
    }
    for (int i = 0; i < PLANT_AXLES; i++) {
        if (!isfinite(st->v_ws[i]) || !isfinite(st->w_ws[i]) || !isfinite(st->dx_ws[i])) return 0;
    }
    return 1;
}

/* Run the configuration in s.cfg: refused, or sane, or why not. */
static struct verdict judge(void)
{
    struct verdict r = {0, 1, "", 0.0f, 0.0f};
    const char *why = "";
    if (sim_start(&s, &why) != 0) {
        r.refused = 1;
        r.why = why;
        return r;
    }
    const float dt = s.consts.p.dt;
    const float v0 = s.cfg.v0_kmh / 3.6f;
    const float lo = -0.3f, hi = 1.05f * v0 + 0.3f;
    const uint64_t n = (uint64_t)(SIM_T / dt);
    const uint64_t win = (uint64_t)(0.05f / dt + 0.5f);
    float v_win = v0;
    for (uint64_t k = 0; k < n && s.running; k++) {
        int rc = sim_step(&s);
        const struct plant_state *st = &s.state;
        if (rc != 0) {
            r.sane = 0;
            r.why = rc == SIM_ERR_DIVERGED ? s.error_why : "tooth engine refused a step";
            return r;
        }
        if (!finite_state(st)) {
            r.sane = 0;
            r.why = "state not finite";
            return r;
        }
        int speeds = st->v_body >= lo && st->v_body <= hi;
        for (int j = 0; j < PLANT_BOGIES; j++) speeds &= st->v_bogie[j] >= lo && st->v_bogie[j] <= hi;
        for (int i = 0; i < PLANT_AXLES; i++) speeds &= st->v_ws[i] >= lo && st->v_ws[i] <= hi;
        if (!speeds) {
            r.sane = 0;
            r.why = "a speed outside [-0.3, 1.05 v0 + 0.3] m/s";
            return r;
        }
        float pitch = fabsf(st->th_body);
        float heave = fabsf(st->z_body), dx = 0.0f;
        for (int j = 0; j < PLANT_BOGIES; j++) {
            pitch = fmaxf(pitch, fabsf(st->th_bogie[j]));
            heave = fmaxf(heave, fabsf(st->z_bogie[j]));
            dx = fmaxf(dx, fabsf(st->dx_bogie[j]));
        }
        for (int i = 0; i < PLANT_AXLES; i++) {
            dx = fmaxf(dx, fabsf(st->dx_ws[i] - st->dx_bogie[i / 2]));
        }
        r.worst_pitch = fmaxf(r.worst_pitch, pitch);
        if (pitch > 0.2f || heave > 0.5f || dx > 0.5f) {
            r.sane = 0;
            r.why = "pitch beyond 0.2 rad, heave or deflection beyond 0.5 m";
            return r;
        }
        if ((st->step % win) == 0) {
            float decel = (v_win - st->v_body) / (win * dt);
            r.worst_decel = fmaxf(r.worst_decel, decel);
            if (decel > 1.2f * 9.81f) {
                r.sane = 0;
                r.why = "deceleration over 50 ms beyond 1.2 g";
                return r;
            }
            v_win = st->v_body;
        }
    }
    return r;
}

static int n_refused, n_sane;

static void expect_refused_or_sane(const char *what)
{
    struct verdict r = judge();
    if (r.refused) {
        n_refused++;
    } else if (r.sane) {
        n_sane++;
    } else {
        printf("FAIL %s: not refused and not sane: %s\n", what, r.why);
    }
    CHECK(r.refused || r.sane);
}

/* Parameter groups for the corners: a name prefix or exact names per group. */
static int in_group(const char *name, int g)
{
    static const char *const masses[] = {"car.m_body", "car.i_body", "car.m_bogie", "car.i_bogie",
                                         "car.m_wheelset", "wheelset.inertia", NULL};
    static const char *const stiff[] = {"susp.kx_as", "susp.kz_as", "susp.kx_tl", "susp.kx_ps",
                                        "susp.kz_ps", NULL};
    static const char *const damp[] = {"susp.cx_as", "susp.cz_as", "susp.cx_yd", "susp.cx_ps",
                                       "susp.cz_ps", NULL};
    static const char *const step[] = {"sim.dt", NULL};
    static const char *const *const groups[] = {masses, stiff, damp, step};
    for (int k = 0; groups[g][k]; k++) {
        if (strcmp(groups[g][k], name) == 0) return 1;
    }
    return 0;
}

/* The plant alone at step h on the configuration in s.cfg (the tick check of sim_start is
 * not the point here): 1 if it stays bounded for 0.5 s. */
static int plant_bounded(float h)
{
    struct plant_params p;
    config_to_plant(&s.cfg, &p);
    p.dt = h;
    static struct plant_consts c;
    static struct plant_state st;
    if (plant_prepare(&p, &c) != 0) return 0;
    plant_reset(&c, &st, 100.0f / 3.6f, 0.0f);
    struct plant_inputs in;
    memset(&in, 0, sizeof in);
    for (int i = 0; i < PLANT_AXLES; i++) in.mu[i] = 0.3f;
    in.p_demand = 3e5f;
    /* a kick: the modes start from a deflection, as braking would give them */
    st.th_bogie[0] = 1e-3f;
    st.dx_bogie[0] = 1e-3f;
    st.dx_ws[0] = 1e-3f;
    st.z_body = 1e-3f;
    int n = (int)(0.5f / h);
    for (int k = 0; k < n; k++) {
        plant_step(&c, &st, &in);
        /* long before anything could overflow an integer (the wheel angle's conversion) */
        if (!(fabsf(st.th_bogie[0]) < 1.0f && fabsf(st.dx_bogie[0]) < 1.0f &&
              fabsf(st.dx_ws[0] - st.dx_bogie[0]) < 1.0f && fabsf(st.z_body) < 1.0f &&
              fabsf(st.th_body) < 1.0f)) {
            return 0;
        }
    }
    return 1;
}

/* The step guard as floats compare (sim.h's definition, written out here): what
 * sim_guard_of's integer comparisons must give for every state. */
static const char *guard_ref(const struct sim *g, float v_cm_prev, float *v_cm)
{
    const struct plant_state *st = &g->state;
    const struct plant_params *p = &g->consts.p;
    float sum = st->v_body + st->vz_body + st->om_body + st->z_body + st->th_body;
    for (int j = 0; j < PLANT_BOGIES; j++) {
        sum += st->v_bogie[j] + st->vz_bogie[j] + st->om_bogie[j] + st->z_bogie[j] +
               st->th_bogie[j] + st->dx_bogie[j];
    }
    for (int i = 0; i < PLANT_AXLES; i++) sum += st->v_ws[i] + st->w_ws[i] + st->dx_ws[i];
    if (!(sum - sum == 0.0f)) return "finite";
    float m = p->m_body * st->v_body + p->m_bogie * (st->v_bogie[0] + st->v_bogie[1]) +
              p->m_ws * ((st->v_ws[0] + st->v_ws[1]) + (st->v_ws[2] + st->v_ws[3]));
    *v_cm = m / g->consts.mass_total;
    float dv = *v_cm - v_cm_prev;
    if (dv > g->guard_dv || -dv > g->guard_dv) return "accel";
    const float lo = -SIM_GUARD_V_NEG, hi = g->guard_v_max;
    int ok = st->v_body >= lo && st->v_body <= hi;
    for (int j = 0; j < PLANT_BOGIES; j++) ok &= st->v_bogie[j] >= lo && st->v_bogie[j] <= hi;
    for (int i = 0; i < PLANT_AXLES; i++) {
        float rim = st->out[i].v_wheel;
        ok &= st->v_ws[i] >= lo && st->v_ws[i] <= hi && rim >= -SIM_GUARD_RIM_NEG && rim <= hi;
    }
    return ok ? NULL : "range";
}

/* The guard's verdict in guard_ref's words (its texts: sim.c). */
static const char *guard_word(const char *why)
{
    if (why == NULL) return NULL;
    if (strstr(why, "not finite")) return "finite";
    if (strstr(why, "acceleration")) return "accel";
    if (strstr(why, "speed below")) return "range";
    return "?";
}

/* sim_guard_of against guard_ref on the state of a running car with one speed set to each
 * value at and next to the bounds (and 0, -0, subnormals, the largest floats, inf, NaN of
 * either sign), and with the centre of mass's change at and next to its bound: the same
 * verdict and the same centre-of-mass speed, bit for bit. Returns the cases that differed. */
static int guard_cases(void)
{
    const float hi = s.guard_v_max, lo = -SIM_GUARD_V_NEG, rim = -SIM_GUARD_RIM_NEG;
    const float probe[] = {lo, nextafterf(lo, -INFINITY), nextafterf(lo, 0.0f), hi,
                           nextafterf(hi, INFINITY), nextafterf(hi, 0.0f), rim,
                           nextafterf(rim, -INFINITY), nextafterf(rim, 0.0f), 0.0f, -0.0f,
                           1e-45f, -1e-45f, 1.0f, -1.0f, FLT_MAX, -FLT_MAX, INFINITY,
                           -INFINITY, NAN, -NAN, 2.0f * hi, -hi};
    const struct plant_state keep = s.state;
    const float v_cm_keep = s.v_cm; /* sim_guard_of sets s.v_cm */
    int bad = 0, n = 0;
    /* each range-tested speed in turn: v_body, v_bogie[2], v_ws[4], the rims out[4] */
    for (int f = 0; f < 11; f++) {
        for (size_t k = 0; k < sizeof probe / sizeof probe[0]; k++) {
            s.state = keep;
            struct plant_state *st = &s.state;
            float *x = f == 0 ? &st->v_body : f < 3 ? &st->v_bogie[f - 1]
                     : f < 7 ? &st->v_ws[f - 3] : &st->out[f - 7].v_wheel;
            *x = probe[k];
            float cm_ref = -1.0f, cm = -1.0f, cm0 = 0.0f;
            (void)guard_ref(&s, 0.0f, &cm0); /* the probed state's own speed: no accel */
            const char *want = guard_ref(&s, cm0, &cm_ref);
            s.v_cm = -1.0f;
            const char *got = guard_word(sim_guard_of(&s, cm0));
            cm = s.v_cm;
            n++;
            if (want != got || (want == NULL && memcmp(&cm, &cm_ref, sizeof cm) != 0)) {
                printf("guard: speed %d = %a: %s, the floats' guard %s\n", f, (double)probe[k],
                       got ? got : "ok", want ? want : "ok");
                bad++;
            }
        }
    }
    /* the speed before the step at and next to cm0 -+ guard_dv (3 floats either side: the
     * change as the guard computes it crosses its bound), and 10 bounds away */
    s.state = keep;
    float cm0 = 0.0f;
    (void)guard_ref(&s, 0.0f, &cm0);
    const float d = s.guard_dv;
    for (int side = 0; side < 2; side++) {
        const float base = side ? cm0 + d : cm0 - d;
        float prevs[9];
        prevs[0] = base;
        for (int u = 1; u <= 3; u++) {
            prevs[u] = nextafterf(prevs[u - 1], INFINITY);
            prevs[3 + u] = nextafterf(u == 1 ? base : prevs[3 + u - 1], -INFINITY);
        }
        prevs[7] = side ? cm0 + 10.0f * d : cm0 - 10.0f * d;
        prevs[8] = cm0;
        for (int k = 0; k < 9; k++) {
            float cm_ref = 0.0f;
            const char *want = guard_ref(&s, prevs[k], &cm_ref);
            const char *got = guard_word(sim_guard_of(&s, prevs[k]));
            n++;
            if (want != got) {
                printf("guard: change %a: %s, the floats' guard %s\n", (double)(cm0 - prevs[k]),
                       got ? got : "ok", want ? want : "ok");
                bad++;
            }
        }
    }
    s.state = keep;
    s.v_cm = v_cm_keep;
    printf("guard: %d cases as the floats' comparisons give, %d differ\n", n, bad);
    return bad;
}

int main(void)
{
    sim_init(&s);
    const struct wsp_config def = s.cfg;

    /* The default car is well inside the step limit at the largest sim.dt. */
    const char *name = NULL;
    float h_lim = config_step_limit(&def, &name);
    printf("default car: stable step limit %.4g s (%s dominates)\n", (double)h_lim, name);
    CHECK(h_lim > 1e-3f / CONFIG_STEP_MARGIN);

    /* Each parameter alone at its min and at its max. */
    for (size_t i = 0; i < param_count(); i++) {
        const struct param_desc *d = param_at(i);
        for (int lo = 0; lo < 2; lo++) {
            s.cfg = def;
            int rc = set_limit(&s.cfg, d, lo);
            CHECK(rc == 0);
            char what[96];
            snprintf(what, sizeof what, "%s at its %s", d->name, lo ? "min" : "max");
            expect_refused_or_sane(what);
        }
    }
    int singles_refused = n_refused, singles_sane = n_sane;
    printf("each parameter at min and max: %d refused, %d run sane\n", singles_refused, singles_sane);

    /* Combined corners: masses, stiffnesses, dampings and the step each at min or max. */
    for (int corner = 0; corner < 16; corner++) {
        s.cfg = def;
        for (size_t i = 0; i < param_count(); i++) {
            const struct param_desc *d = param_at(i);
            for (int g = 0; g < 4; g++) {
                if (in_group(d->name, g)) CHECK(set_limit(&s.cfg, d, (corner >> g) & 1) == 0);
            }
        }
        char what[64];
        snprintf(what, sizeof what, "corner %d (masses %s, k %s, c %s, dt %s)", corner,
                 corner & 1 ? "min" : "max", corner & 2 ? "min" : "max",
                 corner & 4 ? "min" : "max", corner & 8 ? "min" : "max");
        expect_refused_or_sane(what);
    }
    /* Every parameter at its min, and every one at its max, together. */
    for (int lo = 0; lo < 2; lo++) {
        s.cfg = def;
        for (size_t i = 0; i < param_count(); i++) CHECK(set_limit(&s.cfg, param_at(i), lo) == 0);
        expect_refused_or_sane(lo ? "every parameter at its min" : "every parameter at its max");
    }
    printf("with the corners: %d refused, %d run sane\n", n_refused, n_sane);

    /* Issue 30's finding 1: inside the registry's ranges, refused with ERR 08 naming the
     * parameter and a sim.dt that takes it; with that sim.dt the run is sane. */
    static const char *const stiff_cases[][2] = {
        {"susp.cx_ps", "1e7"}, {"susp.cz_ps", "1e7"}, {"susp.cz_ps", "6e6"}};
    for (size_t k = 0; k < sizeof stiff_cases / sizeof stiff_cases[0]; k++) {
        s.cfg = def;
        const char *why = "";
        CHECK(param_set(&s.cfg, stiff_cases[k][0], stiff_cases[k][1], 0, &why) == 0);
        int rc = sim_start(&s, &why);
        printf("%s=%s: %d %s\n", stiff_cases[k][0], stiff_cases[k][1], rc, why);
        CHECK(rc == ERR_INVALID && strstr(why, stiff_cases[k][0]) != NULL &&
              strstr(why, "takes it") != NULL);
        const char *sugg = strstr(why, "; sim.dt ");
        CHECK(sugg != NULL);
        if (sugg) {
            char dt[16] = {0};
            sscanf(sugg + 9, "%15s", dt);
            CHECK(param_set(&s.cfg, "sim.dt", dt, 0, &why) == 0);
            struct verdict r = judge();
            CHECK(!r.refused && r.sane);
        }
    }

    /* The bound against the integrator: bounded at 0.95 of the limit, diverging at 1.1, with
     * each of these elements dominating (the limit names it). */
    /* (a light bogie brings the secondary's modes up to the primary's; the yaw dampers'
     * own mode is then the most damped one, so they go for the traction link's case) */
    static const char *const dominant[][4] = {
        {"susp.cx_ps", "1e7", NULL, NULL}, {"susp.cz_ps", "1e7", NULL, NULL},
        {"susp.kx_ps", "1e9", NULL, NULL}, {"susp.kz_ps", "1e9", NULL, NULL},
        {"susp.kx_tl", "1e9", "car.m_bogie", "100"}, {"susp.cx_yd", "1e7", "car.m_bogie", "100"}};
    for (size_t k = 0; k < sizeof dominant / sizeof dominant[0]; k++) {
        s.cfg = def;
        const char *why = "";
        CHECK(param_set(&s.cfg, dominant[k][0], dominant[k][1], 0, &why) == 0);
        if (dominant[k][2]) CHECK(param_set(&s.cfg, dominant[k][2], dominant[k][3], 0, &why) == 0);
        if (strcmp(dominant[k][0], "susp.kx_tl") == 0) {
            CHECK(param_set(&s.cfg, "susp.cx_yd", "0", 0, &why) == 0);
        }
        float lim = config_step_limit(&s.cfg, &name);
        int below = plant_bounded(0.95f * lim), above = plant_bounded(1.1f * lim);
        printf("%s=%s: limit %.4g s (%s): 0.95 x bounded %d, 1.1 x bounded %d\n",
               dominant[k][0], dominant[k][1], (double)lim, name, below, above);
        CHECK(name != NULL && strcmp(name, dominant[k][0]) == 0);
        CHECK(below && !above);
    }
    /* The step guard's integer comparisons against the floats' (guard_ref), on a car at
     * speed with its wheels rolling. */
    s.cfg = def;
    {
        const char *why = "";
        CHECK(sim_start(&s, &why) == 0);
        for (int i = 0; i < 100; i++) CHECK(sim_step(&s) == 0);
        CHECK(guard_cases() == 0);
    }
    /* The step guard: a state outside physics ends the run as an error, never as a stop. */
    static const char *const pokes[] = {"NaN heave", "the car rolling backwards",
                                        "a 1 m heave on locked wheels (24 g of rail friction)",
                                        "a wheel spinning backwards"};
    for (int k = 0; k < 4; k++) {
        s.cfg = def;
        const char *why = "";
        for (int i = 0; i < PLANT_AXLES && k == 2; i++) s.cfg.mu[i] = 1.0f;
        CHECK(sim_start(&s, &why) == 0);
        for (int i = 0; i < 100; i++) CHECK(sim_step(&s) == 0);
        struct plant_state *st = &s.state;
        if (k == 0) st->z_body = NAN; /* (a NaN speed would reach plant.c's float-to-int first) */
        if (k == 1) {
            st->v_body = -0.5f;
            for (int j = 0; j < PLANT_BOGIES; j++) st->v_bogie[j] = -0.5f;
            for (int i = 0; i < PLANT_AXLES; i++) {
                st->v_ws[i] = -0.5f;
                st->w_ws[i] = -0.5f / s.consts.p.r_wheel[i];
            }
        }
        if (k == 2) {
            for (int j = 0; j < PLANT_BOGIES; j++) st->z_bogie[j] = 1.0f;
            for (int i = 0; i < PLANT_AXLES; i++) st->w_ws[i] = 0.0f;
        }
        if (k == 3) st->w_ws[1] = -3.0f / s.consts.p.r_wheel[1];
        int rc = sim_step(&s);
        printf("guard, %s: %d %s\n", pokes[k], rc, s.error_why ? s.error_why : "-");
        CHECK(rc == SIM_ERR_DIVERGED && s.error_why != NULL && !s.running && s.finished &&
              !s.stats.stopped);
        uint32_t word = tlm_status(&s);
        CHECK((word & TLM_ERROR) && (word & TLM_FINISHED) && !(word & TLM_AT_REST));
        CHECK(sim_start(&s, &why) == 0 && s.error_why == NULL); /* the next run starts clean */
        CHECK(!(tlm_status(&s) & TLM_ERROR));
    }
    return check_report("test_limits");
}
