/* Float32 approximations of the transcendental functions the plant needs.
 * Written here (not taken from libm) so the native build and the Cortex-M4F build
 * compute bit-identical results: they use only +, -, *, / and integer bit operations,
 * which IEEE 754 defines exactly on both. Error bounds are asserted in tests/test_fmath.c. */
#ifndef WSP_MODEL_FMATH_H
#define WSP_MODEL_FMATH_H

/* e^x; relative error below 2e-7 for x in [-87, 88]; 0 below, +HUGE (3.4e38) above. */
float fm_expf(float x);

/* atan(x) in radians; absolute error below 2e-7 for every finite x. */
float fm_atanf(float x);

/* x^(1/3) for x >= 0 (0 for x <= 0); relative error below 2e-7. */
float fm_cbrtf(float x);

/* |x| and the larger/smaller of two values, without libm. fm_absf clears the sign bit (the
 * compiler's builtin: one VABS on the M4F, an AND on x86-64, no library call), so
 * fm_absf(-0.0f) is +0.0f. */
static inline float fm_absf(float x) { return __builtin_fabsf(x); }
static inline float fm_maxf(float a, float b) { return a > b ? a : b; }
static inline float fm_minf(float a, float b) { return a < b ? a : b; }
static inline float fm_clampf(float x, float lo, float hi) { return x < lo ? lo : (x > hi ? hi : x); }

/* x^(1/3) from a nearby root `guess` (e.g. the previous step's): one Newton step when
 * |guess^3 - x| < 6e-4 x (then the result has relative error below 3e-7), else fm_cbrtf.
 * Inline: the plant calls it per wheelset per step, and the Newton step is a few operations. */
static inline float fm_cbrtf_near(float x, float guess)
{
    if (!(x > 0.0f) || !(guess > 0.0f)) {
        return fm_cbrtf(x);
    }
    float g3 = guess * guess * guess;
    float diff = g3 - x;
    if (fm_absf(diff) >= 6e-4f * x) {
        return fm_cbrtf(x);
    }
    /* Relative error of the guess below 2e-4: Newton squares it (4e-8) plus rounding. */
    return guess - diff / (3.0f * guess * guess);
}

#endif
