/* Float32 approximations of the transcendental functions the plant needs.
 * Written here (not taken from libm) so the native build and the Cortex-M4F build
 * compute bit-identical results: they use only +, -, *, / and integer bit operations,
 * which IEEE 754 defines exactly on both. Error bounds are asserted in tests/test_fmath.c. */
#ifndef WSP_MODEL_FMATH_H
#define WSP_MODEL_FMATH_H

#include <stdint.h>
#include <string.h>

/* A float's bits and back (memcpy: no aliasing question, compiled to a register move). */
static inline float fm_bits_to_float(uint32_t u)
{
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

static inline uint32_t fm_float_to_bits(float f)
{
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    return u;
}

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
    float g3 = guess * guess * guess;
    float diff = g3 - x;
    /* One test for every case: x <= 0 (no |diff| is below 6e-4 x), guess <= 0 with x > 0
     * (|diff| >= x), a NaN or an infinity on either side (the comparison is false). */
    if (!(fm_absf(diff) < 6e-4f * x)) {
        return fm_cbrtf(x);
    }
    /* Relative error of the guess below 2e-4: Newton squares it (4e-8) plus rounding. */
    return guess - diff / (3.0f * guess * guess);
}

/* fm_expf: e^x; relative error below 2e-7 for x in [-87, 88]; 0 below, +HUGE (3.4e38) above.
 * fm_atanf: atan(x) in radians; absolute error below 2e-7 for every finite x.
 * All inline, as fm_cbrtf_near: Polach's law calls them per wheelset per step, and a call
 * from the plant's unrolled loop costs its spills as well. */
static inline float fm_expf(float x)
{
    /* e^x = 2^n * e^r with n = round(x / ln2), |r| <= ln2/2; ln2 split in a high part with a
     * short mantissa so n * LN2_HI is exact and r keeps full precision. */
    const float LOG2E = 1.44269504f;
    const float LN2_HI = 0.693145752f; /* 0x3f317200: 16 significant bits */
    const float LN2_LO = 1.42860677e-6f;
    if (x < -87.0f) {
        return 0.0f;
    }
    if (x > 88.0f) {
        return 3.4e38f;
    }
    float t = x * LOG2E;
    int32_t n = (int32_t)(t < 0.0f ? t - 0.5f : t + 0.5f);
    float fn = (float)n;
    float r = (x - fn * LN2_HI) - fn * LN2_LO;
    /* Taylor series to r^7: truncation error |r|^8/8! < 1.7e-9 for |r| <= 0.347. */
    float p = 1.0f + r * (1.0f + r * (0.5f + r * (1.0f / 6.0f + r * (1.0f / 24.0f +
              r * (1.0f / 120.0f + r * (1.0f / 720.0f + r * (1.0f / 5040.0f)))))));
    /* 2^n by building the exponent field; n in [-126, 127] here except the low end. */
    if (n < -126) {
        return p * fm_bits_to_float((uint32_t)(n + 126 + 127) << 23) * fm_bits_to_float(1u << 23);
    }
    return p * fm_bits_to_float((uint32_t)(n + 127) << 23);
}

static inline float fm_atanf(float x)
{
    const float PI_2 = 1.57079633f;
    const float PI_6 = 0.523598776f;
    const float SQRT3 = 1.73205081f;
    const float TAN_PI_12 = 0.267949194f;
    int neg = x < 0.0f;
    float a = neg ? -x : x;
    float offset = 0.0f;
    int invert = a > 1.0f;
    if (invert) {
        a = 1.0f / a; /* atan(x) = pi/2 - atan(1/x) */
    }
    if (a > TAN_PI_12) {
        /* atan(a) = pi/6 + atan((sqrt3 a - 1) / (a + sqrt3)); result argument in [0, tan(pi/12)] */
        a = (SQRT3 * a - 1.0f) / (a + SQRT3);
        offset = PI_6;
    }
    /* Taylor series to a^11: truncation error a^13/13 < 3e-9 for a <= tan(pi/12). */
    float a2 = a * a;
    float s = a * (1.0f + a2 * (-1.0f / 3.0f + a2 * (1.0f / 5.0f + a2 * (-1.0f / 7.0f +
              a2 * (1.0f / 9.0f + a2 * (-1.0f / 11.0f))))));
    float r = offset + s;
    if (invert) {
        r = PI_2 - r;
    }
    return neg ? -r : r;
}

/* Tables for fm_expf_neg and fm_atanf_tab (model/fmath.c; tests/test_fmath.c checks every
 * entry against its closed form in double, rounded to float). */
#define FM_EXP2_N 64 /* fm_exp2_bits[j] + (j << 17): 2^(j/64)'s float bits */
#define FM_ATAN_N 128 /* fm_atan_tab's nodes z_k = k/128, k = 0..128; rows of 4 floats, the
                          * 4th 0: a row's offset 16 k is one shifted add on the M4F */
extern const uint32_t fm_exp2_bits[FM_EXP2_N];
extern const float fm_atan_tab[2 * (FM_ATAN_N + 1)][4];

/* e^x for x <= 0, the plant's decays (e^(-B |w|), e^(-tau W_f), the cells' e^(-E/E0)); x > 0
 * is taken as 0 (1), x < -87 gives 0 (NaN: 1 or 0 by its sign bit). Relative error below
 * 2e-7 over [-87, 0] (tests/test_fmath.c: every 64th float), e^0 = 1 exactly.
 * x = (n/64) ln2 + r with n = round(64 x / ln2) (by the 1.5 * 2^23 shifter: n ends up in the
 * low mantissa bits of t), |r| <= ln2/128; e^x = 2^(n >> 6) 2^((n & 63)/64) e^r, the first
 * two by adding n >> 6 to the exponent field of the table's 2^(j/64) (a normal float for x
 * >= -87: n >= -8033, n >> 6 >= -126), e^r = 1 + q with q = r + r^2/2 (truncation |r|^3/6 <
 * 2.7e-8). Bound: table entry 6e-8 + truncation 2.7e-8 + the final add's rounding 6e-8.
 * ln(2)/64 split in a high part of 11 significant bits (n * EXP_C_HI exact for |n| < 2^13)
 * and the rest, so r keeps full precision. */
static inline float fm_expf_neg(float x)
{
    const float K = 92.3324826f;         /* 64 / ln2 */
    const float SHIFT = 12582912.0f;     /* 1.5 * 2^23 */
    const float EXP_C_HI = 1.082611084e-02f; /* 0x3c316000: ln2/64 to 11 significant bits */
    const float EXP_C_LO = 4.313856607e-06f; /* ln2/64 - EXP_C_HI */
    /* [-87, -0] is the bits [0x80000000, 0xc2ae0000] (-87's), as signed integers the ones up
     * to 0xc2ae0000: one compare; above it x < -87 (or -inf, -NaN), or a clear sign bit. */
    const int32_t u = (int32_t)fm_float_to_bits(x);
    if (u > (int32_t)0xc2ae0000u) {
        return u >= 0 ? 1.0f : 0.0f;
    }
    float t = x * K + SHIFT;
    float fn = t - SHIFT;
    uint32_t tb = fm_float_to_bits(t);
    float r = (x - fn * EXP_C_HI) - fn * EXP_C_LO;
    /* 2^(j/64) with n >> 6 added to its exponent field: tb << 17 is (n >> 6) << 23 plus
     * j << 17, which the table's entry has less (one shifted add on the M4F) */
    float s = fm_bits_to_float(fm_exp2_bits[tb & 63u] + (tb << 17));
    float q = r + r * r * 0.5f;
    return s + s * q;
}

/* atan(x) in radians for every finite x, for Polach's law (not fm_atanf's bits: the Kalker
 * path never calls either). z = min(|x|, 1/|x|) (one division, for |x| > 1 only: atan(x) =
 * pi/2 - atan(1/x) there), then the quadratic Taylor polynomial of atan (or of pi/2 - atan)
 * at the nearest node z_k = k/128, in d = z - z_k, |d| <= 1/256 (fm_atan_tab: row k for
 * |x| <= 1, row 129 + k for |x| > 1). Truncation below |d|^3 / 3 = 2e-8 (the cubic
 * coefficient (3 z^2 - 1)/(3 (1 + z^2)^3) is at most 1/3 in size on [0, 1]); with the rows'
 * rounding (3e-8, 6e-8 for values above 1) and the final add's (the same), absolute error
 * below fm_atanf's 2e-7 (tests/test_fmath.c: every 64th float of either sign). Exactly odd,
 * atan(0) = 0, relative precision kept near 0 (row 0 is {0, 1, 0}). */
static inline float fm_atanf_tab(float x)
{
    float a = fm_absf(x);
    int32_t inv = a > 1.0f;
    float z = inv ? 1.0f / a : a;
    /* the nearest node: (z + 1/256) 128 truncated (z >= 0), one fixed-point conversion. A
     * NaN converts to 0 (VCVT, AArch64) or INT32_MIN (x86), whose byte offset 12 k wraps to
     * 0 in 32 bits: row 0 and a NaN result, never a row outside the table. */
    int32_t k = (int32_t)((z + 0.5f / (float)FM_ATAN_N) * (float)FM_ATAN_N);
    const char *row0 = (const char *)(inv ? fm_atan_tab[FM_ATAN_N + 1] : fm_atan_tab[0]);
    const float *c = (const float *)(const void *)(row0 + (uint32_t)k * (uint32_t)sizeof fm_atan_tab[0]);
    float d = z - (float)k * (1.0f / (float)FM_ATAN_N);
    float r = c[0] + d * (c[1] + d * c[2]);
    return (int32_t)fm_float_to_bits(x) < 0 ? -r : r; /* the sign bit: one integer test */
}

#endif
