/* Creep force laws: Kalker saturation and slope, Polach's small-creep limit, peak and fall. */
#include "model/contact.h"
#include "model/fmath.h"
#include "tests/check.h"

int main(void)
{
    struct contact_params p = {CONTACT_KALKER, 2.1e11f, 0.3f, 4.3f, 0.1f, 1.0f, 0.4f, 0.4f, 0.6f};
    contact_polach_dry(&p);
    const float n = 48000.0f, mu = 0.3f;
    /* Kalker coefficient for this load: f = k N^(2/3) */
    float k = contact_kalker_factor(&p, 0.43f) * fm_cbrtf(n) * fm_cbrtf(n);
    /* Hertz by hand in double: ab = (1.5 (1 - nu^2) N r / E)^(2/3), f = G ab C11. */
    double ab = pow(1.5 * (1.0 - 0.09) * 48000.0 * 0.43 / 2.1e11, 2.0 / 3.0);
    double f_ref = 2.1e11 / 2.6 * ab * 4.3;
    struct contact_result r = contact_force(&p, k, 1e-5f, 0.0f, n, mu);
    /* Linear region: slope equals Kalker's f to float rounding of cbrt (1e-6 relative). */
    CHECK_NEAR(r.dfds, f_ref, f_ref * 1e-5);
    CHECK_NEAR(r.force, f_ref * 1e-5, f_ref * 1e-5 * 1e-5);
    /* Saturation: exactly mu N at large creepage, both signs, zero slope. */
    r = contact_force(&p, k, 0.2f, 1.0f, n, mu);
    CHECK(r.force == mu * n && r.dfds == 0.0f);
    r = contact_force(&p, k, -0.2f, -1.0f, n, mu);
    CHECK(r.force == -mu * n);
    /* No load or no friction: no force (wheel lift). */
    r = contact_force(&p, k, 0.01f, 0.1f, 0.0f, mu);
    CHECK(r.force == 0.0f);

    /* Polach, dry: small-creep slope is (kA + kS) / 2 of Kalker's (tolerance: float rounding). */
    p.model = CONTACT_POLACH;
    r = contact_force(&p, k, 1e-6f, 0.0f, n, mu);
    CHECK_NEAR(r.dfds, f_ref * (1.0 + 0.4) / 2.0, f_ref * 1e-4);
    /* Creep curve at 30 m/s has an interior maximum below mu N and falls beyond it. */
    float best = 0.0f, s_best = 0.0f, prev = 0.0f;
    int rises = 0;
    for (int i = 1; i <= 2000; i++) {
        float s = 0.0005f * (float)i;
        r = contact_force(&p, k, s, s * 30.0f, n, mu);
        if (r.force > best) { best = r.force; s_best = s; }
        if (i > 1 && r.force > prev) rises++;
        prev = r.force;
    }
    printf("polach dry at 30 m/s: peak %.0f N (%.3f mu N) at creepage %.4f, F(1.0) = %.0f N\n",
           (double)best, (double)(best / (mu * n)), (double)s_best, (double)prev);
    CHECK(best < mu * n);
    CHECK(s_best > 0.001f && s_best < 0.2f);
    CHECK(prev < 0.7f * best); /* falling friction: at full slide far below the peak */
    /* Friction at full slide tends to A mu0 (2 N mu / pi * (~0 + pi/2)): within 5 %. */
    r = contact_force(&p, k, 1.0f, 200.0f, n, mu);
    CHECK_NEAR(r.force, 0.4 * mu * n, 0.05 * 0.4 * mu * n);
    /* Odd in creepage. */
    struct contact_result rp = contact_force(&p, k, 0.01f, 0.3f, n, mu);
    struct contact_result rn = contact_force(&p, k, -0.01f, -0.3f, n, mu);
    CHECK(rp.force == -rn.force);
    /* Wet set: lower slope (kA + kS = 0.4 -> 0.2 of Kalker). */
    contact_polach_wet(&p);
    r = contact_force(&p, k, 1e-6f, 0.0f, n, mu);
    CHECK_NEAR(r.dfds, f_ref * 0.2, f_ref * 1e-4);
    return check_report("test_contact");
}
