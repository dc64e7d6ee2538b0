/* The step guard's speed ranges (firmware/emu/sim.c) on the target it is built for: natively
 * and cross-built under QEMU (make qemu-unit), where the range test is the Cortex-M4's
 * halfword saturating one (speeds_in_fast: conservative, guard_full decides what it does not
 * pass). Each of the 11 range-tested speeds of a running car is set in turn to values at and
 * next to its bounds, at and next to where the halfword test stops passing (a bound's top
 * half), and to 0, -0, the largest floats, inf and NaN of either sign: sim_guard_of must pass
 * exactly the finite speeds the floats' comparisons put in range, with the centre of mass's
 * speed unchanged, and fail the rest. test_limits holds the whole guard (every verdict and
 * its text, the centre of mass's bound) natively. */
#include <float.h>
#include <math.h>
#include <string.h>

#include "firmware/emu/sim.h"
#include "tests/check.h"

static struct sim s;

static float from_bits(uint32_t u)
{
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

static uint32_t to_bits(float f)
{
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    return u;
}

/* The speed f of the state (0: v_body, 1-2: v_bogie, 3-6: v_ws, 7-10: the rims) and its
 * negative bound. */
static float *speed(struct plant_state *st, int f, float *lo)
{
    *lo = f < 7 ? -SIM_GUARD_V_NEG : -SIM_GUARD_RIM_NEG;
    return f == 0 ? &st->v_body
         : f < 3  ? &st->v_bogie[f - 1]
         : f < 7  ? &st->v_ws[f - 3]
                  : &st->out[f - 7].v_wheel;
}

/* Probes around bound b: b, its neighbours, the float with b's top half and zeros below (the
 * first the halfword test fails) and the one below it (the last it passes). */
static int around(float b, float *p)
{
    const uint32_t top = to_bits(b) & 0xffff0000u;
    p[0] = b;
    p[1] = nextafterf(b, -INFINITY);
    p[2] = nextafterf(b, INFINITY);
    p[3] = from_bits(top);
    p[4] = from_bits(top - 1u);
    return 5;
}

int main(void)
{
    sim_init(&s);
    const char *why = "";
    CHECK(sim_start(&s, &why) == 0);
    for (int i = 0; i < 200; i++) CHECK(sim_step(&s) == 0);
    const struct plant_state keep = s.state;
    int bad = 0, n = 0, passed = 0;
    for (int f = 0; f < 11; f++) {
        float lo = 0.0f;
        (void)speed(&s.state, f, &lo);
        const float hi = s.guard_v_max;
        float probe[32];
        int np = around(lo, probe);
        np += around(hi, probe + np);
        const float more[] = {0.0f, -0.0f, 1.0f, -0.1f, FLT_MAX, -FLT_MAX, INFINITY,
                              -INFINITY, NAN, -NAN, 2.0f * hi, -hi};
        for (size_t k = 0; k < sizeof more / sizeof more[0]; k++) probe[np++] = more[k];
        for (int k = 0; k < np; k++) {
            s.state = keep;
            float *x = speed(&s.state, f, &lo);
            *x = probe[k];
            const int in = probe[k] >= lo && probe[k] <= hi; /* false for a NaN */
            s.v_cm = 0.0f;
            (void)sim_guard_of(&s, 0.0f); /* the probed state's own speed, once finite */
            const float cm0 = s.v_cm;
            const char *got = sim_guard_of(&s, cm0);
            const float cm = s.v_cm;
            n++;
            passed += got == NULL;
            if ((got == NULL) != in || (got == NULL && to_bits(cm) != to_bits(cm0))) {
                /* bits, not %a: newlib-nano's printf has no floats */
                printf("guard: speed %d = 0x%08lx (bounds 0x%08lx, 0x%08lx): %s\n", f,
                       (unsigned long)to_bits(probe[k]), (unsigned long)to_bits(lo),
                       (unsigned long)to_bits(hi), got ? got : "passed");
                bad++;
            }
        }
    }
    s.state = keep;
    printf("guard: %d speeds probed, %d in range and passed, %d verdicts wrong\n", n, passed,
           bad);
    CHECK(bad == 0);
    return check_report("test_guard");
}
