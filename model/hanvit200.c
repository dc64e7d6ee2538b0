/* Default parameter set: a Hanvit-200-class (Korean tilting train, TTX) trailer car.
 *
 * The seed paper uses Hanvit-200 data from a KRRI report that is not published, so these are
 * representative values for a 200 km/h-class tilting trailer car with aluminium body, bolsterless
 * air-spring bogies and axle-mounted disk brakes. Each value says where it comes from; every one
 * is a registry parameter and can be overridden (`params` lists them with units and ranges). */
#include "model/plant.h"

void plant_params_default(struct plant_params *p)
{
    *p = (struct plant_params){0};
    p->dt = 1e-4f; /* 100 us: the design's default step (10 kHz on the MCU) */
    p->g = 9.81f;

    /* Masses: TTX trailer cars weigh about 38-40 t in service; split as carbody with
     * equipment and passengers 28 t, a tilting bogie frame with bolster-less tilt gear and
     * brake units 2.5 t, a wheelset with two disks 1.5 t (UIC-class solid wheelset 1.1 t plus
     * two 640 mm ventilated disks of ~0.2 t). */
    p->m_body = 28000.0f;
    p->i_body = 1.3e6f;   /* m L^2 / 12 for a 23.5 m body of 28 t: 1.29e6 kg m^2 */
    p->m_bogie = 2500.0f;
    p->i_bogie = 1800.0f; /* frame ~2.9 m long: m L^2 / 12 = 1750 kg m^2 */
    p->m_ws = 1500.0f;
    p->i_ws = 120.0f;     /* wheels 2 x 0.5 t at r 0.43 m (~2 x 40 kg m^2) + axle + 2 disks */

    /* Geometry: 17.5 m between bogie centres (23.5 m car), 2.5 m bogie wheelbase, 860 mm new
     * wheels; CG and suspension heights typical of a low-floor-height tilting car. */
    p->l1 = 8.75f;
    p->l2 = 1.25f;
    p->h_body = 1.50f;  /* tilting bodies have a low CG: 1.4-1.6 m above rail */
    p->h_bogie = 0.60f;
    p->h_as = 0.95f;    /* air spring mid height */
    p->h_yd = 0.85f;    /* yaw damper line of action */
    p->h_tl = 0.55f;    /* traction link (low, as on bolsterless bogies) */
    for (int i = 0; i < PLANT_AXLES; i++) {
        p->r_wheel[i] = 0.43f;
    }

    /* Suspension (per element, one side unless noted). Air spring: vertical 0.4 MN/m gives a
     * 1.2 Hz carbody bounce; shear 0.15 MN/m; orifice damping 20 kN s/m. Yaw damper 250 kN s/m
     * (typical high-speed value below blow-off). Traction link rubber bushes 5 MN/m. Primary:
     * axle-box guidance 10 MN/m longitudinal, coil springs 1 MN/m vertical (7 Hz bogie
     * bounce), 20 kN s/m dampers. */
    p->kx_as = 1.5e5f;
    p->cx_as = 1.0e3f;
    p->kz_as = 4.0e5f;
    p->cz_as = 2.0e4f;
    p->cx_yd = 2.5e5f;
    p->kx_tl = 5.0e6f;
    p->kx_ps = 1.0e7f;
    p->cx_ps = 2.0e4f;
    p->kz_ps = 1.0e6f;
    p->cz_ps = 2.0e4f;

    /* Contact: steel E = 210 GPa, nu = 0.3; Kalker's C11 for a circular patch (a/b = 1) at
     * nu = 0.3 is 4.3 (Kalker's table: 4.12 at nu = 0.25, 5.20 at 0.5). Creepage regularised
     * below 0.1 m/s (0.36 km/h). Polach factors default to the published dry set. */
    p->contact.model = CONTACT_KALKER;
    p->contact.e_young = 2.1e11f;
    p->contact.poisson = 0.3f;
    p->contact.c11 = 4.3f;
    p->contact.v_reg = 0.1f;
    contact_polach_dry(&p->contact);
    /* Own-contact recovery (model/adhesion.h): off; chosen values, not published ones. */
    p->contact.own = 0;
    p->contact.tau_own = 2e-8f; /* a locked wheel's W (~4e7 N/m^2 at mu 0.06): lambda 0.45 */
    p->contact.t_own = 1.0f;    /* W_f follows W within a few seconds of sliding */
    p->contact.r_own = 2.0f;    /* the recovered curve twice the degraded one */
    p->contact.mu_clean = 0.30f;

    /* Brake unit (seed's formula): 8" (0.2 m) brake cylinder, 31.4e-3 m^2; pad friction 0.35
     * (organic pads); return spring 1.5 kN at 4.5 bar max; caliper lever 3.0, efficiency 0.9.
     * This gives 10.6 kN per disk at the 4.0 bar emergency pressure, i.e. about 1.2 m/s^2 for
     * the car. Friction radius 0.25 m for a 640 mm disk, two disks per axle. Pneumatics from
     * the seed: 0.6 s lag, 0.15 s dead time; venting through the dump valve 0.3 s. */
    p->brake.mu_pad = 0.35f;
    p->brake.a_piston = 0.0314f;
    p->brake.f_spring = 1500.0f;
    p->brake.p_max = 4.5e5f;
    p->brake.lever = 3.0f;
    p->brake.eta = 0.9f;
    p->brake.r_disk = 0.25f;
    p->brake.n_disk = 2;
    p->brake.tau_fill = 0.6f;
    p->brake.t_dead = 0.15f;
    p->brake.tau_vent = 0.3f;
    p->brake.per_axle = 0;
    p->brake.spring_model = BRAKE_SPRING_SEED; /* the seed's formula; threshold on request */
    p->slow_div = 1; /* every connector group every step: the seed's figures as they are */
}
