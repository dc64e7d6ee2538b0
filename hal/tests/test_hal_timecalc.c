/* Time-base arithmetic (hal/common/timecalc.h) against a plain 64-bit reference:
 * - the TIM2 extension must never be off by 2^32 around an overflow that is pending but not
 *   yet serviced;
 * - a 16-bit capture must map to the exact 64-bit tick for every age < 65536 ticks,
 *   across 16- and 32-bit boundaries;
 * - an edge already (nearly) due is armed margin ticks after now, never 2^32 ticks late;
 * - a capture from before a run's epoch is stamped 0, not wrapped to about 2^64;
 * - a square wave's changes counted in closed form equal a walk change by change. */
#include "hal/common/timecalc.h"
#include "tests/check.h"

/* timecalc_toggles() against walking the wave change by change from next0 to now. */
static bool toggles_ok(uint64_t high, uint64_t low, uint32_t level0, uint64_t next0, uint64_t now)
{
    uint64_t t = next0, ref_last = 0u, ref_n = 0u;
    uint32_t ref_level = level0;
    while (t <= now) {
        ref_level ^= 1u;
        ref_last = t;
        ref_n++;
        t += ref_level ? high : low;
    }
    uint64_t next = next0, last = 0u;
    uint32_t level = level0;
    uint64_t n = timecalc_toggles(&next, &level, high, low, now, &last);
    return n == ref_n && next == t && level == ref_level && last == ref_last;
}

/* Every now from the next change to three periods on, and a few a million periods on. */
static unsigned toggles_bad(uint64_t high, uint64_t low, uint32_t level0, uint64_t next0)
{
    unsigned bad = 0u;
    uint64_t period = high + low;
    for (uint64_t now = next0; now <= next0 + 3u * period; now++) {
        bad += toggles_ok(high, low, level0, next0, now) ? 0u : 1u;
    }
    const uint64_t far[] = { 0u, 1u, high - 1u, high, high + 1u, period - 1u };
    for (unsigned k = 0; k < sizeof far / sizeof far[0]; k++) {
        bad += toggles_ok(high, low, level0, next0, next0 + 1000003u * period + far[k]) ? 0u : 1u;
    }
    return bad;
}

int main(void)
{
    /* extend32: high word h, counter just wrapped (small) with the overflow not yet serviced */
    CHECK(timecalc_extend32(5u, 10u, true) == ((uint64_t)6u << 32 | 10u));
    /* read just before the wrap, overflow flag set right after the read */
    CHECK(timecalc_extend32(5u, 0xFFFFFFF0u, true) == ((uint64_t)5u << 32 | 0xFFFFFFF0u));
    CHECK(timecalc_extend32(5u, 0xFFFFFFF0u, false) == ((uint64_t)5u << 32 | 0xFFFFFFF0u));
    CHECK(timecalc_extend32(5u, 10u, false) == ((uint64_t)5u << 32 | 10u));

    /* extend16: sweep true times across boundaries and ages */
    const uint64_t bases[] = { 0u, 65530u, 0xFFFFFFF0u, ((uint64_t)7u << 32) - 3u,
                               0x123456789ABCull };
    unsigned bad = 0u;
    for (unsigned b = 0; b < sizeof bases / sizeof bases[0]; b++) {
        for (uint64_t t = bases[b]; t < bases[b] + 70000u; t += 7u) {
            uint16_t cap = (uint16_t)t;
            const uint32_t ages[] = { 0u, 1u, 8u, 1000u, 65535u };
            for (unsigned a = 0; a < 5u; a++) {
                if (timecalc_extend16(t + ages[a], cap) != t) {
                    bad++;
                }
            }
        }
    }
    CHECK(bad == 0u);
    /* one tick too old: aliased by exactly 65536 (documented limit) */
    CHECK(timecalc_extend16(1000u + 65536u, (uint16_t)1000u) == 1000u + 65536u);

    /* arm: future edge as is; due, overdue or within the margin -> now + margin, late */
    bool late = false;
    CHECK(timecalc_arm(5000u, 1000u, 32u, &late) == 5000u && !late);
    CHECK(timecalc_arm(1031u, 1000u, 32u, &late) == 1032u && late);
    CHECK(timecalc_arm(1032u, 1000u, 32u, &late) == 1032u && !late);
    CHECK(timecalc_arm(900u, 1000u, 32u, &late) == 1032u && late);
    CHECK(timecalc_arm(100u, 0xFFFFFFF0u, 32u, &late) == 100u && !late); /* across the wrap */
    CHECK(timecalc_arm(5u, 0xFFFFFFF0u, 32u, &late) == 16u && late);     /* 21 ahead < 32 */
    CHECK(timecalc_arm(0xFFFFFFF0u, 5u, 32u, &late) == 37u && late);
    /* missed compare: counter read after the CCR write at or past it and no match flag */
    CHECK(!timecalc_missed(1064u, 1063u, false));     /* still ahead: the match will come */
    CHECK(timecalc_missed(1064u, 1064u, false));      /* at it, no flag: the write was late */
    CHECK(timecalc_missed(1064u, 5000u, false));
    CHECK(!timecalc_missed(1064u, 1064u, true));      /* matched after the write */
    CHECK(!timecalc_missed(1064u, 5000u, true));
    CHECK(timecalc_missed(0xFFFFFFF0u, 3u, false));   /* past it across the wrap */
    CHECK(!timecalc_missed(3u, 0xFFFFFFF0u, false));  /* ahead across the wrap */

    /* since: an edge captured just before the epoch was latched is stamped at the run's
     * start, never 2^64 - 5 ticks later; at and after the epoch the plain difference. */
    const uint64_t epoch = ((uint64_t)3u << 32) + 17u;
    CHECK(timecalc_since(epoch - 5u, epoch) == 0u);
    CHECK(timecalc_since(epoch, epoch) == 0u);
    CHECK(timecalc_since(epoch + 8400u, epoch) == 8400u);
    CHECK(timecalc_since(0u, epoch) == 0u);

    /* toggles: unequal phases from either level, 1-tick phases, a start far from 0 */
    CHECK(toggles_bad(4000u, 2000u, 0u, 123u) == 0u);
    CHECK(toggles_bad(4000u, 2000u, 1u, 123u) == 0u);
    CHECK(toggles_bad(1u, 1u, 0u, 0u) == 0u);
    CHECK(toggles_bad(1u, 7u, 1u, ((uint64_t)5u << 40) + 3u) == 0u);
    CHECK(toggles_bad(200u, 200u, 0u, 999u) == 0u);
    return check_report("test_hal_timecalc");
}
