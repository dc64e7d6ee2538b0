#include "model/contact.h"

#include <math.h>

#include "model/fmath.h"

void contact_polach_dry(struct contact_params *p)
{
    p->ka = 1.00f;
    p->ks = 0.40f;
    p->a_inf = 0.40f;
    p->b_decay = 0.60f;
}

void contact_polach_wet(struct contact_params *p)
{
    p->ka = 0.30f;
    p->ks = 0.10f;
    p->a_inf = 0.40f;
    p->b_decay = 0.20f;
}

float contact_kalker_factor(const struct contact_params *p, float r0)
{
    /* f = G ab C11 with ab = (1.5 (1 - nu^2) r0 / E)^(2/3) * N^(2/3), G = E / (2 (1 + nu)). */
    float g_shear = p->e_young / (2.0f * (1.0f + p->poisson));
    float q = fm_cbrtf(1.5f * (1.0f - p->poisson * p->poisson) * r0 / p->e_young);
    return g_shear * q * q * p->c11;
}

/* Polach's force over N mu0 at u = B w for parameter c (contact.h): (2/pi) m G(c u / m). */
static float peak_curve(const struct contact_params *p, float c, float u)
{
    const float PI = 3.14159265f;
    float m = (1.0f - p->a_inf) * fm_expf(-u) + p->a_inf;
    float e = c * u / m;
    float ae = p->ka * e;
    return 2.0f / PI * m * (ae / (1.0f + ae * ae) + fm_atanf(p->ks * e));
}

float contact_peak_phi(const struct contact_params *p, float c)
{
    /* A grid in u (ratio 1.25 from 1e-6 to 1e3), then golden-section search in ln u between
     * the best node's neighbours: the curve has one peak (rising to it through the adhesion
     * area's growth, falling after it with the friction), or rises to its asymptote A. */
    const float RATIO = 1.25f;
    float best_u = 1e-6f, best = peak_curve(p, c, best_u);
    for (float u = best_u * RATIO; u < 1e3f; u *= RATIO) {
        float v = peak_curve(p, c, u);
        if (v > best) {
            best = v;
            best_u = u;
        }
    }
    float lo = best_u / RATIO, hi = best_u * RATIO;
    const float G = 0.618034f;
    float x1 = hi - G * (hi - lo), x2 = lo + G * (hi - lo);
    float f1 = peak_curve(p, c, x1), f2 = peak_curve(p, c, x2);
    for (int it = 0; it < 30; it++) {
        if (f1 < f2) {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + G * (hi - lo);
            f2 = peak_curve(p, c, x2);
        } else {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - G * (hi - lo);
            f1 = peak_curve(p, c, x1);
        }
    }
    best = f1 > best ? f1 : best;
    best = f2 > best ? f2 : best;
    /* at u -> inf the curve tends to A G(inf) 2/pi = A (kS > 0): a supremum, not reached */
    float tail = p->ks > 0.0f ? p->a_inf : 0.0f;
    return best > tail ? best : tail;
}

void contact_peak_prepare(const struct contact_params *p, struct contact_peak *t)
{
    if (p->model == CONTACT_KALKER) {
        for (int k = 0; k < CONTACT_PEAK_N; k++) t->phi[k] = 1.0f;
        t->c_num = 0.0f;
        return;
    }
    const float PI = 3.14159265f;
    t->c_num = p->b_decay > 0.0f ? PI / (4.0f * p->b_decay) : INFINITY;
    for (int k = 0; k < CONTACT_PEAK_N; k++) {
        float c = fm_bits_to_float((uint32_t)((127 + CONTACT_PEAK_E_MIN) * 8 + k) << 20);
        t->phi[k] = contact_peak_phi(p, c);
    }
}
