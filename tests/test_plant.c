/* Plant model: physical facts of the whole car.
 *  - coasting with no brake keeps speed;
 *  - a constant disk force stops the car at the closed-form distance v0^2 / (2 a),
 *    a = total disk force * r_disk / r_wheel / (M + sum I / r^2);
 *  - the distance converges in step size (h vs h/10);
 *  - wheel loads under a constant brake force against a static moment balance of carbody,
 *    bogies and wheelsets computed here from the parameters; rail loads against the weight;
 *    carbody nose down, bogie frames nose up (the caliper couple), front bogie loaded;
 *  - a wheelset with 5 % adhesion under emergency braking locks;
 *  - stability from 400 km/h to standstill, at low adhesion, h from 10 us to 2 ms (the
 *    largest sim.dt accepted), both contact laws: no NaN, no wheel turning backwards while the
 *    car runs, the car stops, rolls back at most by its elastic wind-up and settles: no
 *    oscillation survives the stop;
 *  - Polach's law: a locked wheel transmits what the set's curve gives at its slip speed,
 *    computed here by hand from the formula;
 *  - the own contact (adhesion.own): a long slide's friction rises toward the recovered curve
 *    as lambda = e^(-tau W_f), W_f the first-order lag of W = |F s| / A, recomputed here;
 *  - the 64-bit position and wheel angles advance by the floor of each step's increment, the
 *    fraction carried in [0, 1), on every copy of the step. */
#include <string.h>

#include "model/fmath.h"
#include "model/plant.h"
#include "tests/check.h"

static struct plant_consts c;
static const double PI_D = 3.14159265358979323846;
static struct plant_state s;

struct run_result {
    double distance;
    double time;
    int finite;
    double min_v;        /* most negative train speed seen */
    double max_pg_slide; /* largest pad force times sliding speed while sliding (<= 0) */
    double max_g_stuck;  /* largest pad sliding speed while the pads stick, m/s */
    double locked_s[PLANT_AXLES];
    int stopped;
};

static struct plant_params base(float dt)
{
    struct plant_params p;
    plant_params_default(&p);
    p.dt = dt;
    return p;
}

static int all_finite(void)
{
    float v[] = {s.v_body, s.z_body, s.th_body, s.v_bogie[0], s.v_bogie[1], s.z_bogie[0],
                 s.th_bogie[1], s.v_ws[0], s.v_ws[3], s.w_ws[0], s.w_ws[1], s.w_ws[2],
                 s.w_ws[3], s.brake.p_cyl[0], s.out[0].f_creep, s.out[0].n_wheel};
    for (size_t i = 0; i < sizeof v / sizeof v[0]; i++) {
        if (!(v[i] == v[i]) || v[i] > 1e30f || v[i] < -1e30f) return 0;
    }
    return 1;
}

/* Sliding speed of disk past pads of wheelset i (model/plant.c's g_i), from the state. */
static double pad_sliding(int i)
{
    double sgn = (i % 2 == 0) ? 1.0 : -1.0;
    int j = i / 2;
    double rd = c.p.brake.r_disk, arm = c.p.l2 - rd;
    return -sgn * rd * s.w_ws[i] - (s.vz_bogie[j] - sgn * arm * s.om_bogie[j]);
}

/* Brake from v0 (m/s) with the given inputs until stopped (v < 1 mm/s) or t_max. */
static struct run_result brake_run(const struct plant_params *p, float v0, float p_start,
                                   const struct plant_inputs *in, double t_max)
{
    struct run_result r = {0, 0, 1, 0, 0, 0, {0}, 0};
    CHECK(plant_prepare(p, &c) == 0);
    plant_reset(&c, &s, v0, p_start);
    uint64_t max_steps = (uint64_t)(t_max / p->dt);
    while (s.step < max_steps) {
        plant_step(&c, &s, in);
        if (s.v_body < r.min_v) r.min_v = s.v_body;
        for (int i = 0; i < PLANT_AXLES; i++) {
            double g = pad_sliding(i);
            /* P g with g's rounding (1e-5 m/s, as for sticking) taken off */
            double pg = s.pad_fz[i] * g - fabs(s.pad_fz[i]) * 1e-5;
            if (!s.stuck[i] && pg > r.max_pg_slide) r.max_pg_slide = pg;
            if (s.stuck[i] && fabs(g) > r.max_g_stuck) r.max_g_stuck = fabs(g);
            if (s.v_body > 1.0f && s.out[i].v_wheel < 0.05f * s.v_body) r.locked_s[i] += p->dt;
        }
        if ((s.step & 1023) == 0 && !all_finite()) {
            r.finite = 0;
            break;
        }
        if (s.v_body < 1e-3f) {
            r.stopped = 1;
            break;
        }
    }
    r.distance = plant_position_m(&s);
    r.time = plant_time_s(&c, &s);
    return r;
}

static struct plant_inputs inputs(float mu, float p_demand)
{
    struct plant_inputs in = {{mu, mu, mu, mu}, p_demand, {VALVE_FILL, VALVE_FILL, VALVE_FILL, VALVE_FILL}};
    return in;
}

static double closed_form(const struct plant_params *p, float v0, double f_disk)
{
    double m = p->m_body + 2.0 * p->m_bogie + 4.0 * p->m_ws;
    double r = p->r_wheel[0];
    double meq = m + 4.0 * p->i_ws / (r * r);
    double a = 4.0 * p->brake.n_disk * f_disk * p->brake.r_disk / r / meq;
    return (double)v0 * v0 / (2.0 * a);
}

static void test_coasting(void)
{
    struct plant_params p = base(1e-4f);
    struct plant_inputs in = inputs(0.3f, 0.0f);
    CHECK(plant_prepare(&p, &c) == 0);
    plant_reset(&c, &s, 100.0f / 3.6f, 0.0f);
    for (int k = 0; k < 600000; k++) plant_step(&c, &s, &in);
    /* No brake, no running resistance in the model: 60 s later the speed is unchanged to
     * float rounding (1e-5 m/s over 600000 compensated steps) and the distance is v0 t. */
    CHECK_NEAR(s.v_body, 100.0 / 3.6, 1e-5);
    CHECK_NEAR(plant_position_m(&s), 100.0 / 3.6 * 60.0, 1e-3);
    /* Static load per wheel from the parameters: an eighth of the car's weight. */
    double w8 = (p.m_body + 2.0 * p.m_bogie + 4.0 * p.m_ws) * p.g / 8.0;
    for (int i = 0; i < PLANT_AXLES; i++) CHECK_NEAR(s.out[i].n_wheel, w8, w8 * 1e-6);
}

static void test_slow_sums(void)
{
    /* Position and wheel angle at 3 km/h and 10 us steps over 30 s (3e6 steps of 36000 and
     * 13000 units): each step's fraction of a unit is carried, so the sums are v t and
     * w t / 2 pi to the rounding of the float increments (1e-6 m, 1e-6 rev); dropping the
     * fractions lost 0.35 mm and 3.5e-4 rev. */
#ifdef __arm__
    struct plant_params p = base(1e-3f); /* under QEMU (30x slower): 3e4 steps of 1 ms */
    const uint64_t n = 30000;
#else
    struct plant_params p = base(1e-5f);
    const uint64_t n = 3000000;
#endif
    struct plant_inputs in = inputs(0.3f, 0.0f);
    CHECK(plant_prepare(&p, &c) == 0);
    const float v0 = 3.0f / 3.6f;
    plant_reset(&c, &s, v0, 0.0f);
    for (uint64_t k = 0; k < n; k++) plant_step(&c, &s, &in);
    double t = (double)n * (double)p.dt;
    double x_ref = (double)v0 * t;
    double rev = (double)s.angle[0] / (double)PLANT_ANGLE_ONE_REV;
    double rev_ref = (double)v0 / (double)p.r_wheel[0] * t / (2.0 * 3.14159265358979);
    printf("30 s at 3 km/h, h %g s: x %.7f m (v t %.7f), axle 1 %.7f rev (w t / 2 pi %.7f)\n",
           p.dt, plant_position_m(&s), x_ref, rev, rev_ref);
    CHECK_NEAR(plant_position_m(&s), x_ref, 1e-6);
    CHECK_NEAR(rev, rev_ref, 1e-6);
}

static void test_closed_form_and_convergence(void)
{
    const float v0 = 50.0f / 3.6f;
    const float f_disk = 6000.0f;
    double d[3];
    const float dts[3] = {1e-3f, 1e-4f, 1e-5f};
#ifdef __arm__
    const int n_dt = 2; /* under QEMU the 2e6 steps at 10 us are left to the native build */
#else
    const int n_dt = 3;
#endif
    d[2] = 0.0;
    for (int k = 0; k < n_dt; k++) {
        struct plant_params p = base(dts[k]);
        struct brake_consts bc;
        brake_prepare(&p.brake, p.dt, &bc);
        float pc = brake_pressure_for_force(&p.brake, &bc, f_disk);
        struct plant_inputs in = inputs(0.3f, pc);
        struct run_result r = brake_run(&p, v0, pc, &in, 60.0);
        d[k] = r.distance;
        CHECK(r.stopped && r.finite);
    }
    struct plant_params p = base(1e-4f);
    double ref = closed_form(&p, v0, f_disk);
    printf("constant 6 kN from 50 km/h: closed form %.4f m; h=1ms %.4f, 100us %.4f, 10us %.4f m\n",
           ref, d[0], d[1], d[2]);
    printf("  error vs closed form at 100 us %.4f %%, 100 us vs 10 us %.5f %%\n",
           100.0 * (d[1] - ref) / ref, 100.0 * (d[1] - d[2]) / d[2]);
    /* The closed form treats the car as rigid and rolling without creep; the suspension's
     * deflection (mm over 144 m) and the creepage (3e-4 of the wheel's turn, not of the car's
     * travel) move the distance by 0.002 %: 0.01 % leaves room for rounding only. */
    CHECK_NEAR(d[1], ref, ref * 1e-4);
    /* First-order integrator: h and h/10 agree to 0.001 % here, h = 1 ms to 0.01 %. */
    if (n_dt == 3) {
        CHECK_NEAR(d[1], d[2], d[2] * 1e-5);
        CHECK_NEAR(d[0], d[2], d[2] * 1e-4);
    } else {
        CHECK_NEAR(d[0], d[1], d[1] * 1e-4);
    }
}

/* Quasi-static loads of the car decelerating at a with pad force pad per wheelset (vertical,
 * all disks, every wheel rolling), from the free bodies (x forward, heights above rail):
 *  carbody: m_body a forward at h_body, each bogie's secondary pushes it back by m_body a / 2 at
 *    the secondary's height h_c (air spring shear and traction link share the force by their
 *    stiffness; dampers carry none at constant speed difference): the front secondary carries
 *    D = m_body a (h_body - h_c) / (2 l1) more than half the body's weight, the rear D less;
 *  bogie with its wheelsets (the pads inside it): moments about the rail under its centre of
 *    m_body a / 2 at h_c, m_bogie a at h_bogie, 2 m_ws a at r, and the spin inertia couples
 *    2 I_ws a / r, balanced by the axle loads: lead minus trail per wheel M / (2 l2);
 *  bogie frame alone: the pad couple 2 pad (l2 - r_disk) nose up, the secondary's m_body a / 2
 *    at h_c and the axle boxes' m_body a / 2 + m_bogie a at r, against the primary vertical
 *    springs' pitch stiffness 4 kz_ps l2^2 (the wheelsets follow longitudinally): its pitch;
 *  carbody pitch: D over the air springs and primary springs in series, over 2 l1.
 * The stiffness split of the secondary force neglects the relative pitch of body and bogie
 * (1.3 mm of 1.8 mm over 0.4 m of height): a few per cent of M, under 0.1 % of a load. */
struct static_loads {
    double n[PLANT_AXLES]; /* per wheel, N */
    double th_bogie, th_body;
};

static struct static_loads static_balance(const struct plant_params *p, double a, double pad)
{
    struct static_loads r;
    double r0 = p->r_wheel[0];
    double k_sec = 2.0 * p->kx_as + p->kx_tl;
    double h_c = (2.0 * p->kx_as * p->h_as + p->kx_tl * p->h_tl) / k_sec;
    double f_c = p->m_body * a / 2.0;
    double d = p->m_body * a * (p->h_body - h_c) / (2.0 * p->l1);
    double m = f_c * h_c + p->m_bogie * a * p->h_bogie + 2.0 * p->m_ws * a * r0 +
               2.0 * p->i_ws * a / r0;
    double bogie_w = (p->m_bogie + 2.0 * p->m_ws) * p->g;
    for (int j = 0; j < PLANT_BOGIES; j++) {
        double v_sec = p->m_body * p->g / 2.0 + (j == 0 ? d : -d);
        double mean = (v_sec + bogie_w) / 4.0;
        r.n[2 * j] = mean + m / (4.0 * p->l2);
        r.n[2 * j + 1] = mean - m / (4.0 * p->l2);
    }
    double m_frame = 2.0 * pad * (p->l2 - p->brake.r_disk) + f_c * (p->h_bogie - h_c) -
                     (f_c + p->m_bogie * a) * (p->h_bogie - r0);
    r.th_bogie = m_frame / (4.0 * p->kz_ps * p->l2 * p->l2);
    double dz = d / (2.0 * p->kz_as) + d / (4.0 * p->kz_ps); /* front lower, rear higher */
    r.th_body = -2.0 * dz / (2.0 * p->l1);
    return r;
}

static void test_static_loads(void)
{
    /* A constant pad force from t = 0 (constant-force mode): 6 kN per disk from 100 km/h,
     * 10 s later the suspension transients have died out (slowest: carbody pitch at 1 Hz
     * with 10 % damping, 1.6 s time constant: e^-6). */
    struct plant_params p = base(1e-4f);
    struct brake_consts bc;
    brake_prepare(&p.brake, p.dt, &bc);
    const double f_disk = 6000.0;
    float pc = brake_pressure_for_force(&p.brake, &bc, (float)f_disk);
    struct plant_inputs in = inputs(0.3f, pc);
    CHECK(plant_prepare(&p, &c) == 0);
    plant_reset(&c, &s, 100.0f / 3.6f, pc);
    for (int k = 0; k < 100000; k++) plant_step(&c, &s, &in);
    /* Deceleration of the rigid car rolling without creep, as the closed form. */
    double r0 = p.r_wheel[0];
    double mass = p.m_body + 2.0 * p.m_bogie + 4.0 * p.m_ws;
    double a = 4.0 * p.brake.n_disk * f_disk * p.brake.r_disk / r0 /
               (mass + 4.0 * p.i_ws / (r0 * r0));
    struct static_loads st = static_balance(&p, a, p.brake.n_disk * f_disk);
    double sum = 0.0;
    printf("constant 6 kN/disk at 10 s: wheel loads");
    for (int i = 0; i < PLANT_AXLES; i++) printf(" %.1f", s.out[i].n_wheel);
    printf(" N; static balance");
    for (int i = 0; i < PLANT_AXLES; i++) printf(" %.1f", st.n[i]);
    printf(" N\n  pitch: bogies %.4e %.4e rad (static %.4e), body %.4e rad (static %.4e)\n",
           s.th_bogie[0], s.th_bogie[1], st.th_bogie, s.th_body, st.th_body);
    for (int i = 0; i < PLANT_AXLES; i++) {
        /* Held to 0.2 %; the model is within 0.07 % (the split's neglect). */
        CHECK_NEAR(s.out[i].n_wheel, st.n[i], st.n[i] * 2e-3);
        sum += 2.0 * s.out[i].n_wheel;
    }
    /* Rail loads carry the weight: vertical forces inside the car cancel (float sums of
     * 50 kN loads: 1e-6). */
    CHECK_NEAR(sum, mass * p.g, mass * p.g * 1e-6);
    /* Load transfer across the car (front pair minus rear pair = D) from the carbody's
     * deceleration and heights, within the split's neglect (5 %). */
    double shift = (s.out[0].n_wheel + s.out[1].n_wheel) - (s.out[2].n_wheel + s.out[3].n_wheel);
    double shift_ref = (st.n[0] + st.n[1]) - (st.n[2] + st.n[3]);
    CHECK(shift > 0.0);
    CHECK_NEAR(shift, shift_ref, 0.05 * shift_ref);
    /* Leading wheelsets gain: the moment balance of each bogie. */
    CHECK(s.out[0].n_wheel > s.out[1].n_wheel && s.out[2].n_wheel > s.out[3].n_wheel);
    /* Carbody nose down (theta > 0 is nose up); bogie frames nose up: the caliper couple
     * 2 P (l2 - r_disk) outweighs the braking moment on the frame. Magnitudes within the
     * split's neglect. */
    CHECK(s.th_body < 0.0f && s.th_bogie[0] > 0.0f && s.th_bogie[1] > 0.0f);
    CHECK_NEAR(s.th_bogie[0], st.th_bogie, 0.03 * st.th_bogie);
    CHECK_NEAR(s.th_bogie[1], st.th_bogie, 0.03 * st.th_bogie);
    CHECK_NEAR(s.th_body, st.th_body, -0.05 * st.th_body);
}

static void test_lock(void)
{
    /* Seed test (b) without WSP: wheelset 1 at 5 % of 0.3 under emergency braking locks. */
    struct plant_params p = base(1e-4f);
    struct plant_inputs in = inputs(0.3f, 400e3f);
    in.mu[0] = 0.015f;
    struct run_result r = brake_run(&p, 100.0f / 3.6f, 0.0f, &in, 120.0);
    printf("emergency, axle 1 mu 0.015: stop %.1f m in %.1f s, axle 1 locked %.2f s, axle 2 %.2f s\n",
           r.distance, r.time, r.locked_s[0], r.locked_s[1]);
    CHECK(r.stopped);
    CHECK(r.locked_s[0] > 1.0);
    CHECK(r.locked_s[1] == 0.0 && r.locked_s[2] == 0.0 && r.locked_s[3] == 0.0);
}

static void test_stability_sweep(void)
{
    const float speeds[] = {400.0f, 200.0f, 100.0f, 20.0f, 3.0f};
    const float mus[] = {0.3f, 0.05f};
    const float dts[] = {1e-3f, 1e-4f, 1e-5f}; /* sim.dt's range: 1e-5 .. 1e-3 */
    int runs = 0;
    for (int model = 0; model < 2; model++) {
        for (size_t a = 0; a < sizeof speeds / sizeof speeds[0]; a++) {
            for (size_t b = 0; b < sizeof mus / sizeof mus[0]; b++) {
                for (size_t k = 0; k < sizeof dts / sizeof dts[0]; k++) {
                    if (dts[k] < 1e-4f && speeds[a] > 20.0f) continue; /* runtime budget */
#ifdef __arm__
                    /* Under QEMU (about 30x slower) the same code runs a subset: every
                     * speed and adhesion at h = 1 ms, the low speeds also at 100 us. */
                    if (dts[k] < 1e-3f && speeds[a] > 20.0f) continue;
                    if (dts[k] < 1e-4f) continue;
#endif
                    struct plant_params p = base(dts[k]);
                    p.contact.model = model ? CONTACT_POLACH : CONTACT_KALKER;
                    struct plant_inputs in = inputs(mus[b], 400e3f);
                    in.mu[0] = mus[b] * 0.05f; /* one axle nearly without adhesion */
                    float v0 = speeds[a] / 3.6f;
                    /* Upper bound on the stop time: half the smaller of the brake's and the
                     * rail's deceleration (Polach's friction falls to 0.4 mu when sliding),
                     * plus the brake build-up. */
                    double a_brake = 1.18, a_rail = 0.4 * mus[b] * 9.81;
                    double t_bound = v0 / (0.5 * (a_brake < a_rail ? a_brake : a_rail)) + 5.0;
                    struct run_result r = brake_run(&p, v0, 0.0f, &in, t_bound);
                    runs++;
                    /* Coulomb's law at the pads: sliding pads push against the sliding
                     * (P g <= 0: they only dissipate), sticking pads move with the disk (1e-5
                     * m/s: rounding of r_disk w at 100 rad/s). */
                    int ok = r.finite && r.stopped && r.max_pg_slide <= 0.0 &&
                             r.max_g_stuck < 1e-5 && r.min_v > -1e-3;
                    if (!ok) {
                        printf("unstable: model %d v0 %.0f mu %.2f dt %g: finite %d stopped %d "
                               "t %.1f min v %.3g sliding P g %.3g stuck g %.3g\n", model,
                               speeds[a], mus[b], dts[k], r.finite, r.stopped, r.time, r.min_v,
                               r.max_pg_slide, r.max_g_stuck);
                    }
                    CHECK(ok);
                    /* After the stop, brake applied: the elastic wind-up of the braking rolls
                     * the car back a little (bogie frames pitched nose up by the caliper couple,
                     * 6.3e-3 rad in emergency, are locked to the wheels by the pads: they roll
                     * r (l2 - r_disk) / r_disk 6.3e-3 = 11 mm as the frames return; the
                     * carbody's secondary and the primary deflections add the rest of the 21 mm
                     * measured) and must die out: over 10 s (under QEMU 6 s at 1 ms only) the
                     * car moves back less than 25 mm;
                     * in the last 2 s it is still (|v| < 0.1 mm/s), no creep force over 1 % of
                     * the wheel load (the residual creeps slowly through zero) changes sign
                     * more than twice and no wheel load swings by 0.1 % (the
                     * chatter seen before swung 37-54 kN at 500 sign changes a second). */
                    double x_stop = plant_position_m(&s), x_min = x_stop, v_late = 0.0;
                    double n_lo[PLANT_AXLES], n_hi[PLANT_AXLES];
                    for (int w = 0; w < PLANT_AXLES; w++) n_lo[w] = 1e9, n_hi[w] = 0.0;
                    int flips = 0;
                    float last[PLANT_AXLES];
                    for (int w = 0; w < PLANT_AXLES; w++) last[w] = s.out[w].f_creep;
#ifdef __arm__
                    /* QEMU: the runtime budget; the native build covers every step size */
                    const double after = p.dt < 1e-3f ? 0.0 : 6.0;
#else
                    const double after = 10.0;
#endif
                    uint64_t more = (uint64_t)(after / p.dt), late = (uint64_t)((after - 2.0) / p.dt);
                    for (uint64_t n = 0; n < more; n++) {
                        plant_step(&c, &s, &in);
                        double x = plant_position_m(&s);
                        if (x < x_min) x_min = x;
                        if (n >= late) {
                            if (fabs(s.v_body) > v_late) v_late = fabs(s.v_body);
                            for (int w = 0; w < PLANT_AXLES; w++) {
                                float f = s.out[w].f_creep, f1 = 0.01f * c.n_static[w];
                                if ((f > f1 && last[w] < -f1) || (f < -f1 && last[w] > f1))
                                    flips++;
                                if (fm_absf(f) > f1) last[w] = f;
                                if (s.out[w].n_wheel < n_lo[w]) n_lo[w] = s.out[w].n_wheel;
                                if (s.out[w].n_wheel > n_hi[w]) n_hi[w] = s.out[w].n_wheel;
                            }
                        }
                    }
                    double swing = 0.0;
                    for (int w = 0; w < PLANT_AXLES; w++) {
                        if (n_hi[w] - n_lo[w] > swing) swing = n_hi[w] - n_lo[w];
                    }
                    int settled = x_stop - x_min < 0.025 && v_late < 1e-4 && flips <= 2 &&
                                  swing < 1e-3 * c.n_static[0] && all_finite();
                    if (after == 0.0) settled = all_finite();
                    if (!settled) {
                        printf("not settled: model %d v0 %.0f mu %.2f dt %g: rolled back %.4f m, "
                               "late |v| %.3g, creep sign changes %d, load swing %.0f N\n", model,
                               speeds[a], mus[b], dts[k], x_stop - x_min, v_late, flips, swing);
                    }
                    if (speeds[a] == 100.0f && model == 0 && b == 0) {
                        printf("  100 km/h, mu 0.3, h %g: rolled back %.2f mm after the stop\n",
                               dts[k], 1e3 * (x_stop - x_min));
                    }
                    CHECK(settled);
                }
            }
        }
    }
    printf("stability sweep: %d runs (both laws, 3-400 km/h, mu 0.3/0.05 with axle 1 at 5 %%, "
           "h 10 us-1 ms)\n", runs);
}

/* A locked wheel on contaminated rail, wet Polach set on mu 0.06: force by hand (double, libm)
 * from the creepage, slip speed and load the step used; with the own contact on, its friction
 * against lambda = e^(-tau W_f) recomputed from the outputs (W from the last step's force,
 * creepage and load), W_f's lag stepped at the wheel's turn (every 4th step) by
 * 1 - (1 - h / t_w)^4; the rail's mu falls from 0.06 to 0.05 at 3.5 s, and the friction
 * follows both changes the step they happen. */
static void test_locked_polach(int own)
{
    struct plant_params p = base(1e-4f);
    p.contact.model = CONTACT_POLACH;
    contact_polach_wet(&p.contact);
    p.contact.own = own;
    CHECK(plant_prepare(&p, &c) == 0);
    plant_reset(&c, &s, 100.0f / 3.6f, 400e3f);
    struct plant_inputs in = inputs(0.06f, 400e3f);
    const double h = p.dt, mu_d = 0.06, mu_late = 0.05;
    const double mu_r = fmin(p.contact.r_own * mu_d, p.contact.mu_clean);
    const double mu_r_late = fmin(p.contact.r_own * mu_late, p.contact.mu_clean);
    const double g_shear = p.contact.e_young / (2.0 * (1.0 + p.contact.poisson));
    double w_f = 0.0, lam = 1.0, creep_prev = 0.0, f_lin_prev = 0.0, worst_f = 0.0, worst_mu = 0.0, f_prev = 0.0, mu_3s = 0.0;
    long locked_steps = 0;
    for (long k = 0; k < 40000; k++) {
        double v = s.v_ws[0], w = s.w_ws[0], r = p.r_wheel[0];
        /* a cell entry at 3.5 s: the blend follows the rail's new mu at once */
        const int late = k >= 35000;
        for (int i = 0; i < PLANT_AXLES; i++) in.mu[i] = late ? (float)mu_late : (float)mu_d;
        plant_step(&c, &s, &in);
        const struct plant_axle_out *o = &s.out[0];
        double n = o->n_wheel, slip = fabs(v - r * w), creep = o->creep;
        double f_lin = c.kalker_k[0] * cbrt(n) * cbrt(n);
        /* wheel 1's W_f and lambda move every 4th step (its turn), by the lag over 4 steps */
        if (k % 4 == 0 && f_lin_prev > 0.0) {
            double w_spec = fabs(f_prev * creep_prev) * g_shear * p.contact.c11 / PI_D / f_lin_prev;
            w_f += (w_spec - w_f) * (1.0 - pow(1.0 - h / p.contact.t_own, 4.0));
            lam = exp(-p.contact.tau_own * w_f);
        }
        const double mu_rail = late ? mu_late : mu_d, mu_rec = late ? mu_r_late : mu_r;
        double mu0 = own ? mu_rec + lam * (mu_rail - mu_rec) : mu_rail;
        f_prev = o->f_creep;
        creep_prev = creep;
        f_lin_prev = f_lin;
        worst_mu = fmax(worst_mu, fabs(o->mu_own - mu0));
        if (k == 30000) mu_3s = o->mu_own;
        if (creep < 0.999) continue;
        locked_steps++;
        /* Polach by hand: mu_w = mu0 ((1 - A) e^(-B w) + A), eps = pi f s / (4 N mu_w) */
        double mu_w = o->mu_own * ((1.0 - p.contact.a_inf) * exp(-p.contact.b_decay * slip) +
                                   p.contact.a_inf);
        double eps = PI_D * f_lin * creep / (4.0 * n * mu_w);
        double ae = p.contact.ka * eps;
        double f_hand = 2.0 * n * mu_w / PI_D * (ae / (1.0 + ae * ae) + atan(p.contact.ks * eps));
        worst_f = fmax(worst_f, fabs(o->f_creep - f_hand) / f_hand);
    }
    printf("locked wheel, polach wet, own %d: %ld locked steps, force against the hand formula "
           "%.2e (relative), friction against e^(-tau W_f) %.2e; mu at 3 s %.4f (mu_d %.2f, mu_r %.2f)\n",
           own, locked_steps, worst_f, worst_mu, (double)mu_3s, mu_d, mu_r);
    CHECK(locked_steps > 15000); /* locked from about 2 s on */
    /* float against double, and the step's linear correction (the car decelerates 6e-5 m/s a
     * step): 1e-4 */
    CHECK(worst_f < 1e-4);
    /* the same sampled filter in double: float sums only (8.4e-7 measured) */
    CHECK(worst_mu < 5e-5 * mu_late);
    if (own) {
        CHECK(mu_3s > mu_d + 0.2 * (mu_r - mu_d)); /* the long slide's own mu has risen */
    } else {
        CHECK(mu_3s == (float)mu_d);
    }
}

/* mu_avail on the programme's physics (Polach wet, own contact, a wheel locking on mu 0.06):
 * recomputed from the step's inputs and outputs with contact_mu_avail, it is each step's for
 * every wheel with brake.ideal (the limit needs it) and over the first 4 steps; otherwise a
 * wheel's changes only at its turn (step k with k mod 4 = its index), where it is that step's,
 * and between turns it is at most 3 steps old: its largest departure from the step's value. */
static double test_mu_avail_turns(int ideal)
{
    struct plant_params p = base(1e-4f);
    p.contact.model = CONTACT_POLACH;
    contact_polach_wet(&p.contact);
    p.contact.own = 1;
    p.brake.ideal = ideal;
    CHECK(plant_prepare(&p, &c) == 0);
    plant_reset(&c, &s, 100.0f / 3.6f, 400e3f);
    struct plant_inputs in = inputs(0.06f, 400e3f);
    double worst_stale = 0.0;
    int fresh_ok = 1, turns_ok = 1;
    for (long k = 0; k < 30000; k++) {
        float v[PLANT_AXLES], prev[PLANT_AXLES];
        for (int i = 0; i < PLANT_AXLES; i++) {
            v[i] = s.v_ws[i];
            prev[i] = s.out[i].mu_avail;
        }
        plant_step(&c, &s, &in);
        for (int i = 0; i < PLANT_AXLES; i++) {
            const struct plant_axle_out *o = &s.out[i];
            const float va = fabsf(v[i]);
            const float d = va > p.contact.v_reg ? va : p.contact.v_reg;
            const float f_lin = c.kalker_k[i] * s.n13[i] * s.n13[i];
            const float now = contact_mu_avail(&p.contact, &c.peak, f_lin, o->n_wheel, d, o->mu_own);
            const int turn = ideal || k < 4 || k % 4 == i;
            if (turn) {
                fresh_ok = fresh_ok && o->mu_avail == now;
            } else {
                turns_ok = turns_ok && o->mu_avail == prev[i];
                worst_stale = fmax(worst_stale, fabs((double)o->mu_avail - now) / now);
            }
        }
    }
    printf("mu_avail, polach wet, own 1, ideal %d: the step's at every turn %d, unchanged between "
           "turns %d, largest departure between turns %.2e (relative)\n", ideal, fresh_ok,
           turns_ok, worst_stale);
    CHECK(fresh_ok);
    CHECK(turns_ok);
    return worst_stale;
}

/* Brake per axle (brake.per_axle 1): each wheelset's pads carry the capacity of its own
 * cylinder. Cylinders 1 and 3 fill to 400 kPa, 2 and 4 vent; while the wheels roll the pads
 * slide, so |P_i| is exactly that capacity, n_disk mu_pad l_r eta (p A_p - F_spring p / P_max)
 * in double from the parameters (the seed's spring model) at the cylinder's pressure. */
static void test_per_axle_pads(void)
{
    struct plant_params p = base(1e-4f);
    p.brake.per_axle = 1;
    CHECK(plant_prepare(&p, &c) == 0);
    plant_reset(&c, &s, 100.0f / 3.6f, 0.0f);
    struct plant_inputs in = inputs(0.3f, 400e3f);
    in.valve[1] = in.valve[3] = VALVE_VENT;
    double worst = 0.0, least_ratio = 1e9, most_ratio = 0.0;
    for (long k = 0; k < 20000; k++) {
        plant_step(&c, &s, &in);
        if (k < 10000) continue; /* past dead time and most of the fill */
        double cap[PLANT_AXLES];
        for (int i = 0; i < PLANT_AXLES; i++) {
            const struct brake_params *b = &p.brake;
            double pc = s.brake.p_cyl[i];
            cap[i] = b->n_disk * b->mu_pad * b->lever * b->eta *
                     (pc * b->a_piston - b->f_spring * pc / b->p_max);
            double err = fabs(fabs(s.pad_fz[i]) - fmax(cap[i], 0.0));
            worst = fmax(worst, err / (fabs(cap[0]) + 1.0));
        }
        least_ratio = fmin(least_ratio, fabs(s.pad_fz[0]) / (fabs(s.pad_fz[1]) + 1.0));
        most_ratio = fmax(most_ratio, fabs(s.pad_fz[2]) / (fabs(s.pad_fz[0]) + 1.0));
    }
    printf("per-axle brake: pad forces against each cylinder's capacity %.2e (relative), "
           "filled over vented axle >= %.0f, axle 3 / axle 1 <= %.4f\n", worst, least_ratio, most_ratio);
    CHECK(worst < 1e-6);        /* float against double: a few ulp of a 20 kN force */
    CHECK(least_ratio > 100.0); /* the vented cylinders are empty */
    CHECK(most_ratio < 1.0001); /* the two filled cylinders fill alike */
}

/* The multi-rate step's schedule: plant_prepare takes slow_div 1..PLANT_SLOW_DIV_MAX only, and
 * each cycle refreshes every connector group exactly once, a non-empty share each phase. */
static void test_multirate_schedule(void)
{
    struct plant_params p = base(1e-4f);
    for (int d = 0; d <= PLANT_SLOW_DIV_MAX + 1; d++) {
        p.slow_div = d;
        const int ok = plant_prepare(&p, &c) == 0;
        CHECK(ok == (d >= 1 && d <= PLANT_SLOW_DIV_MAX));
        if (!ok) continue;
        unsigned all = 0;
        int disjoint = 1, each = 1;
        for (int k = 0; k < d; k++) {
            disjoint &= (all & c.slow_due[k]) == 0;
            each &= c.slow_due[k] != 0;
            all |= c.slow_due[k];
        }
        CHECK(all == (1u << PLANT_CONNS) - 1u);
        CHECK(disjoint && each);
    }
}

/* test_multirate's runs: slow_div 1 and 4 side by side on the same inputs, from 100 km/h, the
 * brake at pc from t = 0 (step_at_0) or after 1 s of coasting; the largest relative difference
 * of a step's wheel loads over the first MR_STEPS steps and the last step it exceeds 1e-4,
 * the loads at 1 s (coasting unless step_at_0) and at 11 s (braking, the suspension settled),
 * and each stop. */
struct mr_run {
    double worst_step, d_static, d_brake, distance, d_distance;
    long last_above;
};
#define MR_STEPS 30000

static void mr_run(float pc, int step_at_0, struct mr_run *r)
{
    static struct plant_consts c4;
    static struct plant_state s4;
    struct plant_params p = base(1e-4f);
    CHECK(plant_prepare(&p, &c) == 0);
    p.slow_div = 4;
    CHECK(plant_prepare(&p, &c4) == 0);
    plant_reset(&c, &s, 100.0f / 3.6f, step_at_0 ? pc : 0.0f);
    plant_reset(&c4, &s4, 100.0f / 3.6f, step_at_0 ? pc : 0.0f);
    struct plant_inputs in = inputs(0.3f, 0.0f);
    *r = (struct mr_run){0.0, 0.0, 0.0, 0.0, 0.0, -1};
    for (long k = 0; (s.v_body > 1e-3f || s4.v_body > 1e-3f) && k < 2000000; k++) {
        in.p_demand = k < 10000 && !step_at_0 ? 0.0f : pc;
        if (s.v_body > 1e-3f) plant_step(&c, &s, &in);
        if (s4.v_body > 1e-3f) plant_step(&c4, &s4, &in);
        for (int i = 0; i < PLANT_AXLES; i++) {
            const double n1 = s.out[i].n_wheel, d = fabs(s4.out[i].n_wheel - n1) / n1;
            if (k < MR_STEPS) {
                r->worst_step = fmax(r->worst_step, d);
                if (d > 1e-4) r->last_above = k;
            }
            if (k == 9999) r->d_static = fmax(r->d_static, d);
            if (k == 109999) r->d_brake = fmax(r->d_brake, d);
        }
    }
    r->distance = plant_position_m(&s4);
    r->d_distance = fabs(r->distance - plant_position_m(&s)) / plant_position_m(&s);
}

/* The multi-rate step at slow_div 4 against every group every step (1): the stop of a constant
 * 6 kN per disk and the static and braking wheel loads within 1e-4 relative (0.01 %); the
 * seed's (b), axle 1 at 5 % adhesion, locks as long within 1e-4. Each step's loads through
 * the cylinder's fill held to 1e-4 too; at a force step from t = 0 (the seed's (a)), where
 * the frames' 7-11 Hz modes ring for 0.1 s, they differ more: printed, held to 5e-3 (a held
 * force is a delay of 1.5 steps on average: model/README.md). */
static void test_multirate(void)
{
    struct plant_params p = base(1e-4f);
    struct brake_consts bc;
    brake_prepare(&p.brake, p.dt, &bc);
    const float pc = brake_pressure_for_force(&p.brake, &bc, 6000.0f);
    struct mr_run ra, rf;
    mr_run(pc, 1, &ra); /* the seed's (a): the force from t = 0, a step */
    mr_run(pc, 0, &rf); /* through the cylinder's fill after 1 s of coasting */
    struct plant_inputs in = inputs(0.3f, 400e3f);
    in.mu[0] = 0.015f;
    p.slow_div = 1;
    struct run_result l1 = brake_run(&p, 100.0f / 3.6f, 0.0f, &in, 120.0);
    p.slow_div = 4;
    struct run_result l4 = brake_run(&p, 100.0f / 3.6f, 0.0f, &in, 120.0);
    const double d_lock = fabs(l4.locked_s[0] - l1.locked_s[0]) / l1.locked_s[0];
    const double d_lock_dist = fabs(l4.distance - l1.distance) / l1.distance;
    printf("multi-rate, slow_div 4 against 1 (relative): 6 kN/disk from t = 0: stop %.1e, loads "
           "over the first 3 s %.1e, above 1e-4 until %.4f s; after 1 s coasting: stop %.3f m "
           "(%.1e), loads static %.1e, braking %.1e, over the fill %.1e; axle 1 at mu 0.015 "
           "locked %.4f s (%.1e), stop %.1e\n",
           ra.d_distance, ra.worst_step, (ra.last_above + 1) * 1e-4, rf.distance, rf.d_distance,
           rf.d_static, rf.d_brake, rf.worst_step, l4.locked_s[0], d_lock, d_lock_dist);
    CHECK(ra.d_distance < 1e-4);
    CHECK(ra.worst_step < 5e-3);
    CHECK(ra.last_above < 1500); /* within 0.15 s of the step (0.11 s measured) */
    CHECK(rf.d_distance < 1e-4);
    CHECK(rf.d_static < 1e-4);
    CHECK(rf.d_brake < 1e-4);
    CHECK(rf.worst_step < 1e-4);
    CHECK(l1.locked_s[0] > 1.0);
    CHECK(d_lock < 1e-4);
    CHECK(d_lock_dist < 1e-4);
}

/* The suspension modes of the default car, each as one degree of freedom (mass or inertia,
 * the stiffness and damping of the groups that carry it), and what holding its force over
 * slow_div steps does to it. One cycle of the step (the force from the state at the cycle's
 * start, then slow_div symplectic Euler steps) is a 2 x 2 map; its eigenvalues z give
 * s = ln z / (slow_div h), the damping ratio -Re s / |s|. A held force is a delay of
 * tau = (slow_div - 1) h / 2 on average: m s^2 + (c s + k) e^(-s tau) = 0, whose root moves to
 * first order by ds = tau s (c s + k) / (2 m s + c) from the continuous one s0 (for light
 * damping zeta falls by omega tau / 2). The map's change of zeta against that within 15 %,
 * every mode stable, none below 90 % of its damping every step. */
struct mr_mode {
    const char *name;
    double m, k, c;
};

static void mr_cycle(const struct mr_mode *md, double h, int div, double complex_s[2][2])
{
    double col[2][2];
    for (int e = 0; e < 2; e++) {
        double x = e == 0, v = e == 1, f = -(md->k * x + md->c * v);
        for (int n = 0; n < div; n++) {
            v += h * f / md->m;
            x += h * v;
        }
        col[e][0] = x;
        col[e][1] = v;
    }
    double tr = col[0][0] + col[1][1], det = col[0][0] * col[1][1] - col[1][0] * col[0][1];
    double disc = tr * tr / 4.0 - det;
    /* complex pair: z = tr/2 +- i sqrt(-disc); s = ln z / (div h) as (re, im) */
    for (int r = 0; r < 2; r++) {
        double zr = tr / 2.0, zi = 0.0;
        if (disc < 0.0) {
            zi = (r == 0 ? 1.0 : -1.0) * sqrt(-disc);
        } else {
            zr += (r == 0 ? 1.0 : -1.0) * sqrt(disc);
        }
        complex_s[r][0] = log(hypot(zr, zi)) / (div * h);
        complex_s[r][1] = atan2(zi, zr) / (div * h);
    }
}

static void test_multirate_modes(void)
{
    struct plant_params p = base(1e-4f);
    const double h = p.dt, dz = p.h_bogie - p.r_wheel[0], l1 = p.l1, l2 = p.l2;
    const struct mr_mode modes[] = {
        {"carbody bounce", p.m_body, 4.0 * p.kz_as, 4.0 * p.cz_as},
        {"carbody pitch", p.i_body, 4.0 * p.kz_as * l1 * l1, 4.0 * p.cz_as * l1 * l1},
        {"bogie longitudinal", p.m_bogie + 2.0 * p.m_ws, p.kx_tl + 2.0 * p.kx_as,
         2.0 * p.cx_as + 2.0 * p.cx_yd},
        {"bogie bounce", p.m_bogie, 4.0 * p.kz_ps + 2.0 * p.kz_as, 4.0 * p.cz_ps + 2.0 * p.cz_as},
        {"bogie pitch", p.i_bogie, 4.0 * p.kz_ps * l2 * l2 + 4.0 * p.kx_ps * dz * dz,
         4.0 * p.cz_ps * l2 * l2 + 4.0 * p.cx_ps * dz * dz},
        {"wheelset longitudinal", p.m_ws, 2.0 * p.kx_ps, 2.0 * p.cx_ps},
    };
    const int div = PLANT_SLOW_DIV_MAX;
    for (size_t m = 0; m < sizeof modes / sizeof modes[0]; m++) {
        const struct mr_mode *md = &modes[m];
        const double w = sqrt(md->k / md->m), zeta = md->c / (2.0 * sqrt(md->k * md->m));
        double s1[2][2], s4[2][2];
        mr_cycle(md, h, 1, s1);
        mr_cycle(md, h, div, s4);
        const int pair = s1[0][1] != 0.0;
        CHECK(s4[0][0] < 0.0 && s4[1][0] < 0.0); /* stable */
        if (pair) {
            const double z1 = -s1[0][0] / hypot(s1[0][0], s1[0][1]);
            const double z4 = -s4[0][0] / hypot(s4[0][0], s4[0][1]);
            const double tau = (div - 1) * h / 2.0;
            /* s0 = (-c + i sqrt(4 m k - c^2)) / (2 m); ds in complex arithmetic by hand */
            const double s0r = -md->c / (2.0 * md->m);
            const double s0i = sqrt(4.0 * md->m * md->k - md->c * md->c) / (2.0 * md->m);
            const double nr = md->c * s0r + md->k, ni = md->c * s0i;      /* c s + k */
            const double ar = s0r * nr - s0i * ni, ai = s0r * ni + s0i * nr; /* s (c s + k) */
            const double br = 2.0 * md->m * s0r + md->c, bi = 2.0 * md->m * s0i;
            const double bb = br * br + bi * bi;
            const double dsr = tau * (ar * br + ai * bi) / bb, dsi = tau * (ai * br - ar * bi) / bb;
            const double s1r = s0r + dsr, s1i = s0i + dsi;
            const double dz_form = -s1r / hypot(s1r, s1i) - zeta;
            printf("  %-22s %6.2f Hz  zeta %.4f (every step %.4f, held over %d %.4f: %+.4f, "
                   "first-order delay %+.4f), omega %d h %.4f, lag %.2f deg\n",
                   md->name, w / (2.0 * PI_D), zeta, z1, div, z4, z4 - z1, dz_form, div,
                   w * div * h, w * tau * 180.0 / PI_D);
            CHECK_NEAR(z4 - z1, dz_form, 0.15 * fabs(dz_form));
            CHECK(z4 > 0.9 * z1);
        } else {
            const double slow1 = fmin(-s1[0][0], -s1[1][0]), slow4 = fmin(-s4[0][0], -s4[1][0]);
            printf("  %-22s %6.2f Hz undamped, zeta %.2f: overdamped, slow root %.3f 1/s "
                   "(every step %.3f), omega %d h %.4f\n",
                   md->name, w / (2.0 * PI_D), zeta, slow4, slow1, div, w * div * h);
            CHECK_NEAR(slow4, slow1, 1e-3 * slow1);
        }
    }
}

/* plant_step's specialised copy (c.fast: the programme's path) against its general path on
 * the same parameters (c.fast cleared): the state bit for bit after every step of a stop at
 * 200 km/h on low, changing adhesion, the valves cycling so that wheels slide, lock and
 * recover, over the first steps (mu_avail of every wheel) and every phase of the multi-rate
 * cycle. And only that parameter set takes it. */
/* The pad solve's sliding test against its definition over every sign, zero, tiny, infinite
 * and NaN pair. */
static void test_pad_keeps_sliding(void)
{
    const float nan = __builtin_nanf("");
    const float v[] = {-__builtin_inff(), -1.0f, -1e-45f, -0.0f, 0.0f, 1e-45f, 1.0f,
                       __builtin_inff(), nan, -nan};
    const int nv = (int)(sizeof v / sizeof v[0]);
    int wrong = 0;
    for (int a = 0; a < nv; a++) {
        for (int b = 0; b < nv; b++) {
            float g = v[a], n = v[b];
            int want = g != 0.0f && (n > 0.0f) == (g > 0.0f) && n != 0.0f;
            wrong += plant_pad_keeps_sliding(g, n) != want;
        }
    }
    printf("pad sliding test against its definition: %d of %d pairs differ\n", wrong, nv * nv);
    CHECK(wrong == 0);
}

/* A specialised copy of plant_step (plain 0: c.fast's, 1: c.plain's) against the general one
 * on p from one start: the first step whose states differ (-1: none over n steps), the steps
 * with wheel 1 sliding above 20 % in *slid. demand_every > 0: the brake demand steps through
 * 400, 250, 350 and 150 kPa, one each demand_every steps. */
static long fast_path_differ(const struct plant_params *p, long n, long demand_every, long *slid,
                             int plain)
{
    CHECK(plant_prepare(p, &c) == 0);
    CHECK(plain ? (c.plain == 1 && c.fast == 0) : (c.fast == 1 && c.plain == 0));
    struct plant_consts c_any = c;
    c_any.fast = 0;
    c_any.plain = 0;
    static struct plant_state s_any;
    memset(&s, 0, sizeof s);
    memset(&s_any, 0, sizeof s_any);
    plant_reset(&c, &s, 200.0f / 3.6f, 0.0f);
    plant_reset(&c_any, &s_any, 200.0f / 3.6f, 0.0f);
    struct plant_inputs in = inputs(0.06f, 400e3f);
    static const float demand[4] = {400e3f, 250e3f, 350e3f, 150e3f};
    long differ_at = -1;
    *slid = 0;
    for (long k = 0; k < n && differ_at < 0; k++) {
        for (int i = 0; i < PLANT_AXLES; i++) {
            in.mu[i] = ((k / 2500 + i) % 3 == 0) ? 0.03f : 0.06f + 0.01f * (float)i;
        }
        /* cylinder 1 vents for 0.3 s of every second, cylinder 2 holds for 0.2 s */
        in.valve[0] = (k % 10000) < 3000 ? VALVE_VENT : VALVE_FILL;
        in.valve[1] = (k % 10000) >= 5000 && (k % 10000) < 7000 ? VALVE_HOLD : VALVE_FILL;
        if (demand_every > 0) {
            in.p_demand = demand[(k / demand_every) % 4];
        }
        plant_step(&c, &s, &in);
        plant_step(&c_any, &s_any, &in);
        if (memcmp(&s, &s_any, sizeof s) != 0) differ_at = k;
        if (s.out[0].creep > 0.2f) (*slid)++;
    }
    return differ_at;
}

/* p with cylinders drawing from a reservoir too small to fill both (10 L at 500 kPa: capped
 * at its pressure) and its feed refilling it: the brake's supply paths in a copy of the step. */
static struct plant_params small_supply(struct plant_params p)
{
    p.brake.supply = 1;
    p.brake.v_res = 0.010f;
    p.brake.p_charge = 500e3f;
    p.brake.q_feed = 0.002f;
    p.brake.v_cyl = 0.006f;
    return p;
}

/* Whether p's specialised copy of the step (plain 0: the programme's, c.fast; 1: the seed's,
 * c.plain) is taken for p and for no parameter set that differs from it in one of the things
 * the copy compiles in: the contact law, the own contact, the ideal brake, a cylinder per
 * axle, slow_div. */
static int copy_only_for(const struct plant_params *p, int plain)
{
    struct plant_consts k;
    int ok = plant_prepare(p, &k) == 0 && (plain ? k.plain : k.fast) == 1;
    for (int change = 0; change < 4 + PLANT_SLOW_DIV_MAX; change++) {
        struct plant_params q = *p;
        if (change == 0) {
            q.contact.model = q.contact.model == CONTACT_KALKER ? CONTACT_POLACH : CONTACT_KALKER;
        } else if (change == 1) {
            q.contact.own = !q.contact.own;
        } else if (change == 2) {
            q.brake.ideal = 1;
        } else if (change == 3) {
            q.brake.per_axle = 1;
        } else if (change - 3 != p->slow_div) {
            q.slow_div = change - 3;
        } else {
            continue;
        }
        ok = ok && plant_prepare(&q, &k) == 0 && (plain ? k.plain : k.fast) == 0;
    }
    return ok;
}

/* A specialised copy of the step (plain 0: the programme's, c.fast; 1: the seed's, c.plain)
 * against the general path for p, bit for bit: over 60000 steps of wheel 1 sliding, then with
 * the brake's other paths in the copy's inline pneumatics, the demand changing (several
 * changes inside one dead time, 0.15 s: 1000 steps apart, 1500 steps queued) and the small
 * supply (small_supply); and only p's parameter set takes the copy (copy_only_for). */
static void check_copy(const struct plant_params *p, int plain, const char *name)
{
    long slid;
    long differ_at = fast_path_differ(p, 60000, 0, &slid, plain);
    printf("%s against the general one: %s (%ld steps of wheel 1 sliding above 20 %%)\n", name,
           differ_at < 0 ? "bit for bit over 60000 steps" : "differ", slid);
    CHECK(differ_at == -1);
    CHECK(slid > 1000);
    struct plant_params ps = small_supply(*p);
    differ_at = fast_path_differ(&ps, 20000, 1000, &slid, plain);
    printf("%s, supply and changing demand: %s; reservoir %.1f kPa, cylinders %.1f / %.1f "
           "kPa\n", name, differ_at < 0 ? "bit for bit over 20000 steps" : "differ",
           (double)s.brake.p_res / 1e3, (double)s.brake.p_cyl[0] / 1e3,
           (double)s.brake.p_cyl[1] / 1e3);
    CHECK(differ_at == -1);
    CHECK(s.brake.p_res < 0.9f * ps.brake.p_charge); /* the cylinders drew from it */
    CHECK(copy_only_for(p, plain)); /* any other parameter set takes the general path */
}

/* The programme's parameter set, the one c.fast names: Polach's law (wet), the own contact,
 * slow_div 4, on the default car. */
static struct plant_params programme_set(void)
{
    struct plant_params p = base(1e-4f);
    p.contact.model = CONTACT_POLACH;
    contact_polach_wet(&p.contact);
    p.contact.own = 1;
    p.slow_div = PLANT_SLOW_DIV_MAX;
    return p;
}

/* The programme's copy (c.fast). */
static void test_fast_path(void)
{
    struct plant_params p = programme_set();
    check_copy(&p, 0, "fast path");
}

/* The seed's copy (c.plain: the Kalker law, no own contact, no ideal brake, a cylinder per
 * bogie, slow_div 1), on the default car. */
static void test_plain_path(void)
{
    struct plant_params p = base(1e-4f);
    check_copy(&p, 1, "seed's path");
}

/* The 64-bit positions advance by the floor of each step's increment plus the carried
 * fraction, the fraction kept in [0, 1): a step each for increments in (-1, 0), below -1, at
 * 0 and above, on the carbody's position and every wheel's angle, on each copy of the step
 * (the seed's, the programme's and the general one: per axle cylinders). */
static void check_advance(double before_units, double after_units, float after_frac, float turn)
{
    double whole = (double)floorf(turn);
    CHECK(after_frac >= 0.0f && after_frac < 1.0f);
    CHECK(after_units - before_units == whole);
    CHECK(after_frac == turn - (float)whole); /* the float difference: below 0 it rounds */
}

static void test_fixed_point_floor(void)
{
    struct plant_params sets[3];
    sets[0] = base(1e-4f);
    sets[1] = programme_set();
    sets[2] = base(1e-4f);
    sets[2].brake.per_axle = 1;
    const float incs[] = {-0.43f, -2.5f, -1.75f, 0.0f, 0.3f, 3.7f};
    const float fracs[] = {0.0f, 0.25f, 0.9f};
    struct plant_inputs in = inputs(0.3f, 0.0f);
    long checked = 0;
    for (int k = 0; k < 3; k++) {
        CHECK(plant_prepare(&sets[k], &c) == 0);
        CHECK(c.plain == (k == 0) && c.fast == (k == 1));
        for (size_t a = 0; a < sizeof incs / sizeof incs[0]; a++) {
            for (size_t b = 0; b < sizeof fracs / sizeof fracs[0]; b++) {
                plant_reset(&c, &s, 0.0f, 0.0f);
                const float h = c.p.dt;
                s.v_body = incs[a] / (h * c.pos_per_m);
                s.x_frac = fracs[b];
                for (int i = 0; i < PLANT_AXLES; i++) {
                    s.w_ws[i] = incs[(a + 1 + (size_t)i) % 6] / (h * c.angle_per_rad);
                    s.v_ws[i] = s.w_ws[i] * c.p.r_wheel[i];
                    s.angle_frac[i] = fracs[(b + (size_t)i) % 3];
                }
                struct plant_state s0 = s;
                plant_step(&c, &s, &in);
                check_advance((double)s0.x_pos, (double)s.x_pos, s.x_frac,
                              s.v_body * h * c.pos_per_m + s0.x_frac);
                for (int i = 0; i < PLANT_AXLES; i++) {
                    check_advance((double)s0.angle[i], (double)s.angle[i], s.angle_frac[i],
                                  s.w_ws[i] * h * c.angle_per_rad + s0.angle_frac[i]);
                }
                checked += 1 + PLANT_AXLES;
            }
        }
    }
    printf("fixed-point positions: %ld advances floored, fractions in [0, 1)\n", checked);
}

int main(void)
{
    test_coasting();
    test_slow_sums();
    test_closed_form_and_convergence();
    test_static_loads();
    test_lock();
    test_per_axle_pads();
    test_multirate_schedule();
    test_multirate_modes();
    test_multirate();
    test_stability_sweep();
    test_locked_polach(0);
    test_locked_polach(1);
    test_pad_keeps_sliding();
    test_fast_path();
    test_plain_path();
    test_fixed_point_floor();
    CHECK(test_mu_avail_turns(1) == 0.0);
    /* 3 steps (0.3 ms) of a locking wheel's load, speed and own friction: 1.5e-3 measured */
    CHECK(test_mu_avail_turns(0) < 3e-3);
    return check_report("test_plant");
}
