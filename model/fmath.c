#include "model/fmath.h"

#include <stdint.h>
#include <string.h>

static float bits_to_float(uint32_t u)
{
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

static uint32_t float_to_bits(float f)
{
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    return u;
}

float fm_expf(float x)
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
        return p * bits_to_float((uint32_t)(n + 126 + 127) << 23) * bits_to_float(1u << 23);
    }
    return p * bits_to_float((uint32_t)(n + 127) << 23);
}

float fm_atanf(float x)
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

float fm_cbrtf(float x)
{
    if (!(x > 0.0f)) {
        return 0.0f;
    }
    /* Initial guess: the exponent (and mantissa) bits divided by 3 with the bias restored
     * (relative error < 4 %), then Newton steps y <- y - (y^3 - x) / (3 y^2), which converge
     * quadratically: 4e-2 -> 2e-3 -> 4e-6 -> 1e-11, so three steps reach float precision. */
    uint32_t u = float_to_bits(x);
    u = u / 3u + 709921077u;
    float y = bits_to_float(u);
    for (int i = 0; i < 3; i++) {
        y = y - (y * y * y - x) / (3.0f * y * y);
    }
    return y;
}
