/* The project's float approximations against the double-precision C library. */
#include "model/fmath.h"
#include "tests/check.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

/* Every STRIDE-th float (by bit pattern) in [lo, hi] bits, both ends included: the whole
 * input range, every exponent, at a density the QEMU build can afford. */
#if defined(__arm__)
#define STRIDE 8192u
#else
#define STRIDE 64u
#endif

static float bits_float(uint32_t u)
{
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

/* fm_expf_neg's largest relative error over every STRIDE-th float of [-87, -0]. */
static double sweep_expf_neg(void)
{
    const uint32_t lo = 0x80000000u, hi = fm_float_to_bits(-87.0f);
    double max = 0.0;
    for (uint32_t u = lo;; u = hi - u < STRIDE ? hi : u + STRIDE) {
        const float x = bits_float(u);
        const double ref = exp((double)x);
        const double err = fabs((double)fm_expf_neg(x) - ref) / ref;
        max = err > max ? err : max;
        if (u == hi) {
            break;
        }
    }
    return max;
}

/* fm_atanf_tab's largest absolute error over every STRIDE-th positive finite float (from the
 * smallest denormal to FLT_MAX) and, by its symmetry checked on the way, their negatives. */
static double sweep_atanf_tab(int *odd)
{
    const uint32_t lo = 1u, hi = 0x7f7fffffu;
    double max = 0.0;
    *odd = 1;
    for (uint32_t u = lo;; u = hi - u < STRIDE ? hi : u + STRIDE) {
        const float x = bits_float(u);
        const double err = fabs((double)fm_atanf_tab(x) - atan((double)x));
        max = err > max ? err : max;
        *odd = *odd && fm_atanf_tab(-x) == -fm_atanf_tab(x);
        if (u == hi) {
            break;
        }
    }
    return max;
}

/* Entries of fm_exp2_bits and fm_atan_tab that differ from their closed forms in double,
 * rounded to float (bit for bit). */
static int table_mismatches(void)
{
    int bad = 0;
    for (int j = 0; j < FM_EXP2_N; j++) {
        bad += fm_exp2_bits[j] + ((uint32_t)j << 17) !=
               fm_float_to_bits((float)exp2((double)j / FM_EXP2_N));
    }
    for (int inv = 0; inv < 2; inv++) {
        for (int k = 0; k <= FM_ATAN_N; k++) {
            const double z = (double)k / FM_ATAN_N, w = 1.0 + z * z;
            const double sg = inv ? -1.0 : 1.0;
            const double c[3] = {inv ? 2.0 * atan(1.0) - atan(z) : atan(z), sg / w,
                                 sg * -z / (w * w)};
            for (int i = 0; i < 3; i++) {
                bad += fm_atan_tab[inv * (FM_ATAN_N + 1) + k][i] != (float)c[i];
            }
        }
    }
    return bad;
}

int main(void)
{
    double max_exp = 0.0, max_atan = 0.0, max_cbrt = 0.0;
    /* exp: sweep the whole range the plant uses (exp(-B w) and pneumatic coefficients, x <= 0)
     * and the positive side; relative error bound 2e-7 is ~1.7 float ulps. */
    for (int i = 0; i <= 200000; i++) {
        float x = -87.0f + 175.0f * (float)i / 200000.0f;
        double ref = exp((double)x);
        double err = fabs((double)fm_expf(x) - ref) / ref;
        if (err > max_exp) max_exp = err;
    }
    /* atan: absolute error bound 2e-7 rad over a logarithmic sweep of both signs. */
    for (int i = 0; i <= 200000; i++) {
        double x = pow(10.0, -8.0 + 16.0 * i / 200000.0);
        for (int s = -1; s <= 1; s += 2) {
            float xf = (float)(s * x);
            double err = fabs((double)fm_atanf(xf) - atan((double)xf));
            if (err > max_atan) max_atan = err;
        }
    }
    /* cbrt: relative error bound 2e-7 over wheel loads and contact quantities (1e-12 .. 1e12). */
    for (int i = 0; i <= 200000; i++) {
        float x = (float)pow(10.0, -12.0 + 24.0 * i / 200000.0);
        double ref = cbrt((double)x);
        double err = fabs((double)fm_cbrtf(x) - ref) / ref;
        if (err > max_cbrt) max_cbrt = err;
    }
    /* cbrt from a nearby root (the previous step's), inside and outside the one-step window:
     * bound 3e-7 relative. */
    double max_near = 0.0;
    for (int i = 0; i <= 200000; i++) {
        float x = (float)pow(10.0, -6.0 + 14.0 * i / 200000.0);
        double ref = cbrt((double)x);
        double rel = -3e-3 + 6e-3 * (double)(i % 1000) / 999.0; /* guess off by up to 0.3 % */
        float guess = (float)(ref * (1.0 + rel));
        double err = fabs((double)fm_cbrtf_near(x, guess) - ref) / ref;
        if (err > max_near) max_near = err;
    }
    printf("fm_cbrtf_near max rel err %.3g\n", max_near);
    CHECK(max_near < 3e-7);
    CHECK(fm_cbrtf_near(8.0f, 0.0f) == fm_cbrtf(8.0f));
    /* Guesses and arguments outside the window take fm_cbrtf: a negative, infinite or NaN
     * guess, x <= 0 (0), x = NaN (0). */
    CHECK(fm_cbrtf_near(8.0f, -2.0f) == fm_cbrtf(8.0f) && fm_cbrtf_near(8.0f, INFINITY) == fm_cbrtf(8.0f));
    CHECK(fm_cbrtf_near(8.0f, NAN) == fm_cbrtf(8.0f) && fm_cbrtf_near(8.0f, 1e-30f) == fm_cbrtf(8.0f));
    CHECK(fm_cbrtf_near(0.0f, 2.0f) == 0.0f && fm_cbrtf_near(-8.0f, -2.0f) == 0.0f);
    CHECK(fm_cbrtf_near(NAN, 2.0f) == 0.0f && fm_cbrtf_near(0.0f, 0.0f) == 0.0f);
    CHECK(fm_cbrtf_near(1e-44f, 2e-15f) == fm_cbrtf(1e-44f)); /* 6e-4 x underflows to 0 */
    printf("fm_expf max rel err %.3g, fm_atanf max abs err %.3g, fm_cbrtf max rel err %.3g\n",
           max_exp, max_atan, max_cbrt);
    CHECK(max_exp < 2e-7);
    CHECK(max_atan < 2e-7);
    CHECK(max_cbrt < 2e-7);
    /* Edge cases: exact zeros and the clamped ends. */
    CHECK(fm_expf(0.0f) == 1.0f);
    CHECK(fm_expf(-100.0f) == 0.0f);
    CHECK(fm_atanf(0.0f) == 0.0f);
    CHECK_NEAR(fm_atanf(1e30f), 1.5707963267948966, 2e-7);
    CHECK(fm_cbrtf(0.0f) == 0.0f);
    CHECK(fm_cbrtf(-1.0f) == 0.0f);
    /* fm_absf clears the sign bit: magnitudes exact, -0 becomes +0, the exp of |-0| is 1. */
    CHECK(fm_absf(-3.5f) == 3.5f && fm_absf(2.25f) == 2.25f && fm_absf(-1e-45f) == 1e-45f);
    CHECK(fm_absf(-0.0f) == 0.0f && !signbit(fm_absf(-0.0f)));
    CHECK(fm_expf(-0.0f) == 1.0f);
    /* fm_expf_neg over its whole input range (every STRIDE-th float of [-87, -0]), to
     * fm_expf's bound; its exact point and clamped ends. */
    const double max_exp_neg = sweep_expf_neg();
    printf("fm_expf_neg max rel err %.3g (every %u-th float of [-87, 0])\n", max_exp_neg,
           (unsigned)STRIDE);
    CHECK(max_exp_neg < 2e-7);
    CHECK(fm_expf_neg(0.0f) == 1.0f && fm_expf_neg(-0.0f) == 1.0f);
    CHECK(fm_expf_neg(-100.0f) == 0.0f && fm_expf_neg(-INFINITY) == 0.0f);
    CHECK(fm_expf_neg(0.5f) == 1.0f && fm_expf_neg(INFINITY) == 1.0f); /* taken as 0 */
    CHECK(fm_expf_neg(-87.0f) > 1.17549435e-38f); /* the low end: a normal float */
    CHECK(fm_expf_neg(nextafterf(-87.0f, -INFINITY)) == 0.0f);
    /* Every table entry against its closed form in double. */
    const int bad = table_mismatches();
    printf("table entries off their closed forms: %d\n", bad);
    CHECK(bad == 0);
    /* fm_atanf_tab over every STRIDE-th finite float of either sign, its exact points. */
    int odd = 0;
    const double max_atan_tab = sweep_atanf_tab(&odd);
    printf("fm_atanf_tab max abs err %.3g (every %u-th positive float, and its negative)\n",
           max_atan_tab, (unsigned)STRIDE);
    CHECK(max_atan_tab < 2e-7);
    CHECK(odd);
    CHECK(fm_atanf_tab(0.0f) == 0.0f);
    volatile float nan_in = NAN; /* at run time, not folded by the compiler */
    CHECK(isnan(fm_atanf_tab(nan_in)) && isnan(fm_atanf_tab(-nan_in))); /* no row outside: ASan */
    CHECK_NEAR(fm_atanf_tab(INFINITY), 1.5707963267948966, 2e-7);
    CHECK_NEAR(fm_atanf_tab(1.0f), 0.78539816339744831, 2e-7);
    CHECK_NEAR(fm_atanf_tab(-3.4e38f), -1.5707963267948966, 2e-7);
    return check_report("test_fmath");
}
