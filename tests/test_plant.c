/* Plant model: physical facts of the whole car.
 *  - coasting with no brake keeps speed;
 *  - a constant disk force stops the car at the closed-form distance v0^2 / (2 a),
 *    a = total disk force * r_disk / r_wheel / (M + sum I / r^2);
 *  - the distance converges in step size (h vs h/10);
 *  - braking pitches the car nose down and loads the leading wheelsets, rail load = weight;
 *  - a wheelset with 5 % adhesion under emergency braking locks;
 *  - stability from 400 km/h to standstill, at low adhesion, h from 10 us to 1 ms, both
 *    contact laws: no NaN, no negative speed or spin, the car stops and stays stopped. */
#include "model/fmath.h"
#include "model/plant.h"
#include "tests/check.h"

static struct plant_consts c;
static struct plant_state s;

struct run_result {
    double distance;
    double time;
    int finite;
    double min_v, min_w; /* most negative train speed and spin seen */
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

/* Brake from v0 (m/s) with the given inputs until stopped (v < 1 mm/s) or t_max. */
static struct run_result brake_run(const struct plant_params *p, float v0, float p_start,
                                   const struct plant_inputs *in, double t_max)
{
    struct run_result r = {0, 0, 1, 0, 0, {0}, 0};
    CHECK(plant_prepare(p, &c) == 0);
    plant_reset(&c, &s, v0, p_start);
    uint64_t max_steps = (uint64_t)(t_max / p->dt);
    while (s.step < max_steps) {
        plant_step(&c, &s, in);
        if (s.v_body < r.min_v) r.min_v = s.v_body;
        for (int i = 0; i < PLANT_AXLES; i++) {
            if (s.w_ws[i] < r.min_w) r.min_w = s.w_ws[i];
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
    CHECK_NEAR(s.out[0].n_wheel, c.n_static[0], 1.0);
}

static void test_closed_form_and_convergence(void)
{
    const float v0 = 50.0f / 3.6f;
    const float f_disk = 6000.0f;
    double d[3];
    const float dts[3] = {1e-3f, 1e-4f, 1e-5f};
    for (int k = 0; k < 3; k++) {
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
    /* The closed form treats the car as rigid and rolling without creep; suspension
     * deflection (mm) and creepage (3e-4) change the distance by well under 0.1 %. */
    CHECK_NEAR(d[1], ref, ref * 1e-3);
    /* First-order integrator: h and h/10 agree to 0.01 % here (issue demands 0.5 %). */
    CHECK_NEAR(d[1], d[2], d[2] * 1e-4);
    CHECK_NEAR(d[0], d[2], d[2] * 1e-3);
}

static void test_load_transfer(void)
{
    struct plant_params p = base(1e-4f);
    struct brake_consts bc;
    brake_prepare(&p.brake, p.dt, &bc);
    float pc = brake_pressure_for_force(&p.brake, &bc, 8000.0f);
    struct plant_inputs in = inputs(0.3f, pc);
    CHECK(plant_prepare(&p, &c) == 0);
    plant_reset(&c, &s, 100.0f / 3.6f, pc);
    for (int k = 0; k < 50000; k++) plant_step(&c, &s, &in); /* 5 s: transients gone */
    float n1 = s.out[0].n_wheel, n2 = s.out[1].n_wheel, n3 = s.out[2].n_wheel, n4 = s.out[3].n_wheel;
    printf("braking 8 kN/disk: wheel loads %.0f %.0f %.0f %.0f N (static %.0f), body pitch %.2e rad\n",
           n1, n2, n3, n4, c.n_static[0], s.th_body);
    /* Signs: the leading wheelset of each bogie and the front bogie gain load. */
    CHECK(n1 > n2);
    CHECK(n3 > n4);
    CHECK(n1 + n2 > n3 + n4);
    CHECK(n1 > c.n_static[0] && n4 < c.n_static[3]);
    CHECK(s.th_body < 0.0f); /* nose down (theta > 0 is nose up) */
    /* Rail load sum is the weight (brake reactions cancel pairwise; 0.1 % for dynamics). */
    double w = 8.0 * c.n_static[0];
    CHECK_NEAR(2.0 * (n1 + n2 + n3 + n4), w, w * 1e-3);
    /* Whole-car moment balance: the braking force at rail level times the mean CG height
     * equals the front-to-rear bogie load shift times 2 l1 for a rigid car. The model drops
     * the caliper reaction on the bogie frame (model/plant.c says why), so the part of the
     * moment carried by the brake torques (rail force times wheel radius) does not reach the
     * bogie loads: the shift lies between the estimate with the CG heights measured from the
     * axle and the rigid-car one. */
    double f_rail = 0.0;
    for (int i = 0; i < 4; i++) f_rail += 2.0 * s.out[i].f_creep;
    double m = c.mass_total;
    double h_cg = (p.m_body * p.h_body + 2 * p.m_bogie * p.h_bogie + 4 * p.m_ws * p.r_wheel[0]) / m;
    double shift_rigid = f_rail * h_cg / (2.0 * p.l1);
    double shift_axle = f_rail * (h_cg - p.r_wheel[0]) / (2.0 * p.l1);
    double shift_model = (n1 + n2) - (n3 + n4); /* front bogie gain per wheel pair */
    printf("  bogie load shift %.0f N; estimates: from axle height %.0f N, rigid car %.0f N\n",
           shift_model, shift_axle, shift_rigid);
    CHECK(shift_model > 0.6 * shift_axle && shift_model < shift_rigid);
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
    const float dts[] = {1e-3f, 1e-4f, 1e-5f};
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
                    int ok = r.finite && r.stopped && r.min_w >= 0.0 && r.min_v > -1e-3;
                    if (!ok) {
                        printf("unstable: model %d v0 %.0f mu %.2f dt %g: finite %d stopped %d "
                               "t %.1f min v %.3g min w %.3g\n", model, speeds[a], mus[b],
                               dts[k], r.finite, r.stopped, r.time, r.min_v, r.min_w);
                    }
                    CHECK(ok);
                    /* Stays stopped: 2 s more with the brake applied, wheels held, the car
                     * settles (1 mm/s: the rocking of the body on its springs dies out). */
                    int held = 1;
                    uint64_t more = (uint64_t)(2.0 / p.dt);
                    for (uint64_t i = 0; i < more; i++) {
                        plant_step(&c, &s, &in);
                        for (int w = 0; w < PLANT_AXLES; w++) held &= s.w_ws[w] >= 0.0f;
                    }
                    for (int w = 0; w < PLANT_AXLES; w++) held &= s.w_ws[w] == 0.0f;
                    if (!held || !(fm_absf(s.v_body) < 1e-3f)) {
                        printf("not held: model %d v0 %.0f mu %.2f dt %g: v %.3g w %.3g %.3g\n",
                               model, speeds[a], mus[b], dts[k], s.v_body, s.w_ws[0], s.w_ws[1]);
                    }
                    CHECK(held && fm_absf(s.v_body) < 1e-3f && all_finite());
                }
            }
        }
    }
    printf("stability sweep: %d runs (both laws, 3-400 km/h, mu 0.3/0.05 with axle 1 at 5 %%, "
           "h 10 us-1 ms)\n", runs);
}

int main(void)
{
    test_coasting();
    test_closed_form_and_convergence();
    test_load_transfer();
    test_lock();
    test_stability_sweep();
    return check_report("test_plant");
}
