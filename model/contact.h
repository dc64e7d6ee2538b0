/* Wheel/rail longitudinal creep force for one wheel.
 *
 * Creepage s = (V - r w) / D with V the wheelset's forward speed and D = max(|V|, v_reg):
 * above v_reg this is the seed's creepage; below it the law turns into a viscous one, so the
 * force stays finite and smooth through standstill (see model/plant.c for why that is stable).
 *
 * Kalker (linear, saturated; seed eq. for f):
 *   F = clamp(f s, -mu N, mu N),  f = G ab C11,  ab = [1.5 (1 - nu^2) N r0 / E]^(2/3)
 *   (ab = a b, the product of the Hertz contact semi-axes for a circular patch).
 * Polach (Wear 258 (2005) 992-1000), longitudinal only, with falling friction:
 *   F = 2 N mu / pi * (kA eps / (1 + (kA eps)^2) + atan(kS eps)),
 *   eps = pi G ab C11 / (4 N mu) * s   (Polach's gradient with C = 3 G C11 / (8 a)),
 *   mu = mu0 [(1 - A) e^(-B w) + A],   w = |V - r w| the slip velocity, mu0 the axle's friction.
 *   For small s it reduces to (kA + kS)/2 times Kalker's linear law. */
#ifndef WSP_MODEL_CONTACT_H
#define WSP_MODEL_CONTACT_H

#include <stdint.h>

#include "model/fmath.h"

enum contact_model { CONTACT_KALKER = 0, CONTACT_POLACH = 1 };

struct contact_params {
    int32_t model;  /* enum contact_model; fixed width, as the parameter registry stores it */
    float e_young;  /* Young's modulus of wheel and rail steel, Pa */
    float poisson;  /* Poisson's ratio */
    float c11;      /* Kalker's longitudinal creep coefficient for the patch shape */
    float v_reg;    /* creepage regularisation speed, m/s */
    float ka, ks;   /* Polach reduction factors in the adhesion and slip areas */
    float a_inf;    /* Polach: ratio of friction at infinite slip velocity to mu0 */
    float b_decay;  /* Polach: friction decay with slip velocity, s/m */
    /* The wheel's own contact (University of Florence model; model/adhesion.h says where this
     * departs from the papers): mu0 = lambda mu_d + (1 - lambda) mu_r with lambda = e^(-tau W_f),
     * W_f the specific energy W = |F s| / A (N/m^2, A = pi a b the Hertz area) through a
     * first-order lag t_own, mu_d the friction the rail gives, mu_r = min(r_own mu_d, mu_clean). */
    int32_t own;    /* 1: own-contact recovery on */
    float tau_own;  /* tau, m^2/N */
    float t_own;    /* time constant of W_f, s */
    float r_own;    /* recovered over degraded friction */
    float mu_clean; /* clean rail's friction: the recovered curve's ceiling */
};

/* The peak of Polach's curve, tabulated (contact_peak_prepare). Written with u = B w and
 * m(u) = (1 - A) e^(-u) + A, the force over N mu0 is (2/pi) m(u) G(c u / m(u)) with
 * G(e) = kA e / (1 + (kA e)^2) + atan(kS e) and c = pi f / (4 N mu0 B D) (D the creepage's
 * speed, w = s D): its largest value over the creepage, Phi(c), depends on c alone (and the
 * set's kA, kS, A). The table holds Phi at c = 2^e (1 + j/8) for e in [CONTACT_PEAK_E_MIN,
 * CONTACT_PEAK_E_MAX), j = 0..7, and at 2^CONTACT_PEAK_E_MAX: the index is the float's
 * exponent and three mantissa bits, the rest interpolates linearly (no logarithm, no e^x per
 * step). c outside the range takes the end value; B = 0 (no falling friction) is c = inf. */
#define CONTACT_PEAK_E_MIN (-4)
#define CONTACT_PEAK_E_MAX 24
#define CONTACT_PEAK_N ((CONTACT_PEAK_E_MAX - CONTACT_PEAK_E_MIN) * 8 + 1)

struct contact_peak {
    float phi[CONTACT_PEAK_N]; /* Phi at the nodes; all 1 for the Kalker law (peak mu N) */
    float c_num;               /* pi / (4 B): c = c_num f / (N mu0 D); +inf when B = 0 */
};

/* The table for p (Kalker: Phi = 1). About 30 000 evaluations of Polach's law: once per run. */
void contact_peak_prepare(const struct contact_params *p, struct contact_peak *t);

/* Phi(c) for Polach's law at c = pi f / (4 N mu0 B D) (contact_peak_prepare's table). */
float contact_peak_phi(const struct contact_params *p, float c);

/* contact_mu_avail's Polach part, for n > 0 and mu > 0: mu Phi(c) from the table. */
static inline float contact_mu_avail_polach(const struct contact_peak *t, float f_lin, float n,
                                            float d, float mu)
{
    const int32_t last = CONTACT_PEAK_N - 1;
    float c = t->c_num * f_lin / (n * d * mu);
    uint32_t bits = fm_float_to_bits(c);
    int32_t k = ((int32_t)(bits >> 20) & 0x7FF) - (127 + CONTACT_PEAK_E_MIN) * 8;
    if (k >= last) { /* also c = inf or NaN: B = 0 (c_num = +inf) */
        return mu * t->phi[last];
    }
    if (k < 0) {
        return mu * t->phi[0];
    }
    float frac = (float)(bits & 0xFFFFFu) * (1.0f / 1048576.0f);
    return mu * (t->phi[k] + frac * (t->phi[k + 1] - t->phi[k]));
}

/* The available adhesion: the largest creep force over N the wheel could transmit at its
 * load n, friction mu and creepage speed d = max(|V|, v_reg), with f_lin as in contact_force:
 * mu for the Kalker law (its saturation), mu Phi(c) for Polach. 0 for n <= 0 or mu <= 0. */
static inline float contact_mu_avail(const struct contact_params *p, const struct contact_peak *t,
                                     float f_lin, float n, float d, float mu)
{
    if (!(n > 0.0f) || !(mu > 0.0f)) {
        return 0.0f;
    }
    if (p->model == CONTACT_KALKER) {
        return mu;
    }
    return contact_mu_avail_polach(t, f_lin, n, d, mu);
}

/* Published Polach parameter sets (Polach 2005, table 2). */
void contact_polach_dry(struct contact_params *p);
void contact_polach_wet(struct contact_params *p);

struct contact_result {
    float force; /* creep force on the wheel, N, positive when it brakes the wheelset (V > r w) */
    float dfds;  /* d force / d creepage at constant friction, >= 0, for the implicit solver */
};

/* Constant factor of the Kalker coefficient: f = kalker_k * N^(2/3). */
float contact_kalker_factor(const struct contact_params *p, float r0);

/* Polach's law's constants for one parameter set, folded once per run
 * (contact_polach_fold): 2/pi into the friction's terms and 1/2 into the reduction factors,
 * so the step multiplies by neither (contact_force_polach_k). */
struct contact_polach_k {
    float one_m_a; /* (2/pi) (1 - A) */
    float a_inf;   /* (2/pi) A */
    float neg_b;   /* -B, s/m */
    float ka, ks;  /* Polach's reduction factors over 2: kA/2, kS/2 */
};

static inline struct contact_polach_k contact_polach_fold(const struct contact_params *p)
{
    const float TWO_PI_INV = 0.636619772f;
    struct contact_polach_k k;
    k.one_m_a = TWO_PI_INV * (1.0f - p->a_inf);
    k.a_inf = TWO_PI_INV * p->a_inf;
    k.neg_b = -p->b_decay;
    k.ka = 0.5f * p->ka;
    k.ks = 0.5f * p->ks;
    return k;
}

/* Polach's law for n > 0 and mu > 0 (contact_force's second half), on folded constants.
 * With nm = (2/pi) N mu_w (mu_w the falling friction): eps = (pi/4) f s / (N mu_w) =
 * f s / (2 nm) (one division), the force nm (kA eps / (1 + (kA eps)^2) + atan(kS eps)) and
 * its derivative over the creepage, f / 2 times the bracket's derivative over eps.
 * e^(-B w) by fm_expf_neg and atan by fm_atanf_tab: both within fm_expf's and fm_atanf's
 * bounds (tests/test_fmath.c), not their bits (the Kalker path calls neither). Inline with
 * the functions it calls: per wheelset per step. */
static inline struct contact_result contact_force_polach_k(const struct contact_polach_k *k,
                                                           float f_lin, float s, float w_slip,
                                                           float n, float mu)
{
    struct contact_result r;
    /* Polach: the friction coefficient falls with slip velocity. */
    float nm = n * (mu * (k->one_m_a * fm_expf_neg(k->neg_b * fm_absf(w_slip)) + k->a_inf));
    float q = f_lin * s / nm; /* 2 eps */
    float ae = k->ka * q;     /* kA eps */
    float se = k->ks * q;     /* kS eps */
    float ae2 = ae * ae;
    float inv_den = 1.0f / (1.0f + ae2);
    /* the slope first: fewer values live across atan */
    float d = f_lin * (k->ka * (1.0f - ae2) * inv_den * inv_den + k->ks / (1.0f + se * se));
    r.dfds = d > 0.0f ? d : 0.0f; /* falling branch: keep the implicit part non-negative */
    r.force = nm * (ae * inv_den + fm_atanf_tab(se));
    return r;
}

/* The same on the parameters (folded per call): for callers outside the step. */
static inline struct contact_result contact_force_polach(const struct contact_params *p,
                                                         float f_lin, float s, float w_slip,
                                                         float n, float mu)
{
    const struct contact_polach_k k = contact_polach_fold(p);
    return contact_force_polach_k(&k, f_lin, s, w_slip, n, mu);
}

/* Kalker's law (contact_force with p->model CONTACT_KALKER): f_lin s saturated at mu n, its
 * slope f_lin below the saturation; 0 for n <= 0 or mu <= 0. */
static inline struct contact_result contact_force_kalker(float f_lin, float s, float n, float mu)
{
    struct contact_result r = {0.0f, 0.0f};
    if (!(n > 0.0f) || !(mu > 0.0f)) {
        return r; /* wheel lifted or no friction: no tangential force */
    }
    float f = f_lin * s;
    float lim = mu * n;
    if (f > lim) {
        r.force = lim;
    } else if (f < -lim) {
        r.force = -lim;
    } else {
        r.force = f;
        r.dfds = f_lin;
    }
    return r;
}

/* Creep force at creepage s, slip velocity w_slip (m/s), wheel load n (N), friction mu, with
 * f_lin the Kalker coefficient G ab C11 for this load (kalker_k * n^(2/3)); no force for
 * n <= 0 or mu <= 0 (wheel lifted or no friction). Inline: the plant calls it per wheelset
 * per step and Kalker's law is a handful of operations. */
static inline struct contact_result contact_force(const struct contact_params *p, float f_lin,
                                                  float s, float w_slip, float n, float mu)
{
    if (p->model != CONTACT_KALKER && n > 0.0f && mu > 0.0f) {
        return contact_force_polach(p, f_lin, s, w_slip, n, mu);
    }
    return contact_force_kalker(f_lin, s, n, mu);
}

#endif
