/* Creep force laws: Kalker saturation and slope, Polach's small-creep limit, peak and fall;
 * the available adhesion (the curve's peak) against a search over the creepage. */
#include "model/contact.h"
#include "model/fmath.h"
#include "tests/check.h"

/* The largest |F| / N of contact_force over creepage 0..1 at creepage speed d (slip speed
 * s d): a log grid of 3000 points from 1e-6, then golden-section search around the best. */
static float peak_by_search(const struct contact_params *p, float f_lin, float n, float d, float mu)
{
    const double ratio = pow(1e6, 1.0 / 3000.0);
    double best_s = 1e-6, best = 0.0;
    for (double s = 1e-6; s <= 1.0; s *= ratio) {
        double f = contact_force(p, f_lin, (float)s, (float)(s * d), n, mu).force;
        if (f > best) { best = f; best_s = s; }
    }
    double lo = best_s / ratio, hi = best_s * ratio < 1.0 ? best_s * ratio : 1.0;
    for (int it = 0; it < 40; it++) {
        double a = lo + (hi - lo) * 0.382, b = lo + (hi - lo) * 0.618;
        double fa = contact_force(p, f_lin, (float)a, (float)(a * d), n, mu).force;
        double fb = contact_force(p, f_lin, (float)b, (float)(b * d), n, mu).force;
        if (fa < fb) lo = a; else hi = b;
        if (fa > best) best = fa;
        if (fb > best) best = fb;
    }
    return (float)(best / n);
}

/* contact_mu_avail against the search over loads, friction coefficients and speeds for a
 * parameter set; returns the largest relative error. */
static double mu_avail_error(struct contact_params *p, const char *name)
{
    static struct contact_peak t;
    contact_peak_prepare(p, &t);
    const float loads[] = {20000.0f, 48000.0f, 80000.0f};
    const float mus[] = {0.02f, 0.06f, 0.15f, 0.3f, 0.55f};
    const float speeds[] = {0.1f, 0.5f, 2.0f, 8.0f, 20.0f, 33.3f, 55.6f, 111.1f};
    double worst = 0.0;
    for (unsigned a = 0; a < sizeof loads / sizeof loads[0]; a++) {
        float n = loads[a];
        float f_lin = contact_kalker_factor(p, 0.43f) * fm_cbrtf(n) * fm_cbrtf(n);
        for (unsigned b = 0; b < sizeof mus / sizeof mus[0]; b++) {
            for (unsigned c = 0; c < sizeof speeds / sizeof speeds[0]; c++) {
                float ref = peak_by_search(p, f_lin, n, speeds[c], mus[b]);
                float got = contact_mu_avail(p, &t, f_lin, n, speeds[c], mus[b]);
                double e = fabs((double)got - (double)ref) / (double)ref;
                worst = e > worst ? e : worst;
            }
        }
    }
    printf("mu_avail %s: largest error against the search %.2e\n", name, worst);
    return worst;
}

/* contact_force_polach against Polach's law written out in double with libm's exp and atan,
 * over creepages of either sign (1e-6 .. 1), slip speeds 0 .. 100 m/s, loads and friction
 * coefficients: the largest force error over (2/pi) N mu (the law's scale) and the largest
 * error of the slope over f (kA + kS)/2 (its small-creep value). */
static void polach_vs_double(const struct contact_params *p, float f_lin, double *err_f,
                             double *err_d)
{
    const float loads[] = {20000.0f, 48000.0f, 80000.0f};
    const float mus[] = {0.02f, 0.06f, 0.3f, 0.55f};
    const float slips[] = {0.0f, 0.01f, 0.3f, 3.0f, 30.0f, 100.0f};
    const double PI = 4.0 * atan(1.0);
    *err_f = *err_d = 0.0;
    for (unsigned a = 0; a < sizeof loads / sizeof loads[0]; a++) {
        for (unsigned b = 0; b < sizeof mus / sizeof mus[0]; b++) {
            for (unsigned c = 0; c < sizeof slips / sizeof slips[0]; c++) {
                for (int i = 0; i <= 600; i++) {
                    const float s = (i % 2 ? -1.0f : 1.0f) * (float)pow(10.0, -6.0 + i / 100.0);
                    const float n = loads[a], mu = mus[b], w = slips[c];
                    const double mw = mu * ((1.0 - p->a_inf) * exp(-(double)p->b_decay * w) +
                                            p->a_inf);
                    const double eps = PI / 4.0 * f_lin * s / (n * mw);
                    const double ae = p->ka * eps, se = p->ks * eps;
                    const double f = 2.0 / PI * n * mw * (ae / (1.0 + ae * ae) + atan(se));
                    double d = 0.5 * f_lin * (p->ka * (1.0 - ae * ae) / ((1.0 + ae * ae) *
                               (1.0 + ae * ae)) + p->ks / (1.0 + se * se));
                    d = d > 0.0 ? d : 0.0;
                    struct contact_result r = contact_force_polach(p, f_lin, s, w, n, mu);
                    double ef = fabs(r.force - f) / (2.0 / PI * n * mu);
                    double ed = fabs(r.dfds - d) / (0.5 * f_lin * (p->ka + p->ks));
                    *err_f = ef > *err_f ? ef : *err_f;
                    *err_d = ed > *err_d ? ed : *err_d;
                }
            }
        }
    }
}

int main(void)
{
    struct contact_params p = {CONTACT_KALKER, 2.1e11f, 0.3f, 4.3f, 0.1f, 1.0f, 0.4f, 0.4f, 0.6f, 0, 0.0f, 1.0f, 1.0f, 0.3f};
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

    /* Polach's law in float against the same law in double, both sets: force within 1e-6 of
     * (2/pi) N mu (fm_expf_neg 2e-7 relative, fm_atanf_tab 2e-7 absolute, a few roundings),
     * slope within 1e-6 of its small-creep value. */
    for (int set = 0; set < 2; set++) {
        double ef, ed;
        if (set == 0) contact_polach_dry(&p); else contact_polach_wet(&p);
        polach_vs_double(&p, k, &ef, &ed);
        printf("polach %s against double: force %.2e of 2/pi N mu, slope %.2e of f (kA+kS)/2\n",
               set == 0 ? "dry" : "wet", ef, ed);
        CHECK(ef < 1e-6 && ed < 1e-6);
    }

    /* Available adhesion. Kalker: the saturation, mu; no load or friction: 0. */
    static struct contact_peak peak;
    p.model = CONTACT_KALKER;
    contact_peak_prepare(&p, &peak);
    CHECK(contact_mu_avail(&p, &peak, k, n, 30.0f, mu) == mu);
    CHECK(contact_mu_avail(&p, &peak, k, 0.0f, 30.0f, mu) == 0.0f);
    CHECK(contact_mu_avail(&p, &peak, k, n, 30.0f, 0.0f) == 0.0f);
    /* Polach, each set: the table's peak within 2e-3 of a search over the creepage at every
     * load, friction and speed of the grid (the table's linear interpolation over an eighth of
     * an octave of c; the search's own error is below 1e-6). */
    p.model = CONTACT_POLACH;
    contact_polach_dry(&p);
    CHECK(mu_avail_error(&p, "polach dry") < 2e-3);
    contact_polach_wet(&p);
    CHECK(mu_avail_error(&p, "polach wet") < 2e-3);
    /* No falling friction (B = 0) is c = inf: the table's last node, at any load and speed
     * (the curve's supremum over all creepages, not only up to 1). */
    p.b_decay = 0.0f;
    contact_peak_prepare(&p, &peak);
    CHECK(contact_mu_avail(&p, &peak, k, n, 30.0f, mu) == mu * peak.phi[CONTACT_PEAK_N - 1]);
    CHECK(contact_mu_avail(&p, &peak, k, 20000.0f, 0.1f, mu) == mu * peak.phi[CONTACT_PEAK_N - 1]);
    CHECK(contact_mu_avail(&p, &peak, 0.0f, n, 30.0f, mu) == mu * peak.phi[CONTACT_PEAK_N - 1]);
    CHECK(peak.phi[CONTACT_PEAK_N - 1] > 0.99f && peak.phi[CONTACT_PEAK_N - 1] <= 1.0f);
    return check_report("test_contact");
}
