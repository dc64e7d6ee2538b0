/* Plant model: 2D trailer car, 17 degrees of freedom.
 *
 * Coordinates (seed): x forward, z down, pitch theta about the lateral axis with the
 * right-handed sign that follows from x forward and z down: theta > 0 is nose UP. A point at
 * (ax, az) from a body's centre of gravity (ax forward, az down) moves by
 *     dx = x + az * theta,   dz = z - ax * theta                                  (small angles)
 * and a force (Fx, Fz) applied there gives the pitch moment  M = az * Fx - ax * Fz.
 * Bodies: carbody (x, z, theta), front/rear bogie (x, z, theta each), wheelsets 1..4 (x and
 * spin phi), numbered from the front; 3 + 6 + 8 = 17 degrees of freedom. Wheelsets follow the
 * rail vertically (z = 0) and do not pitch.
 *
 * Forces. Every suspension element is one "connector" between an attachment point on body A
 * and one on body B, with longitudinal and vertical stiffness and damping acting on the
 * relative displacement d = p_A - p_B of the points: force on A = -(k d + c d'), on B the
 * opposite, each with its pitch moment from the formula above. So every sign follows from the
 * geometry instead of being expanded by hand (the seed's printed bogie pitch equation is
 * garbled; with connectors there is nothing to transcribe). The elements between the same two
 * bodies form one connector group whose sums of k and c and their moments over the elements'
 * heights are computed once (plant_prepare), so a step evaluates six groups, not thirteen
 * elements, with the same forces. Per bogie, both sides of the car
 * together (factor 2 as in the seed):
 *   air springs        2 kx_as, 2 cx_as, 2 kz_as, 2 cz_as  carbody (+-l1, h_as) - bogie (0, h_as)
 *   yaw dampers        2 cx_yd                             carbody (+-l1, h_yd) - bogie (0, h_yd)
 *   traction link      kx_tl                               carbody (+-l1, h_tl) - bogie (0, h_tl)
 * per wheelset i of its bogie:
 *   primary suspension 2 kx_ps, 2 cx_ps, 2 kz_ps, 2 cz_ps  bogie (+-l2, r_wheel) - axle centre
 * Heights are above rail; the offsets from each CG are az = h_cg - h_attach.
 * Coordinates are deviations from static equilibrium, where the vertical springs carry the
 * weights: gravity and the static preloads cancel and only the deviations appear below.
 *
 * Newton's equations (sum over the connectors touching each body, F = connector forces):
 *   m_body x_body''   = sum Fx            m_body z_body'' = sum Fz     I_body theta'' = sum M
 *   m_bogie x_j''     = sum Fx            m_bogie z_j''   = sum Fz - sum_i P_i
 *   I_bogie theta_j'' = sum M + sum_i s_i (l2 - r_disk) P_i
 *   m_ws x_i''        = Fx_primary,i - 2 F_crp,i
 *   I_ws phi_i''      = 2 r_i F_crp,i - s_i r_disk P_i
 *   N_i (per wheel)   = N_static + (Fz_primary on wheelset i + P_i) / 2
 *   with N_static = (m_body/4 + m_bogie/2 + m_ws) g / 2.
 * The brake: the calipers are mounted on the bogie frame inboard of the axles, at axle height,
 * r_disk from the axle: at x = s_i (l2 - r_disk) from the bogie centre, s_i = +1 for the
 * leading wheelset of a bogie (1, 3), -1 for the trailing one (2, 4). There the pad surface
 * moves with the frame and the disk surface with the spin, both vertically, so the friction
 * force is vertical: P_i (z down) on the disks of wheelset i (all n_disk together), -P_i on the
 * caliper (Newton's third law). The sliding velocity of disk past pads, z down,
 *   g_i = -s_i r_disk phi_i' - (z_j' - s_i (l2 - r_disk) theta_j'),
 * and Coulomb friction: |P_i| <= n_disk F_brk (the capacity at the cylinder pressure), P_i =
 * -n_disk F_brk sign(g_i) while sliding, any value inside while the pads stick (g_i = 0). The
 * three force terms above are P_i times the partial derivatives of g_i (-1 on z_j, +s_i (l2 -
 * r_disk) on theta_j, -s_i r_disk on phi_i), so the pair does no work while it sticks and only
 * dissipates while it slides. Rolling forwards on the leading wheelset the disk's rear edge
 * rises past the pads: P > 0, the wheel load grows and the frame is pushed up ahead of its
 * centre; on the trailing wheelset everything reverses. The pad forces inside a bogie add up
 * to a couple 2 n_disk F_brk (l2 - r_disk) on the frame (nose up) and to nothing vertical,
 * so the rail loads of a bogie are those of its moment balance with the brake internal:
 * per wheel, leading minus trailing = [sum over the bogie and its wheelsets of m a h
 * + 2 I_ws a / r + F_sec,x h_sec] / (2 l2) for deceleration a (tests/test_plant.c).
 * Under braking the rail forces act below every centre of gravity, so the carbody pitches nose
 * down and load moves to the front bogie and to the leading wheelset of each bogie; the bogie
 * frames pitch nose up, lifted at the leading calipers.
 *
 * Integrator, per step h:
 *  1. pneumatics (model/brake.c) with this step's valve states;
 *  2. connector forces and wheel loads from the current positions and velocities (with
 *     slow_div > 1 each connector group only every slow_div steps, in turn, its forces held
 *     in the state between: model/README.md, "Multi-rate step"; the pad
 *     forces in the loads from the last step: through the creep force a pad force's change
 *     feeds back at most mu r / r_disk of itself, a contraction for mu < r_disk / r (0.58);
 *     above it the default car's pads cannot hold a locked wheel anyway: 21 kN of 48 kN);
 *  3. per bogie, the frame's vertical and pitch velocities and its two wheelsets' (x', phi')
 *     in one linearly implicit Euler step: the creep force is linearised in both unknowns,
 *     F(v+, w+) ~ F + F_v dv + F_w dw, so the contact's own time constant (2 f r^2 / (V I)
 *     reaches 1e5 1/s near standstill) never limits h; the pads are solved exactly as Coulomb
 *     friction on the new velocities (g_i+ = 0 with |P_i| <= capacity, or P_i at the capacity
 *     against g_i+): a 2 x 2 box-constrained problem W P = -g0 (pad_solve). Sticking pads lock
 *     disk to frame, which then meets the wheel's stiff contact: implicit, it is stable at any
 *     step, and the car stops and stays stopped without chatter;
 *  4. semi-implicit (symplectic) Euler for the carbody, the bogies' longitudinal motion and
 *     all positions: velocities from the forces, then positions from the new velocities
 *     (suspension modes are below 20 Hz, h <= 1 ms).
 * Positions and wheel angles accumulate in 64-bit fixed point (2^-32 m, 2^-32 rev), each step's
 * fraction of a unit carried to the next. */
/* GCC's partial redundancy elimination keeps values live across the unrolled bogie loop of
 * plant_step, which then spill from the M4F's registers: without it the step takes 30 fewer
 * instructions (make bench-fw), with the same float operations. Before the includes, so the
 * inline functions of the headers are compiled alike and still inline. */
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC optimize("no-tree-pre")
#endif
#include "model/plant.h"

#include "model/fmath.h"

enum { BODY_CAR = 0, BODY_BOGIE0 = 1, BODY_WS0 = 3 };

/* plant_step's copies of its body (step_body): any parameter set, and two in which the tests
 * of a run-constant parameter set are constants (plant_prepare: c->fast, c->plain). */
enum { PLANT_PATH_GENERAL = 0, PLANT_PATH_FAST = 1, PLANT_PATH_PLAIN = 2 };


/* Add one longitudinal element (stiffness k, damping c) at heights az_a / az_b below the
 * CGs of bodies a and b to a connector group: the group keeps the sums and first and second
 * moments of k and c over az, which give the group's forces and moments exactly. */
static void group_add_x(struct plant_conn *g, float k, float cdamp, float az_a, float az_b)
{
    g->k0 += k;
    g->ka += k * az_a;
    g->kb += k * az_b;
    g->kaa += k * az_a * az_a;
    g->kab += k * az_a * az_b;
    g->kbb += k * az_b * az_b;
    g->c0 += cdamp;
    g->ca += cdamp * az_a;
    g->cb += cdamp * az_b;
    g->caa += cdamp * az_a * az_a;
    g->cab += cdamp * az_a * az_b;
    g->cbb += cdamp * az_b * az_b;
}

/* A secondary group, carbody (a) to bogie j (b). For its longitudinal elements i,
 *   dx_i = (x_a + az_a,i th_a) - (x_b + az_b,i th_b),  f_i = -(k_i dx_i + c_i dx_i')
 * summed: F_a = sum f_i, M_a = sum az_a,i f_i, M_b = -sum az_b,i f_i (M = az Fx - ax Fz); its
 * vertical element acts between (ax_a, .) on the carbody and the bogie's centre. Longitudinal
 * positions are relative to the carbody, whose own is therefore 0. */
static inline __attribute__((always_inline)) struct plant_conn_force
secondary(const struct plant_conn *g, const struct plant_state *s,
                                    int j)
{
    float d = 0.0f - s->dx_bogie[j], dv = s->v_body - s->v_bogie[j];
    float tha = s->th_body, oma = s->om_body, thb = s->th_bogie[j], omb = s->om_bogie[j];
    struct plant_conn_force r;
    r.fx = -(g->k0 * d + g->ka * tha - g->kb * thb) - (g->c0 * dv + g->ca * oma - g->cb * omb);
    r.ma = -(g->ka * d + g->kaa * tha - g->kab * thb) - (g->ca * dv + g->caa * oma - g->cab * omb);
    r.mb = (g->kb * d + g->kab * tha - g->kbb * thb) + (g->cb * dv + g->cab * oma - g->cbb * omb);
    float dz = (s->z_body - g->ax_a * tha) - s->z_bogie[j];
    float dvz = (s->vz_body - g->ax_a * oma) - s->vz_bogie[j];
    r.fz = -(g->kz * dz + g->cz * dvz);
    return r;
}

/* A primary group, bogie (a) to wheelset i (b): the same with b's pitch and height zero (a
 * wheelset follows the rail and does not pitch), so those terms are left out. */
static inline __attribute__((always_inline)) struct plant_conn_force
primary(const struct plant_conn *g, const struct plant_state *s,
                                  int i)
{
    int j = i / 2;
    float d = s->dx_bogie[j] - s->dx_ws[i], dv = s->v_bogie[j] - s->v_ws[i];
    float tha = s->th_bogie[j], oma = s->om_bogie[j];
    struct plant_conn_force r;
    r.fx = -(g->k0 * d + g->ka * tha) - (g->c0 * dv + g->ca * oma);
    r.ma = -(g->ka * d + g->kaa * tha) - (g->ca * dv + g->caa * oma);
    r.mb = 0.0f;
    float dz = s->z_bogie[j] - g->ax_a * tha;
    float dvz = s->vz_bogie[j] - g->ax_a * oma;
    r.fz = -(g->kz * dz + g->cz * dvz);
    return r;
}

/* A primary's forces into its held slot: mb, always 0, stays as plant_reset left it. */
static inline void primary_set(struct plant_conn_force *dst, struct plant_conn_force f)
{
    dst->fx = f.fx;
    dst->fz = f.fz;
    dst->ma = f.ma;
}

/* x += dx with the rounding error carried in *err (Kahan): speeds of 100 m/s change by
 * 1e-5 m/s per 10 us step, below a float ulp, so plain float sums drift by per cent. */
static void add_compensated(float *x, float *err, float dx)
{
    float y = dx - *err;
    float t = *x + y;
    *err = (t - *x) - y;
    *x = t;
}

/* A 64-bit fixed-point accumulator advanced by `turn` = the step's increment in its units
 * plus the carried fraction: the whole units (floor) added, the fraction carried in [0, 1).
 * |turn| < 2^31: a 32-bit conversion (one instruction on the M4F, a library call for 64
 * bits) is exact. The conversion truncates towards 0, which is the floor unless turn is
 * negative with a fraction: truncated to 0 or below (an integer test, the usual case of a
 * rolling car above it) and then the float comparison. */
static inline void advance_fixed(int64_t *acc, float *frac, float turn)
{
    int32_t units = (int32_t)turn;
    if (units <= 0 && (float)units > turn) {
        units--; /* floor */
    }
    *frac = turn - (float)units;
    *acc += units;
}

/* The recovered curve's friction for the rail's mu. */
static inline float own_mu_rec(const struct plant_consts *restrict c, float mu)
{
    const struct contact_params *cp = &c->p.contact;
    return fm_maxf(fm_minf(cp->r_own * mu, cp->mu_clean), mu);
}

static int bogie_of_axle(int i) { return i / 2; }
/* +1 for the leading wheelset of a bogie (1, 3), -1 for the trailing one (2, 4). */
static float lead_sign(int i) { return (i % 2 == 0) ? 1.0f : -1.0f; }

int plant_cylinder_of_axle(const struct plant_consts *c, int axle)
{
    return c->cyl_of_axle[axle];
}

int plant_prepare(const struct plant_params *p, struct plant_consts *c)
{
    if (!(p->dt > 0.0f) || !(p->m_body > 0.0f) || !(p->m_bogie > 0.0f) || !(p->m_ws > 0.0f) ||
        !(p->i_body > 0.0f) || !(p->i_bogie > 0.0f) || !(p->i_ws > 0.0f) || !(p->g >= 0.0f) ||
        !(p->contact.v_reg > 0.0f) || !(p->contact.e_young > 0.0f)) {
        return ERR_INVALID;
    }
    for (int i = 0; i < PLANT_AXLES; i++) {
        if (!(p->r_wheel[i] > 0.0f)) {
            return ERR_INVALID;
        }
    }
    if (p->slow_div < 1 || p->slow_div > PLANT_SLOW_DIV_MAX) {
        return ERR_INVALID;
    }
    struct brake_consts bc;
    if (brake_prepare(&p->brake, p->dt, &bc) != 0) {
        return ERR_INVALID;
    }
    c->p = *p;
    c->brake = bc;
    c->n_cyl = p->brake.per_axle ? 4 : 2;
    for (int i = 0; i < PLANT_AXLES; i++) {
        c->cyl_of_axle[i] = p->brake.per_axle ? i : bogie_of_axle(i);
    }
    for (int i = 0; i < PLANT_AXLES; i++) {
        c->n_static[i] = (p->m_body / 4.0f + p->m_bogie / 2.0f + p->m_ws) * p->g / 2.0f;
    }
    for (int i = 0; i < PLANT_AXLES; i++) {
        c->kalker_k[i] = contact_kalker_factor(&p->contact, p->r_wheel[i]);
    }
    /* Connector groups: per bogie the secondary suspension (air springs, yaw dampers,
     * traction link, both sides), per wheelset its primary suspension. */
    for (int j = 0; j < PLANT_BOGIES; j++) {
        struct plant_conn *g = &c->conn[j];
        *g = (struct plant_conn){0};
        group_add_x(g, 2.0f * p->kx_as, 2.0f * p->cx_as, p->h_body - p->h_as, p->h_bogie - p->h_as);
        group_add_x(g, 0.0f, 2.0f * p->cx_yd, p->h_body - p->h_yd, p->h_bogie - p->h_yd);
        group_add_x(g, p->kx_tl, 0.0f, p->h_body - p->h_tl, p->h_bogie - p->h_tl);
        g->kz = 2.0f * p->kz_as;
        g->cz = 2.0f * p->cz_as;
        g->ax_a = (j == 0 ? 1.0f : -1.0f) * p->l1;
    }
    for (int i = 0; i < PLANT_AXLES; i++) {
        struct plant_conn *g = &c->conn[PLANT_BOGIES + i];
        *g = (struct plant_conn){0};
        group_add_x(g, 2.0f * p->kx_ps, 2.0f * p->cx_ps, p->h_bogie - p->r_wheel[i], 0.0f);
        g->kz = 2.0f * p->kz_ps;
        g->cz = 2.0f * p->cz_ps;
        g->ax_a = lead_sign(i) * p->l2;
    }
    c->m_i_ws = p->m_ws * p->i_ws;
    for (int i = 0; i < PLANT_AXLES; i++) {
        c->h_r[i] = p->dt * p->r_wheel[i];
        c->m_r[i] = p->m_ws * p->r_wheel[i];
    }
    c->h_r_disk = p->dt * p->brake.r_disk;
    c->n_disk_f = (float)p->brake.n_disk;
    c->cal_arm = p->l2 - p->brake.r_disk;
    /* d g_i+ / d P_k through the frame: h/m_bogie + s_i s_k h (l2 - r_disk)^2 / I_bogie */
    c->w_same = p->dt / p->m_bogie + p->dt * c->cal_arm * c->cal_arm / p->i_bogie;
    c->w_cross = p->dt / p->m_bogie - p->dt * c->cal_arm * c->cal_arm / p->i_bogie;
    c->h_m_body = p->dt / p->m_body;
    c->h_i_body = p->dt / p->i_body;
    c->h_m_bogie = p->dt / p->m_bogie;
    c->h_i_bogie = p->dt / p->i_bogie;
    c->h_i_cal_arm = c->h_i_bogie * c->cal_arm;
    c->mass_total = p->m_body + 2.0f * p->m_bogie + 4.0f * p->m_ws;
    const float TWO_PI = 6.28318531f;
    c->angle_per_rad = (float)PLANT_ANGLE_ONE_REV / TWO_PI;
    c->pos_per_m = (float)PLANT_POS_ONE_M;
    c->inv_mass_total = 1.0f / c->mass_total;
    c->extra = p->contact.own || p->brake.ideal || p->contact.model != CONTACT_KALKER;
    c->fast = p->contact.own && !p->brake.ideal && p->contact.model != CONTACT_KALKER &&
              !p->brake.per_axle && p->slow_div == PLANT_SLOW_DIV_MAX;
    c->plain = !c->extra && !p->brake.per_axle && p->slow_div == 1;
    {
        const float PI = 3.14159265f;
        float g_shear = p->contact.e_young / (2.0f * (1.0f + p->contact.poisson));
        c->own_area_k = g_shear * p->contact.c11 / PI;
        float k = p->contact.t_own > 0.0f ? p->dt / p->contact.t_own : 1.0f;
        k = k < 1.0f ? k : 1.0f;
        float q = (1.0f - k) * (1.0f - k);
        c->own_k4 = 1.0f - q * q;
    }
    c->polach = contact_polach_fold(&p->contact);
    /* The multi-rate cycle: groups 0, 1 the secondaries (about twice a primary's cost), 2..5
     * the primaries; each phase refreshes about the same share. */
    static const uint8_t due[PLANT_SLOW_DIV_MAX][PLANT_SLOW_DIV_MAX] = {
        {0x3F, 0, 0, 0},          /* 1: all */
        {0x0D, 0x32, 0, 0},       /* 2: sec 1 + pri 1, 2 | sec 2 + pri 3, 4 */
        {0x05, 0x12, 0x28, 0},    /* 3: sec 1 + pri 1 | sec 2 + pri 3 | pri 2, 4 */
        {0x01, 0x02, 0x0C, 0x30}, /* 4: sec 1 | sec 2 | pri 1, 2 | pri 3, 4 */
    };
    for (int k = 0; k < PLANT_SLOW_DIV_MAX; k++) {
        c->slow_due[k] = due[p->slow_div - 1][k];
    }
    contact_peak_prepare(&p->contact, &c->peak);
    return 0;
}

void plant_reset(const struct plant_consts *c, struct plant_state *s, float v0, float p_start)
{
    *s = (struct plant_state){0};
    s->v_body = v0;
    for (int j = 0; j < PLANT_BOGIES; j++) {
        s->v_bogie[j] = v0;
    }
    for (int i = 0; i < PLANT_AXLES; i++) {
        s->v_ws[i] = v0;
        s->w_ws[i] = v0 / c->p.r_wheel[i];
        s->out[i].n_wheel = c->n_static[i];
        s->out[i].v_wheel = v0;
        s->lam_own[i] = 1.0f;
        s->own_mu_in[i] = -1.0f; /* no rail mu is negative: the first step blends */
        s->own_mu_r[i] = own_mu_rec(c, s->own_mu_in[i]);
    }
    brake_reset(&s->brake, p_start, c->p.brake.p_charge);
}

/* One wheelset's linearly implicit step without the pads. Unknowns dv, dw; with F2 = both
 * wheels' creep force and its partial derivatives Fv, Fw:
 *   (m + h Fv) dv + h Fw dw        = h (Fext - F2)
 *   -h r Fv dv + (I - h r Fw) dw   = h (r F2 - s r_disk P)
 * Fv >= 0 and Fw <= 0 make the determinant m I + h (I Fv - m r Fw) strictly positive. The
 * solution is (dv0, dw0) + P (dv_p, dw_p). */
struct ws_lin {
    float dv0, dw0, dv_p, dw_p;
    float f2, fv, fw; /* for the transmitted force */
    float g0, w_pad;  /* pads' sliding speed after the pad-free step; d g / d P via the wheel */
    float cap;        /* the pads' friction capacity, N */
};

/* Pads of one bogie: minimise P W P / 2 + g0 P over |P_i| <= cap_i (W symmetric positive
 * definite), whose optimality conditions are exactly Coulomb's: g+ = g0 + W P, and for each
 * pad g_i+ = 0 inside the box or P_i at the bound opposite to g_i+. Exact in a few cases. */
struct pad_result {
    float p[2];
    int stuck[2];
};

static float pad_objective(float w00, float w01, float w11, float g0, float g1, float p0,
                           float p1)
{
    return 0.5f * (w00 * p0 * p0 + 2.0f * w01 * p0 * p1 + w11 * p1 * p1) + g0 * p0 + g1 * p1;
}

/* pad_solve's cases beyond both sliding on: both sticking, or one at its bound (not
 * inlined: rare, and the common case stays short). */
__attribute__((noinline)) static struct pad_result
pad_solve_general(float w00, float w01, float w11, float g0, float g1, float cap0, float cap1)
{
    struct pad_result r = {{0.0f, 0.0f}, {0, 0}};
    /* Both sticking: W P = -g0 inside the box. */
    float inv_det = 1.0f / (w00 * w11 - w01 * w01);
    float p0 = (w01 * g1 - w11 * g0) * inv_det;
    float p1 = (w01 * g0 - w00 * g1) * inv_det;
    if (fm_absf(p0) <= cap0 && fm_absf(p1) <= cap1) {
        r.p[0] = p0;
        r.p[1] = p1;
        r.stuck[0] = r.stuck[1] = 1;
        return r;
    }
    /* Otherwise the optimum lies on the box's boundary: the best of its four edges, each
     * one pad at a bound and the other at its optimum clamped to its box. */
    float best = 0.0f;
    int found = 0;
    for (int e = 0; e < 4; e++) {
        float sign = (e & 1) ? -1.0f : 1.0f;
        float q0, q1;
        if (e < 2) {
            q0 = sign * cap0;
            q1 = fm_clampf(-(g1 + w01 * q0) / w11, -cap1, cap1);
        } else {
            q1 = sign * cap1;
            q0 = fm_clampf(-(g0 + w01 * q1) / w00, -cap0, cap0);
        }
        float j = pad_objective(w00, w01, w11, g0, g1, q0, q1);
        if (!found || j < best) {
            best = j;
            found = 1;
            r.p[0] = q0;
            r.p[1] = q1;
        }
    }
    r.stuck[0] = fm_absf(r.p[0]) < cap0;
    r.stuck[1] = fm_absf(r.p[1]) < cap1;
    return r;
}

static inline struct pad_result pad_solve(float w00, float w01, float w11, float g0,
                                          float g1, float cap0, float cap1)
{
    struct pad_result r = {{0.0f, 0.0f}, {0, 0}};
    /* Both sliding the way they slide now (rolling wheels): valid if the new sliding
     * velocities keep their signs. */
    float p0 = g0 > 0.0f ? -cap0 : cap0, p1 = g1 > 0.0f ? -cap1 : cap1;
    float n0 = g0 + w00 * p0 + w01 * p1, n1 = g1 + w01 * p0 + w11 * p1;
    if ((cap0 == 0.0f || plant_pad_keeps_sliding(g0, n0)) &&
        (cap1 == 0.0f || plant_pad_keeps_sliding(g1, n1))) {
        r.p[0] = p0;
        r.p[1] = p1;
        return r;
    }
    return pad_solve_general(w00, w01, w11, g0, g1, cap0, cap1);
}

/* The friction the contact law is evaluated with: the rail's mu (own_mu_in[i]) blended with
 * the recovered curve's (own_mu_r[i]) by the wheel's lambda. */
static inline float own_mu(const struct plant_state *restrict s, int i)
{
    const float mu = s->own_mu_in[i], mu_r = s->own_mu_r[i];
    return mu_r + s->lam_own[i] * (mu - mu_r);
}

/* The wheel's own contact (adhesion.own): W = |F s| / A from the last step's force and
 * creepage (A = pi ab and f = G ab C11, f from the last step's load), through its lag, and
 * lambda = e^(-tau W_f), for one wheel per step (each every 4 steps: 0.4 ms at the default
 * step, against a lag of a second). Over those 4 steps the lag's Euler step h / t_own
 * compounds to own_k4 = 1 - (1 - h / t_own)^4: the same filter at 4 h for an input held over
 * the 4 steps (model/adhesion.h). Called before the bogie loop: one wheel a step; inline in
 * the fast path, out of line (own_update) in the general one, where it is off on the plain
 * path. */
static inline __attribute__((always_inline)) void
own_update_body(const struct plant_consts *restrict c, struct plant_state *restrict s, int i)
{
    const float f_lin = c->kalker_k[i] * s->n13[i] * s->n13[i];
    if (!(f_lin > 0.0f)) {
        return; /* before the first step, or a lifted wheel: nothing dissipated */
    }
    float w_spec = fm_absf(s->out[i].f_creep * s->out[i].creep) * c->own_area_k / f_lin;
    s->w_own[i] += (w_spec - s->w_own[i]) * c->own_k4;
    s->lam_own[i] = fm_expf_neg(-c->p.contact.tau_own * s->w_own[i]);
    s->out[i].mu_own = own_mu(s, i);
}

__attribute__((noinline)) static void own_update(const struct plant_consts *restrict c,
                                                 struct plant_state *restrict s, int i)
{
    own_update_body(c, s, i);
}

/* Wheelset i's contact linearised and its pad-free step, with the pads' coefficients: fext
 * the primary's longitudinal force on it, n its wheel load (>= 0 or NaN; loaded 1: n > 0),
 * vz its frame's vertical velocity after the frame's pad-free step and cal_om its pitch
 * velocity's at the leading caliper (cal_arm om: the pads of both axles meet it), cap its
 * pads' capacity n_disk F_brk. */
static inline __attribute__((always_inline)) struct ws_lin
wheelset_lin_n(const struct plant_consts *restrict c, struct plant_state *restrict s, int i,
               float fext, float n, const int loaded, float mu, float vz, float cal_om, float cap,
               float a_car, uint32_t avail_mask, const int path)
{
    const int fast = path == PLANT_PATH_FAST, plain = path == PLANT_PATH_PLAIN;
    const struct plant_params *p = &c->p;
    const float h = p->dt;
    const float r = p->r_wheel[i];
    const float sgn = lead_sign(i);
    const float r_disk = p->brake.r_disk;
    float v = s->v_ws[i];
    float w = s->w_ws[i];
    float va = fm_absf(v);
    float slip = v - r * w;
    /* D = max(|V|, v_reg). d creep / dV: 1/D - slip sign(V)/D^2 above v_reg (= r w / V^2 for
     * V > 0), there sign(V)/D = 1/V and 1/D = |1/V| exactly; 1/D below. */
    float d, inv_d, creep, ds_dv;
    if (va > p->contact.v_reg) {
        const float inv_v = 1.0f / v;
        d = va;
        inv_d = fm_absf(inv_v);
        creep = slip * inv_d;
        ds_dv = inv_d - creep * inv_v;
    } else {
        d = p->contact.v_reg;
        inv_d = 1.0f / d;
        creep = slip * inv_d;
        ds_dv = inv_d;
    }
    /* Kalker coefficient f = k N^(2/3); the cube root starts from last step's. */
    float n13 = fm_cbrtf_near(n, s->n13[i]);
    s->n13[i] = n13;
    const float f_lin = c->kalker_k[i] * n13 * n13;
    /* The blend depends only on mu and lam_own[i]: recomputed when the rail's mu changes
     * (a cell entry) and by own_update when lam_own[i] does, kept in out[i].mu_own between. */
    if (fast || (!plain && c->extra && p->contact.own)) {
        if (mu != s->own_mu_in[i]) {
            s->own_mu_in[i] = mu;
            s->own_mu_r[i] = own_mu_rec(c, mu);
            s->out[i].mu_own = own_mu(s, i);
        }
        mu = s->out[i].mu_own;
    } else {
        s->out[i].mu_own = mu;
    }
    /* Polach's law on the folded constants, behind contact_force's guard written out here:
     * contact_force on them (its model test after the guard) costs 12 instructions a step
     * more on 02c (bench_fw, QEMU -icount) for the same bits. */
    struct contact_result cr;
    if (fast || (!plain && c->extra && p->contact.model != CONTACT_KALKER)) {
        if ((loaded || n > 0.0f) && mu > 0.0f) {
            cr = contact_force_polach_k(&c->polach, f_lin, creep, slip, n, mu);
        } else {
            cr = (struct contact_result){0.0f, 0.0f};
        }
    } else {
        cr = contact_force_kalker(f_lin, creep, n, mu); /* off extra: the Kalker law */
    }
    /* The Kalker law's peak is its saturation: no call on the plain path. Otherwise as
     * avail_mask (plant_step: bit i set when this wheel's mu_avail is updated) says: each
     * wheel each step for the ideal brake (its limit) and over the first 4 steps, else one
     * wheel a step, an output (CSV at log.rate, telemetry) at most 3 steps old. */
    if (plain || (!fast && !c->extra)) {
        s->out[i].mu_avail = n > 0.0f ? mu : 0.0f;
    } else if ((avail_mask >> i) & 1u) {
        if (!fast) {
            s->out[i].mu_avail = contact_mu_avail(&p->contact, &c->peak, f_lin, n, d, mu);
        } else { /* the fast path's law is Polach's */
            s->out[i].mu_avail = (loaded || n > 0.0f) && mu > 0.0f
                                     ? contact_mu_avail_polach(&c->peak, f_lin, n, d, mu)
                                     : 0.0f;
        }
    } /* else: as it was */
    float ds_dw = -r * inv_d;
    struct ws_lin l;
    l.f2 = 2.0f * cr.force;
    l.fv = 2.0f * cr.dfds * ds_dv;
    l.fw = 2.0f * cr.dfds * ds_dw;
    if (l.fv < 0.0f) {
        l.fv = 0.0f; /* only while the wheel turns backwards (r w / V^2 < 0): keep it damped */
    }
    /* -h r fv is -(h r fv) and -h sgn r_disk is -+(h r_disk) exactly: the signs round alike */
    const float h_fw = h * l.fw;
    const float a11 = p->m_ws + h * l.fv;
    const float a21 = -(c->h_r[i] * l.fv);
    const float a22 = p->i_ws - c->h_r[i] * l.fw;
    const float inv_det = 1.0f / (c->m_i_ws + h * (p->i_ws * l.fv - c->m_r[i] * l.fw));
    const float b1 = h * (fext - l.f2);
    const float b2 = c->h_r[i] * l.f2;
    const float t_p = sgn > 0.0f ? -c->h_r_disk : c->h_r_disk; /* b2 per newton of pad force */
    l.dv0 = (a22 * b1 - h_fw * b2) * inv_det;
    l.dw0 = (a11 * b2 - a21 * b1) * inv_det;
    l.dv_p = -h_fw * t_p * inv_det;
    l.dw_p = a11 * t_p * inv_det;
    /* Sliding velocity of disk past pads after the pad-free step, and its sensitivity to
     * this pad's force through the wheel. */
    /* sgn cal_arm om: -(cal_arm om) exactly for the trailing axle */
    l.g0 = -sgn * r_disk * (w + l.dw0) - vz + (sgn > 0.0f ? cal_om : -cal_om);
    l.w_pad = -sgn * r_disk * l.dw_p;
    l.cap = cap;
    if (!fast && !plain && c->extra && p->brake.ideal) {
        /* The ideal controller: the pad force whose torque the peak's creep force balances
         * while the wheel decelerates with the car, I w' = I a / r = 2 r F - r_disk P. */
        float f_peak = (1.0f - BRAKE_IDEAL_MARGIN) * s->out[i].mu_avail * n;
        float p_peak = (2.0f * r * f_peak - p->i_ws * a_car / r) / r_disk;
        p_peak = p_peak > 0.0f ? p_peak : 0.0f;
        l.cap = l.cap < p_peak ? l.cap : p_peak;
    }
    s->out[i].creep = creep;
    s->out[i].n_wheel = n;
    return l;
}

/* The wheel load N = N_static + fz / 2 (fz the wheelset's vertical force: primary and last
 * step's pads), at least 0, and wheelset_lin_n on it; in the fast path in two copies, N > 0
 * (loaded 1: its contact guard reduced to mu > 0) and not. */
static inline __attribute__((always_inline)) struct ws_lin
wheelset_lin(const struct plant_consts *restrict c, struct plant_state *restrict s, int i,
             float fext, float fz, float mu, float vz, float cal_om, float cap, float a_car,
             uint32_t avail_mask, const int path)
{
    float n = c->n_static[i] + 0.5f * fz;
    if (path == PLANT_PATH_FAST && n > 0.0f) {
        return wheelset_lin_n(c, s, i, fext, n, 1, mu, vz, cal_om, cap, a_car, avail_mask, path);
    }
    if (n < 0.0f) {
        n = 0.0f;
    }
    return wheelset_lin_n(c, s, i, fext, n, 0, mu, vz, cal_om, cap, a_car, avail_mask, path);
}

/* The secondaries' forces on the carbody (both bogies' groups), as its velocity increments. */
static inline struct plant_body_dv body_sum(const struct plant_consts *restrict c,
                                            const struct plant_conn_force *sec)
{
    float fx = sec[0].fx + sec[1].fx;
    float fz = sec[0].fz + sec[1].fz;
    float my =
        (sec[0].ma - c->conn[0].ax_a * sec[0].fz) + (sec[1].ma - c->conn[1].ax_a * sec[1].fz);
    struct plant_body_dv d = {fx * c->h_m_body, fz * c->h_m_body, my * c->h_i_body};
    return d;
}

/* The forces on bogie j (its secondary's, opposite, and its two wheelsets' primaries), as its
 * velocity increments. */
static inline struct plant_body_dv bogie_sum(const struct plant_consts *restrict c,
                                             const struct plant_conn_force *sec,
                                             const struct plant_conn_force *pri, int j)
{
    const struct plant_conn_force *p0 = &pri[2 * j], *p1 = &pri[2 * j + 1];
    const struct plant_conn *g0 = &c->conn[PLANT_BOGIES + 2 * j], *g1 = g0 + 1;
    float fx = (p0->fx - sec->fx) + p1->fx;
    float fz = (p0->fz - sec->fz) + p1->fz;
    float my = (sec->mb + (p0->ma - g0->ax_a * p0->fz)) + (p1->ma - g1->ax_a * p1->fz);
    struct plant_body_dv d = {fx * c->h_m_bogie, fz * c->h_m_bogie, my * c->h_i_bogie};
    return d;
}

/* The step, for any parameter set (path PLANT_PATH_GENERAL) or for the one c->fast names
 * (PLANT_PATH_FAST: Polach's law, the own contact, no ideal brake, a cylinder per bogie,
 * slow_div 4: the programme's) or c->plain (PLANT_PATH_PLAIN: the Kalker law, no own contact,
 * no ideal brake, a cylinder per bogie, slow_div 1: the seed's), where those run-constant
 * tests are compiled out; the same float operations in the same order on every path
 * (tests/test_plant.c compares each copy's states with the general one's bit for bit). */
static inline __attribute__((always_inline)) void
step_body(const struct plant_consts *restrict c, struct plant_state *restrict s,
          const struct plant_inputs *restrict in, const int path)
{
    const int fast = path == PLANT_PATH_FAST, plain = path == PLANT_PATH_PLAIN;
    const struct plant_params *p = &c->p;
    const float h = p->dt;

    /* 1. Pneumatics (the fast path's two cylinders inline). */
    if (fast || plain) {
        brake_step_body(&c->brake, &s->brake, PLANT_BOGIES, s->step, in->p_demand, in->valve);
    } else {
        brake_step(&c->brake, &s->brake, c->n_cyl, s->step, in->p_demand, in->valve);
    }

    /* 2. Connector forces, summed per body (x forward, z down, pitch moment): the groups due
     * in this phase of the multi-rate cycle from the current positions and velocities, the
     * others as last refreshed (every group every step at slow_div 1). */
    const struct plant_body_dv *f_body, *f_bogie; /* the sums: this step's or the held ones */
    struct plant_body_dv f_now[1 + PLANT_BOGIES];
    const struct plant_conn_force *pri;
    struct plant_conn_force pri_now[PLANT_AXLES];
    if (plain || (!fast && p->slow_div == 1)) {
        struct plant_conn_force sec[PLANT_BOGIES];
#pragma GCC unroll 2
        for (int j = 0; j < PLANT_BOGIES; j++) {
            sec[j] = secondary(&c->conn[j], s, j);
        }
#pragma GCC unroll 4
        for (int i = 0; i < PLANT_AXLES; i++) {
            pri_now[i] = primary(&c->conn[PLANT_BOGIES + i], s, i);
        }
        pri = pri_now;
        f_now[0] = body_sum(c, sec);
#pragma GCC unroll 2
        for (int j = 0; j < PLANT_BOGIES; j++) {
            f_now[1 + j] = bogie_sum(c, &sec[j], pri_now, j);
        }
        f_body = &f_now[0];
        f_bogie = &f_now[1];
    } else if (fast) {
        /* slow_div 4: the groups of c->slow_due's row for 4 (plant_prepare), a phase a case,
         * and the sums they enter, as below; in the same case the own contact's update of the
         * step's wheel (below: step mod 4, which is the phase here, both 0 at plant_reset and
         * advanced by one a step), so one pair of tests picks both. */
        pri = &s->conn_f[PLANT_BOGIES];
        const uint32_t phase = (uint32_t)s->step & 3u; /* two tests a step, each phase alike */
        if (phase < 2u) {
            if (phase == 0u) {
                s->conn_f[0] = secondary(&c->conn[0], s, 0);
                s->dv_body = body_sum(c, s->conn_f);
                s->dv_bogie[0] = bogie_sum(c, &s->conn_f[0], pri, 0);
                s->slow_phase = 1u;
                own_update_body(c, s, 0);
            } else {
                s->conn_f[1] = secondary(&c->conn[1], s, 1);
                s->dv_body = body_sum(c, s->conn_f);
                s->dv_bogie[1] = bogie_sum(c, &s->conn_f[1], pri, 1);
                s->slow_phase = 2u;
                own_update_body(c, s, 1);
            }
        } else if (phase == 2u) {
            primary_set(&s->conn_f[PLANT_BOGIES + 0], primary(&c->conn[PLANT_BOGIES + 0], s, 0));
            primary_set(&s->conn_f[PLANT_BOGIES + 1], primary(&c->conn[PLANT_BOGIES + 1], s, 1));
            s->dv_bogie[0] = bogie_sum(c, &s->conn_f[0], pri, 0);
            s->slow_phase = 3u;
            own_update_body(c, s, 2);
        } else {
            primary_set(&s->conn_f[PLANT_BOGIES + 2], primary(&c->conn[PLANT_BOGIES + 2], s, 2));
            primary_set(&s->conn_f[PLANT_BOGIES + 3], primary(&c->conn[PLANT_BOGIES + 3], s, 3));
            s->dv_bogie[1] = bogie_sum(c, &s->conn_f[1], pri, 1);
            s->slow_phase = 0u;
            own_update_body(c, s, 3);
        }
        f_body = &s->dv_body;
        f_bogie = s->dv_bogie;
    } else {
        /* The groups due, and the sums they enter (secondary j: the carbody's and bogie j's;
         * a primary: its bogie's), from the held forces; the other sums as held. */
        const uint32_t due = c->slow_due[s->slow_phase];
        for (int j = 0; j < PLANT_BOGIES; j++) {
            if ((due >> j) & 1u) {
                s->conn_f[j] = secondary(&c->conn[j], s, j);
            }
        }
        for (int i = 0; i < PLANT_AXLES; i++) {
            if ((due >> (PLANT_BOGIES + i)) & 1u) {
                primary_set(&s->conn_f[PLANT_BOGIES + i],
                            primary(&c->conn[PLANT_BOGIES + i], s, i));
            }
        }
        pri = &s->conn_f[PLANT_BOGIES];
        if ((due & 3u) != 0u) {
            s->dv_body = body_sum(c, s->conn_f);
        }
        for (int j = 0; j < PLANT_BOGIES; j++) {
            if (((due >> j) & 1u) != 0u || ((due >> (PLANT_BOGIES + 2 * j)) & 3u) != 0u) {
                s->dv_bogie[j] = bogie_sum(c, &s->conn_f[j], pri, j);
            }
        }
        f_body = &s->dv_body;
        f_bogie = s->dv_bogie;
        s->slow_phase = s->slow_phase + 1u < (uint32_t)p->slow_div ? s->slow_phase + 1u : 0u;
    }

    /* The car's deceleration for the ideal brake: the rail's forces of the last step are the
     * only longitudinal forces on the car. */
    float a_car = 0.0f;
    if (!fast && !plain && c->extra && p->brake.ideal) {
        float f_sum = (s->out[0].f_creep + s->out[1].f_creep) +
                      (s->out[2].f_creep + s->out[3].f_creep);
        a_car = -2.0f * f_sum * c->inv_mass_total;
    }
    /* The wheel whose slow terms are updated this step: one a step in turn (its own contact
     * here, in the fast path in its phase's case above; its mu_avail in wheelset_lin),
     * mu_avail of all of them for the ideal brake and over the first 4 steps. */
    const uint32_t slow = (uint32_t)s->step & 3u;
    if (!fast && !plain && c->extra && p->contact.own) {
        own_update(c, s, (int)slow); /* the fast path's: in its phase's case, a copy a wheel */
    }
    const uint32_t avail_mask =
        fast ? (s->step < 4u ? 0xFu : 1u << slow)
             : plain ? 0u
             : ((c->extra && (p->brake.ideal || s->step < 4u)) ? 0xFu : 1u << slow);

    /* 3. Per bogie: both wheelsets' contact linearised, each solved for its pad force P,
     * then the pads together (the frame couples them), then frame and wheelsets. Unrolled
     * (GCC leaves these loops rolled at -O3): each axle's offsets, bogie and sign are then
     * constants on the M4F. */
#pragma GCC unroll 2
    for (int j = 0; j < PLANT_BOGIES; j++) {
        const float dvz0 = f_bogie[j].dvz;
        const float dom0 = f_bogie[j].dom;
        /* the frame's velocities after its pad-free step, which both wheelsets' pads meet */
        const float vz_free = s->vz_bogie[j] + dvz0, om_free = s->om_bogie[j] + dom0;
        const float cal_om = c->cal_arm * om_free;
        /* The pads' capacity, n_disk F_brk: once per cylinder (one per bogie unless per axle) */
        float cap[2];
        const int cyl0 = fast || plain ? j : plant_cylinder_of_axle(c, 2 * j);
        cap[0] = c->n_disk_f * brake_disk_force(&c->brake, s->brake.p_cyl[cyl0]);
        cap[1] = !fast && !plain && c->n_cyl == PLANT_AXLES
                     ? c->n_disk_f * brake_disk_force(
                                         &c->brake,
                                         s->brake.p_cyl[plant_cylinder_of_axle(c, 2 * j + 1)])
                     : cap[0];
        struct ws_lin ws[2];
#pragma GCC unroll 2
        for (int k = 0; k < 2; k++) {
            const int i = 2 * j + k;
            ws[k] = wheelset_lin(c, s, i, -pri[i].fx, s->pad_fz[i] - pri[i].fz, in->mu[i],
                                 vz_free, cal_om, cap[k], a_car, avail_mask, path);
        }
        struct pad_result pr = pad_solve(c->w_same + ws[0].w_pad, c->w_cross,
                                         c->w_same + ws[1].w_pad, ws[0].g0, ws[1].g0,
                                         ws[0].cap, ws[1].cap);
        s->vz_bogie[j] += dvz0 - c->h_m_bogie * (pr.p[0] + pr.p[1]);
        s->om_bogie[j] += dom0 + c->h_i_cal_arm * (pr.p[0] - pr.p[1]);
        /* 4. (symplectic Euler) for the frame's bounce and pitch, from their new velocities */
        s->z_bogie[j] += h * s->vz_bogie[j];
        s->th_bogie[j] += h * s->om_bogie[j];
#pragma GCC unroll 2
        for (int k = 0; k < 2; k++) {
            const int i = 2 * j + k;
            const float pad = pr.p[k];
            float dv = ws[k].dv0 + ws[k].dv_p * pad;
            float dw = ws[k].dw0 + ws[k].dw_p * pad;
            add_compensated(&s->v_ws[i], &s->err_v_ws[i], dv);
            add_compensated(&s->w_ws[i], &s->err_w_ws[i], dw);
            s->stuck[i] = (uint8_t)pr.stuck[k];
            s->pad_fz[i] = pad;
            /* The force actually transmitted over the step, from the linearised solution. */
            s->out[i].f_creep = 0.5f * (ws[k].f2 + ws[k].fv * dv + ws[k].fw * dw);
            s->out[i].v_wheel = p->r_wheel[i] * s->w_ws[i];
        }
    }

    /* 4. Carbody, the bogies' longitudinal motion and the wheelsets: symplectic Euler. */
    add_compensated(&s->v_body, &s->err_v_body, f_body->dv);
    s->vz_body += f_body->dvz;
    s->om_body += f_body->dom;
    s->z_body += h * s->vz_body;
    s->th_body += h * s->om_body;
    for (int j = 0; j < PLANT_BOGIES; j++) {
        add_compensated(&s->v_bogie[j], &s->err_v_bogie[j], f_bogie[j].dv);
    }
    for (int j = 0; j < PLANT_BOGIES; j++) {
        s->dx_bogie[j] += h * (s->v_bogie[j] - s->v_body);
    }
    for (int i = 0; i < PLANT_AXLES; i++) {
        s->dx_ws[i] += h * (s->v_ws[i] - s->v_body);
        /* |w h| stays below half a revolution per step for any physical spin (1570 rad/s at
         * the largest step) */
        advance_fixed(&s->angle[i], &s->angle_frac[i],
                      s->w_ws[i] * h * c->angle_per_rad + s->angle_frac[i]);
    }
    /* < 0.5 m per step */
    advance_fixed(&s->x_pos, &s->x_frac, s->v_body * h * c->pos_per_m + s->x_frac);
    s->step++;
}

void plant_step(const struct plant_consts *restrict c, struct plant_state *restrict s,
                const struct plant_inputs *restrict in)
{
    if (c->fast) {
        step_body(c, s, in, PLANT_PATH_FAST);
    } else if (c->plain) {
        step_body(c, s, in, PLANT_PATH_PLAIN);
    } else {
        step_body(c, s, in, PLANT_PATH_GENERAL);
    }
}

float plant_time_s(const struct plant_consts *c, const struct plant_state *s)
{
    return (float)s->step * c->p.dt;
}

double plant_position_m(const struct plant_state *s)
{
    return (double)s->x_pos / (double)PLANT_POS_ONE_M;
}
