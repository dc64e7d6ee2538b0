#include "model/fmath.h"

float fm_cbrtf(float x)
{
    if (!(x > 0.0f)) {
        return 0.0f;
    }
    /* Initial guess: the exponent (and mantissa) bits divided by 3 with the bias restored
     * (relative error < 4 %), then Newton steps y <- y - (y^3 - x) / (3 y^2), which converge
     * quadratically: 4e-2 -> 2e-3 -> 4e-6 -> 1e-11, so three steps reach float precision. */
    uint32_t u = fm_float_to_bits(x);
    u = u / 3u + 709921077u;
    float y = fm_bits_to_float(u);
    for (int i = 0; i < 3; i++) {
        y = y - (y * y * y - x) / (3.0f * y * y);
    }
    return y;
}
