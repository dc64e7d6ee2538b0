#include "model/contact.h"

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

struct contact_result contact_force_polach(const struct contact_params *p, float f_lin, float s,
                                           float w_slip, float n, float mu)
{
    struct contact_result r;
    /* Polach: the friction coefficient falls with slip velocity. */
    float mu_w = mu * ((1.0f - p->a_inf) * fm_expf(-p->b_decay * fm_absf(w_slip)) + p->a_inf);
    const float PI = 3.14159265f;
    float scale = 2.0f * n * mu_w / PI;  /* force at unit bracket, N */
    float k_eps = f_lin / (2.0f * scale); /* eps per unit creepage: pi f / (4 N mu) */
    float eps = k_eps * s;
    float ae = p->ka * eps;
    float se = p->ks * eps;
    float den = 1.0f + ae * ae;
    r.force = scale * (ae / den + fm_atanf(se));
    float d = scale * k_eps * (p->ka * (1.0f - ae * ae) / (den * den) + p->ks / (1.0f + se * se));
    r.dfds = d > 0.0f ? d : 0.0f; /* falling branch: keep the implicit part non-negative */
    return r;
}
