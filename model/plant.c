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
 *   m_bogie x_j''     = sum Fx            m_bogie z_j''   = sum Fz + brake reactions
 *   I_bogie theta_j'' = sum M + moments of the brake reactions
 *   m_ws x_i''        = Fx_primary,i - 2 F_crp,i
 *   I_ws phi_i''      = 2 r_i F_crp,i - T_brk,i,      T_brk,i = n_disk r_disk F_brk,i
 *   N_i (per wheel)   = N_static + (Fz_primary on wheelset i + s_i n_disk F_brk,i) / 2
 *   with N_static = (m_body/4 + m_bogie/2 + m_ws) g / 2.
 * Brake vertical reaction: the calipers sit inboard of the axles at the height of the axle,
 * r_disk from it, so the friction force on a disk is vertical. On the leading wheelset of a
 * bogie (1, 3) the disk's rear edge rises as the wheel rolls forward, friction pushes it down
 * (s_i = +1) and adds to the wheel load; on the trailing wheelset (2, 4) the caliper is ahead
 * of the axle and the sign reverses (s_i = -1), as the seed says.
 * Simplification (as in the seed): the opposite force on the caliper is not applied to the
 * bogie frame. Applying it correctly needs the Coulomb brake solved on the sliding speed of
 * disk past pads, which couples each brake to its bogie's pitch and bounce: with the bogie
 * explicit, the holding torque chatters at standstill (period-3 oscillation found while
 * testing), and taking the friction direction from the spin alone lets the reaction pump
 * energy into the bogie (a sustained 0.025 m/s rocking limit cycle). The reaction pairs of a
 * bogie's two axles cancel in total, so the rail load sum stays the car's weight.
 * Under braking the rail forces act below every centre of gravity, so the car and bogies pitch
 * nose down and load moves to the leading wheelsets (tests/test_plant.c checks the sign).
 *
 * Integrator, per step h:
 *  1. pneumatics (model/brake.c) with this step's valve states;
 *  2. connector forces and wheel loads from the current positions and velocities;
 *  3. each wheelset's (x', phi') pair by a linearly implicit Euler step of its contact:
 *     the creep force is linearised in both unknowns, F(v+, w+) ~ F + F_v dv + F_w dw, so the
 *     contact's own time constant (2 f r^2 / (V I) reaches 1e5 1/s near standstill) never
 *     limits h; the friction brake is a Coulomb element solved exactly: if the wheel would
 *     cross w = 0 within the step the brake holds it there (stuck) provided the torque needed
 *     does not exceed its capacity, so the wheel stops and stays stopped without chatter or
 *     negative spin;
 *  4. semi-implicit (symplectic) Euler for the carbody and bogies: velocities from the forces,
 *     then positions from the new velocities (suspension modes are below 20 Hz, h <= 1 ms).
 * Positions and wheel angles accumulate in 64-bit fixed point (2^-32 m, 2^-32 rev). */
#include "model/plant.h"

#include "model/fmath.h"

enum { BODY_CAR = 0, BODY_BOGIE0 = 1, BODY_WS0 = 3 };

/* Forces of one connector group: fx, fz on body a (body b gets the opposite) and the pitch
 * moments ma on a and mb on b of its longitudinal elements. */
struct group_force {
    float fx, fz, ma, mb;
};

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
static struct group_force secondary(const struct plant_conn *g, const struct plant_state *s,
                                    int j)
{
    float d = 0.0f - s->dx_bogie[j], dv = s->v_body - s->v_bogie[j];
    float tha = s->th_body, oma = s->om_body, thb = s->th_bogie[j], omb = s->om_bogie[j];
    struct group_force r;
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
static struct group_force primary(const struct plant_conn *g, const struct plant_state *s,
                                  int i)
{
    int j = i / 2;
    float d = s->dx_bogie[j] - s->dx_ws[i], dv = s->v_bogie[j] - s->v_ws[i];
    float tha = s->th_bogie[j], oma = s->om_bogie[j];
    struct group_force r;
    r.fx = -(g->k0 * d + g->ka * tha) - (g->c0 * dv + g->ca * oma);
    r.ma = -(g->ka * d + g->kaa * tha) - (g->ca * dv + g->caa * oma);
    r.mb = 0.0f;
    float dz = s->z_bogie[j] - g->ax_a * tha;
    float dvz = s->vz_bogie[j] - g->ax_a * oma;
    r.fz = -(g->kz * dz + g->cz * dvz);
    return r;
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

static int bogie_of_axle(int i) { return i / 2; }
/* +1 for the leading wheelset of a bogie (1, 3), -1 for the trailing one (2, 4). */
static float lead_sign(int i) { return (i % 2 == 0) ? 1.0f : -1.0f; }

int plant_cylinder_of_axle(const struct plant_consts *c, int axle)
{
    return c->p.brake.per_axle ? axle : bogie_of_axle(axle);
}

int plant_prepare(const struct plant_params *p, struct plant_consts *c)
{
    if (!(p->dt > 0.0f) || !(p->m_body > 0.0f) || !(p->m_bogie > 0.0f) || !(p->m_ws > 0.0f) ||
        !(p->i_body > 0.0f) || !(p->i_bogie > 0.0f) || !(p->i_ws > 0.0f) || !(p->g >= 0.0f) ||
        !(p->contact.v_reg > 0.0f) || !(p->contact.e_young > 0.0f)) {
        return -1;
    }
    for (int i = 0; i < PLANT_AXLES; i++) {
        if (!(p->r_wheel[i] > 0.0f)) {
            return -1;
        }
    }
    struct brake_consts bc;
    if (brake_prepare(&p->brake, p->dt, &bc) != 0) {
        return -1;
    }
    c->p = *p;
    c->brake = bc;
    c->n_cyl = p->brake.per_axle ? 4 : 2;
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
    c->inv_h = 1.0f / p->dt;
    c->inv_r_disk = 1.0f / p->brake.r_disk;
    c->disk_arm = (float)p->brake.n_disk * p->brake.r_disk;
    c->inv_disk_arm = p->brake.n_disk > 0 ? 1.0f / c->disk_arm : 0.0f;
    c->h_m_body = p->dt / p->m_body;
    c->h_i_body = p->dt / p->i_body;
    c->h_m_bogie = p->dt / p->m_bogie;
    c->h_i_bogie = p->dt / p->i_bogie;
    c->mass_total = p->m_body + 2.0f * p->m_bogie + 4.0f * p->m_ws;
    const float TWO_PI = 6.28318531f;
    c->angle_per_rad = (float)PLANT_ANGLE_ONE_REV / TWO_PI;
    c->pos_per_m = (float)PLANT_POS_ONE_M;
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
    }
    brake_reset(&s->brake, p_start);
}

/* Linearly implicit step of one wheelset's longitudinal and spin velocities.
 * Unknowns dv, dw; with F2 = both wheels' creep force and its partial derivatives Fv, Fw:
 *   (m + h Fv) dv + h Fw dw        = h (Fext - F2)
 *   -h r Fv dv + (I - h r Fw) dw   = h (r F2 - T)
 * Fv >= 0 and Fw <= 0 make the determinant m I + h (I Fv - m r Fw) strictly positive. */
struct ws_solve {
    float dv, dw, torque;
    int stuck;
};

/* Stuck candidate: w+ = 0; dv and the brake torque that holds the wheel there. */
static struct ws_solve stuck_candidate(float inertia, float r, float h, float inv_h, float b1,
                                       float a11, float f2, float fv, float fw, float w)
{
    float dw_s = -w;
    float dv_s = (b1 - h * fw * dw_s) / a11;
    float t_req = r * (f2 + fv * dv_s + fw * dw_s) - inertia * dw_s * inv_h;
    const struct ws_solve st = {dv_s, dw_s, t_req, 1};
    return st;
}

static struct ws_solve solve_wheelset(float m, float inertia, float r, float h, float inv_h,
                                      float fext, float f2, float fv, float fw, float w,
                                      float t_max, int was_stuck)
{
    float b1 = h * (fext - f2);
    float a11 = m + h * fv;
    float inv_det = 1.0f / (m * inertia + h * (inertia * fv - m * r * fw));
    struct ws_solve stuck = {0.0f, 0.0f, 0.0f, 0};

    /* Slip: the brake torque has its full value against the direction of rotation. The
     * result w+ is linear and decreasing in the torque, with w+(t_req) = 0, so the direction
     * of the slip is unambiguous. The stuck candidate is only needed when the wheel is held
     * or would cross zero in this step. */
    float sigma;
    if (was_stuck || w == 0.0f) {
        stuck = stuck_candidate(inertia, r, h, inv_h, b1, a11, f2, fv, fw, w);
        if (fm_absf(stuck.torque) <= t_max) {
            return stuck;
        }
        sigma = stuck.torque > 0.0f ? 1.0f : -1.0f; /* the brake slips in the direction pushed */
    } else {
        sigma = w > 0.0f ? 1.0f : -1.0f;
    }
    float t = sigma * t_max;
    float b2 = h * (r * f2 - t);
    float dv = (b1 * (inertia - h * r * fw) - h * fw * b2) * inv_det;
    float dw = (a11 * b2 + h * r * fv * b1) * inv_det;
    if ((w + dw) * sigma < 0.0f) {
        if (!stuck.stuck) {
            stuck = stuck_candidate(inertia, r, h, inv_h, b1, a11, f2, fv, fw, w);
        }
        if (fm_absf(stuck.torque) <= t_max) {
            /* The wheel would reverse within the step: Coulomb friction stops it at zero. */
            return stuck;
        }
        /* Pushed through zero harder than the brake holds: it slips the other way, with the
         * friction torque opposing the new direction (never helping the motion). */
        t = -t;
        b2 = h * (r * f2 - t);
        dv = (b1 * (inertia - h * r * fw) - h * fw * b2) * inv_det;
        dw = (a11 * b2 + h * r * fv * b1) * inv_det;
    }
    const struct ws_solve slip = {dv, dw, t, 0};
    return slip;
}

void plant_step(const struct plant_consts *restrict c, struct plant_state *restrict s,
                const struct plant_inputs *restrict in)
{
    const struct plant_params *p = &c->p;
    const float h = p->dt;

    /* 1. Pneumatics. */
    brake_step(&c->brake, &s->brake, c->n_cyl, s->step, in->p_demand, in->valve);

    /* 2. Connector forces, summed per body (x forward, z down, pitch moment). */
    struct group_force sec[PLANT_BOGIES], pri[PLANT_AXLES];
    for (int j = 0; j < PLANT_BOGIES; j++) {
        sec[j] = secondary(&c->conn[j], s, j);
    }
    for (int i = 0; i < PLANT_AXLES; i++) {
        pri[i] = primary(&c->conn[PLANT_BOGIES + i], s, i);
    }
    float fx_body = sec[0].fx + sec[1].fx, fz_body = sec[0].fz + sec[1].fz;
    float my_body = (sec[0].ma - c->conn[0].ax_a * sec[0].fz) +
                    (sec[1].ma - c->conn[1].ax_a * sec[1].fz);
    float fx_bogie[PLANT_BOGIES], fz_bogie[PLANT_BOGIES], my_bogie[PLANT_BOGIES];
    for (int j = 0; j < PLANT_BOGIES; j++) {
        const struct group_force *p0 = &pri[2 * j], *p1 = &pri[2 * j + 1];
        const struct plant_conn *g0 = &c->conn[PLANT_BOGIES + 2 * j], *g1 = g0 + 1;
        fx_bogie[j] = (p0->fx - sec[j].fx) + p1->fx;
        fz_bogie[j] = (p0->fz - sec[j].fz) + p1->fz;
        my_bogie[j] = (sec[j].mb + (p0->ma - g0->ax_a * p0->fz)) + (p1->ma - g1->ax_a * p1->fz);
    }

    /* Brake vertical reaction on the wheel load (seed), from the last step's transmitted
     * torque: the load it changes moves far slower than a step. */
    float fz_ws[PLANT_AXLES];
    for (int i = 0; i < PLANT_AXLES; i++) {
        fz_ws[i] = lead_sign(i) * s->brake_torque[i] * c->inv_r_disk - pri[i].fz;
    }

    /* 3. Wheelsets: contact and brake, implicit. Unrolled (GCC leaves this loop rolled at
     * -O3): each axle's offsets, bogie and sign are then constants, 18 instructions an axle
     * fewer on the M4F. */
#pragma GCC unroll 4
    for (int i = 0; i < PLANT_AXLES; i++) {
        const float r = p->r_wheel[i];
        float n = c->n_static[i] + 0.5f * fz_ws[i];
        if (n < 0.0f) {
            n = 0.0f;
        }
        float v = s->v_ws[i];
        float w = s->w_ws[i];
        float va = fm_absf(v);
        float d = va > p->contact.v_reg ? va : p->contact.v_reg;
        float inv_d = 1.0f / d;
        float slip = v - r * w;
        float creep = slip * inv_d;
        /* Kalker coefficient f = k N^(2/3); the cube root starts from last step's. */
        float n13 = fm_cbrtf_near(n, s->n13[i]);
        s->n13[i] = n13;
        struct contact_result cr =
            contact_force(&p->contact, c->kalker_k[i] * n13 * n13, creep, slip, n, in->mu[i]);
        /* d creep / dV: 1/D - slip sign(V)/D^2 above v_reg (= r w / V^2 for V > 0); 1/D below. */
        float ds_dv = va > p->contact.v_reg ? (inv_d - (v > 0.0f ? creep : -creep) * inv_d)
                                            : inv_d;
        float ds_dw = -r * inv_d;
        float f2 = 2.0f * cr.force;
        float fv = 2.0f * cr.dfds * ds_dv;
        float fw = 2.0f * cr.dfds * ds_dw;
        if (fv < 0.0f) {
            fv = 0.0f; /* only when the wheel spins faster than 2V: keep the solve damped */
        }
        int cyl = plant_cylinder_of_axle(c, i);
        float f_disk = s->brake.p_cyl[cyl] * c->brake.force_per_pa;
        float t_max = c->disk_arm * f_disk;
        struct ws_solve ws = solve_wheelset(p->m_ws, p->i_ws, r, h, c->inv_h, -pri[i].fx,
                                            f2, fv, fw, w, t_max, s->stuck[i]);
        add_compensated(&s->v_ws[i], &s->err_v_ws[i], ws.dv);
        if (ws.stuck) {
            s->w_ws[i] = 0.0f;
            s->err_w_ws[i] = 0.0f;
        } else {
            add_compensated(&s->w_ws[i], &s->err_w_ws[i], ws.dw);
        }
        s->stuck[i] = (uint8_t)ws.stuck;
        s->brake_torque[i] = ws.torque;
        /* The force actually transmitted over the step, from the linearised solution. */
        float f_step = 0.5f * (f2 + fv * ws.dv + fw * ws.dw);
        s->out[i].creep = creep;
        s->out[i].f_creep = f_step;
        s->out[i].n_wheel = n;
        s->out[i].brake_force = ws.torque * c->inv_disk_arm;
        s->out[i].v_wheel = r * s->w_ws[i];
        /* |w h| stays below half a revolution per step for any physical spin (1570 rad/s at
         * the largest step), so a 32-bit conversion (one instruction on the M4F, a library
         * call for 64 bits) is exact here. */
        s->angle[i] += (int32_t)(s->w_ws[i] * h * c->angle_per_rad);
    }

    /* 4. Carbody and bogies: symplectic Euler. */
    add_compensated(&s->v_body, &s->err_v_body, fx_body * c->h_m_body);
    s->vz_body += fz_body * c->h_m_body;
    s->om_body += my_body * c->h_i_body;
    s->z_body += h * s->vz_body;
    s->th_body += h * s->om_body;
    for (int j = 0; j < PLANT_BOGIES; j++) {
        add_compensated(&s->v_bogie[j], &s->err_v_bogie[j], fx_bogie[j] * c->h_m_bogie);
        s->vz_bogie[j] += fz_bogie[j] * c->h_m_bogie;
        s->om_bogie[j] += my_bogie[j] * c->h_i_bogie;
        s->z_bogie[j] += h * s->vz_bogie[j];
        s->th_bogie[j] += h * s->om_bogie[j];
    }
    for (int j = 0; j < PLANT_BOGIES; j++) {
        s->dx_bogie[j] += h * (s->v_bogie[j] - s->v_body);
    }
    for (int i = 0; i < PLANT_AXLES; i++) {
        s->dx_ws[i] += h * (s->v_ws[i] - s->v_body);
    }
    s->x_pos += (int32_t)(s->v_body * h * c->pos_per_m); /* < 0.5 m per step: fits */
    s->step++;
}

float plant_time_s(const struct plant_consts *c, const struct plant_state *s)
{
    return (float)s->step * c->p.dt;
}

double plant_position_m(const struct plant_state *s)
{
    return (double)s->x_pos / (double)PLANT_POS_ONE_M;
}
