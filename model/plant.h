/* The plant: one trailer car (carbody, two bogies, four wheelsets) on straight level track,
 * its suspensions, wheel/rail creep forces and brake pneumatics. Pure C, no I/O, no globals.
 *
 * Use:   plant_prepare(&params, &consts);            once per parameter set
 *        plant_reset(&consts, &state, v0, p_start);  start of a run
 *        plant_step(&consts, &state, &inputs);       every step h = params.dt
 * The equations, sign conventions and the integrator are documented in model/plant.c. */
#ifndef WSP_MODEL_PLANT_H
#define WSP_MODEL_PLANT_H

#include <stdint.h>

#include "model/brake.h"
#include "model/contact.h"

#define PLANT_AXLES 4
#define PLANT_BOGIES 2
#define PLANT_BODIES 7 /* carbody, 2 bogies, 4 wheelsets */

/* Fixed-point scales for quantities that accumulate over long runs. */
#define PLANT_ANGLE_ONE_REV ((int64_t)1 << 32) /* wheel angle unit: 2^-32 revolution */
#define PLANT_POS_ONE_M ((int64_t)1 << 32)     /* position unit: 2^-32 m */

struct plant_params {
    float dt; /* integration step, s */
    float g;  /* gravity, m/s^2 */

    /* Masses and pitch / spin inertias. */
    float m_body, i_body;   /* carbody: kg, kg m^2 (pitch) */
    float m_bogie, i_bogie; /* one bogie frame with its brake equipment: kg, kg m^2 (pitch) */
    float m_ws, i_ws;       /* one wheelset with its disks: kg, kg m^2 (spin) */

    /* Geometry: longitudinal half distances and heights above rail of each body's centre of
     * gravity and of each suspension element. */
    float l1;       /* half distance between bogie centres, m */
    float l2;       /* half wheelbase of a bogie, m */
    float h_body;   /* carbody CG height, m */
    float h_bogie;  /* bogie CG height, m */
    float h_as;     /* air spring (secondary) height, m */
    float h_yd;     /* yaw damper height, m */
    float h_tl;     /* traction link height, m */
    float r_wheel[PLANT_AXLES]; /* rolling radius of each wheelset, m */

    /* Suspension, per element (one side of the car unless noted). */
    float kx_as, cx_as, kz_as, cz_as; /* air spring: N/m, N s/m */
    float cx_yd;                      /* yaw damper, longitudinal: N s/m */
    float kx_tl;                      /* traction link, one per bogie: N/m */
    float kx_ps, cx_ps, kz_ps, cz_ps; /* primary suspension per axle box: N/m, N s/m */

    struct contact_params contact;
    struct brake_params brake;

    /* Multi-rate step: each suspension connector group's forces are refreshed every
     * slow_div steps, in turn (PLANT_SLOW_DIV_MAX at most), and held between (model/README.md);
     * 1 = every group every step. */
    int32_t slow_div;
};

#define PLANT_SLOW_DIV_MAX 4

#define PLANT_CONNS 6 /* connector groups: 2 secondary suspensions, 4 primary */

/* A connector group: the suspension elements between two bodies (model/plant.c). */
struct plant_conn {
    float k0, ka, kb, kaa, kab, kbb;  /* longitudinal stiffness: sum and moments over heights */
    float c0, ca, cb, caa, cab, cbb;  /* longitudinal damping, likewise */
    float kz, cz, ax_a;               /* vertical element, at ax_a on body a (b: its centre) */
};

/* The forces of one connector group: fx, fz on body a (body b gets the opposite) and the
 * pitch moments ma on a and mb on b. */
struct plant_conn_force {
    float fx, fz, ma, mb;
};

/* The connector forces on one body (x, z and the pitch moment) as the step's increments of
 * its velocities: each times h over its mass or pitch inertia. */
struct plant_body_dv {
    float dv, dvz, dom;
};

/* Constants derived once from the parameters: a plant_step never recomputes them. */
struct plant_consts {
    struct plant_params p;
    int n_cyl;                    /* brake cylinders: 2 (per bogie) or 4 (per axle) */
    int cyl_of_axle[PLANT_AXLES]; /* the cylinder that brakes each axle */
    float n_static[PLANT_AXLES];  /* static load per wheel, N */
    float kalker_k[PLANT_AXLES];  /* Kalker coefficient per N^(2/3), per wheelset */
    float mass_total;             /* all bodies, kg */
    struct plant_conn conn[PLANT_CONNS];
    float h_m_body, h_i_body, h_m_bogie, h_i_bogie; /* step over mass / inertia */
    float cal_arm;                /* l2 - r_disk: caliper's distance from the bogie centre, m */
    float w_same, w_cross;        /* frame part of the pad solve's matrix, same / other axle */
    /* Products the wheelset step uses, each the same float operation done once: */
    float m_i_ws;                 /* m_ws i_ws */
    float h_i_cal_arm;            /* h_i_bogie cal_arm */
    float h_r[PLANT_AXLES];       /* h r_i */
    float m_r[PLANT_AXLES];       /* m_ws r_i */
    float h_r_disk;               /* h r_disk */
    float n_disk_f;               /* n_disk as a float */
    float angle_per_rad;          /* wheel angle units per radian turned */
    float pos_per_m;              /* position units per metre */
    struct brake_consts brake;
    float inv_mass_total;         /* 1 / mass_total: the car's deceleration (brake.ideal) */
    int extra;                    /* own contact, ideal brake or Polach's law: off the plain
                                     path of the Kalker law */
    int fast;                     /* the programme's path, plant_step's specialised copy:
                                     Polach's law, the own contact, no ideal brake, a
                                     cylinder per bogie, slow_div 4 */
    int plain;                    /* the seed's path, plant_step's second specialised copy:
                                     the Kalker law without extra, a cylinder per bogie,
                                     slow_div 1 */
    float own_area_k;             /* G C11 / pi: 1 / A = own_area_k / f (Hertz area from f) */
    float own_k4;                 /* 1 - (1 - h / t_own)^4: W_f's lag over the 4 steps
                                     between one wheel's updates */
    struct contact_polach_k polach; /* Polach's law's constants (contact_polach_fold) */
    uint8_t slow_due[PLANT_SLOW_DIV_MAX]; /* per phase of the multi-rate cycle: bit g set when
                                             connector group g (conn[g]) is refreshed */
    /* Last: the step's other constants stay within a load's immediate offset (1020 bytes on
     * the M4F's VLDR) of the struct's start. */
    struct contact_peak peak;     /* the contact law's peak (mu_avail), per parameter set */
};

/* Outputs of one step, per wheelset, for telemetry and logging. */
struct plant_axle_out {
    float creep;       /* creepage (V - r w) / V, regularised near standstill */
    float f_creep;     /* creep force per wheel, N, positive braking */
    float n_wheel;     /* wheel load per wheel, N */
    float v_wheel;     /* peripheral speed r w, m/s */
    float mu_own;      /* friction coefficient the contact law used: the rail's, mixed with the
                          recovered curve's by the own contact (adhesion.own) */
    float mu_avail;    /* available adhesion: the peak of the wheel's adhesion-creep curve as
                          it is this step (its friction, load, speed), the largest creep force
                          / N it could transmit (contact_mu_avail); off the Kalker law each
                          wheel's every 4th step, every step with brake.ideal (model/README.md) */
};

struct plant_state {
    uint64_t step;       /* steps since reset: the run clock is step * dt */
    int64_t x_pos;       /* carbody position since reset, PLANT_POS_ONE_M units */
    /* Body coordinates, deviations from the static equilibrium; longitudinal deviations of
     * bogies and wheelsets are relative to the carbody so they keep full float precision. */
    float v_body, z_body, vz_body, th_body, om_body;
    float dx_bogie[PLANT_BOGIES], v_bogie[PLANT_BOGIES], z_bogie[PLANT_BOGIES];
    float vz_bogie[PLANT_BOGIES], th_bogie[PLANT_BOGIES], om_bogie[PLANT_BOGIES];
    float dx_ws[PLANT_AXLES], v_ws[PLANT_AXLES];
    float w_ws[PLANT_AXLES];       /* spin rate, rad/s, positive rolling forwards */
    int64_t angle[PLANT_AXLES];    /* spin angle, PLANT_ANGLE_ONE_REV units */
    /* Rounding residuals of the compensated sums of the large, slowly changing speeds. */
    float err_v_body, err_v_bogie[PLANT_BOGIES], err_v_ws[PLANT_AXLES], err_w_ws[PLANT_AXLES];
    float pad_fz[PLANT_AXLES];     /* vertical pad force on the disks in the last step, N */
    uint8_t stuck[PLANT_AXLES];    /* 1 while pads and disks stick (no sliding between them) */
    float angle_frac[PLANT_AXLES]; /* angle increments not yet in angle (units), in [0, 1) */
    float x_frac;                  /* likewise for x_pos */
    float n13[PLANT_AXLES];        /* cube root of the last wheel load (start for the next) */
    float w_own[PLANT_AXLES];      /* own contact: specific energy through its lag, N/m^2 */
    float lam_own[PLANT_AXLES];    /* own contact: weight of the degraded curve, 1 at reset */
    float own_mu_in[PLANT_AXLES];  /* own contact: the rail mu out[].mu_own was blended from */
    float own_mu_r[PLANT_AXLES];   /* own contact: the recovered curve's mu for own_mu_in */
    struct brake_state brake;
    struct plant_axle_out out[PLANT_AXLES];
    struct plant_conn_force conn_f[PLANT_CONNS]; /* connector forces, held between refreshes */
    uint32_t slow_phase;                         /* phase of the multi-rate cycle, < slow_div */
    /* Their sums per body as velocity increments, held with them (slow_div > 1): recomputed
     * when a group they add up is refreshed. */
    struct plant_body_dv dv_body, dv_bogie[PLANT_BOGIES];
};

struct plant_inputs {
    float mu[PLANT_AXLES];                 /* friction coefficient available at each wheelset */
    float p_demand;                        /* brake cylinder pressure demanded, Pa */
    enum valve_state valve[BRAKE_MAX_CYL]; /* dump valve state per cylinder */
};

/* Fill consts from params; returns 0, or ERR_INVALID if the parameters are not physical
 * (non-positive masses, steps, radii ...), leaving consts untouched. */
int plant_prepare(const struct plant_params *p, struct plant_consts *c);

/* Start of a run at speed v0 (m/s), all bodies in static equilibrium, wheels rolling,
 * brake cylinders at p_start (Pa) with no pending demand. */
void plant_reset(const struct plant_consts *c, struct plant_state *s, float v0, float p_start);

void plant_step(const struct plant_consts *c, struct plant_state *s, const struct plant_inputs *in);

/* The documented default parameter set: a Hanvit-200-class tilting trailer car
 * (model/hanvit200.c says where each value comes from). */
void plant_params_default(struct plant_params *p);

/* Derived readings. */
float plant_time_s(const struct plant_consts *c, const struct plant_state *s);
double plant_position_m(const struct plant_state *s);
int plant_cylinder_of_axle(const struct plant_consts *c, int axle);

/* The pad solve's test that a pad keeps sliding the way it slides (model/plant.c, pad_solve):
 * its sliding velocity g nonzero and the new one n nonzero on the same side,
 * g != 0 && (n > 0) == (g > 0) && n != 0 for every g and n (NaN too; tests/test_plant.c),
 * with one branch on g's side instead of both comparisons' values, and one comparison for
 * each of g and n on the other: g != 0 && !(g > 0) is !(g >= 0) (g < 0 or NaN), and
 * !(n > 0) && n != 0 is !(n >= 0). */
static inline int plant_pad_keeps_sliding(float g, float n)
{
    if (g > 0.0f) {
        return n > 0.0f;
    }
    return !(g >= 0.0f) && !(n >= 0.0f);
}

#endif
