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
