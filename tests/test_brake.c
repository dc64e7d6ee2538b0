/* Brake pneumatics: dead time, first-order lag, hold and vent; the seed's force formula. */
#include "model/brake.h"
#include "model/plant.h"
#include "tests/check.h"

int main(void)
{
    struct plant_params pp;
    plant_params_default(&pp);
    const struct brake_params *p = &pp.brake;
    const float dt = 1e-4f;
    struct brake_consts c;
    CHECK(brake_prepare(p, dt, &c) == 0);
    /* Seed formula at 400 kPa by hand: 0.35 (400e3 0.0314 - 1500 400/450) 3.0 0.9. */
    double f_ref = 0.35 * (400e3 * 0.0314 - 1500.0 * 400.0 / 450.0) * 3.0 * 0.9;
    CHECK_NEAR(c.force_per_pa * 400e3f, f_ref, f_ref * 1e-6);
    CHECK_NEAR(brake_pressure_for_force(p, &c, 6000.0f) * c.force_per_pa, 6000.0, 6000.0 * 1e-6);

    struct brake_state s;
    brake_reset(&s, 0.0f);
    enum valve_state v[BRAKE_MAX_CYL] = {VALVE_FILL, VALVE_FILL, VALVE_FILL, VALVE_FILL};
    const float pd = 400e3f;
    float p_at_dead = -1.0f, p_at_tau = -1.0f;
    uint64_t step = 0;
    for (; step < 20000; step++) {
        brake_step(&c, &s, 2, step, pd, v);
        if (step + 1 == 1500) p_at_dead = s.p_cyl[0];
        if (step + 1 == 7500) p_at_tau = s.p_cyl[0];
    }
    /* Nothing arrives before the 0.15 s dead time (exactly zero). */
    CHECK(p_at_dead == 0.0f);
    /* One time constant after the dead time: 1 - 1/e of the demand (exact discrete lag, the
     * step of arrival counts as the first: tolerance one step's worth, 0.02 %). */
    CHECK_NEAR(p_at_tau, pd * (1.0 - exp(-1.0)), pd * 2e-4);
    /* Hold freezes the pressure exactly; vent decays with tau_vent. */
    float held = s.p_cyl[0];
    v[0] = VALVE_HOLD;
    for (int i = 0; i < 5000; i++) brake_step(&c, &s, 2, step++, pd, v);
    CHECK(s.p_cyl[0] == held);
    v[0] = VALVE_VENT;
    for (int i = 0; i < 3000; i++) brake_step(&c, &s, 2, step++, pd, v);
    CHECK_NEAR(s.p_cyl[0], held * exp(-0.3 / 0.3), held * 1e-3);
    /* The other cylinder stayed in fill: on the lag curve 2.8 s after the demand (one step
     * of timing, 0.02 %, as above). */
    CHECK_NEAR(s.p_cyl[1], pd * (1.0 - exp(-(2.8 - 0.15) / 0.6)), pd * 2e-4);
    /* Non-physical parameters are refused. */
    struct brake_params bad = *p;
    bad.f_spring = 1e6f;
    CHECK(brake_prepare(&bad, dt, &c) == -1);
    return check_report("test_brake");
}
