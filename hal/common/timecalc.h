/* Time-base arithmetic shared by the timer drivers and QEMU's line source (pure:
 * unit-tested in hal/tests).
 *
 * The 64-bit time base is TIM2's 32-bit count plus a software high word incremented by its
 * overflow interrupt; TIM3/TIM4 (16 bit, for capture) and TIM5 (32 bit, for pulses) run
 * synchronised to it, so their counts equal its low 16 / 32 bits. */
#ifndef WSP_HAL_COMMON_TIMECALC_H
#define WSP_HAL_COMMON_TIMECALC_H

#include <stdbool.h>
#include <stdint.h>

/* 64-bit time from the high word, the counter and the overflow flag read after it (with the
 * overflow interrupt held off). A pending overflow belongs to this reading only if the
 * counter has already wrapped, i.e. reads small. */
static inline uint64_t timecalc_extend32(uint32_t high, uint32_t count, bool overflow_pending)
{
    if (overflow_pending && count < 0x80000000u) {
        high++;
    }
    return ((uint64_t)high << 32) | count;
}

/* 64-bit time of a 16-bit capture taken from a counter that equals the low 16 bits of the
 * time base, given the time base `now` read after the capture. Exact while the capture is
 * less than 65536 ticks old. */
static inline uint64_t timecalc_extend16(uint64_t now, uint16_t capture)
{
    return now - (uint16_t)((uint16_t)now - capture);
}

/* Ticks from `epoch` to `t`, 0 for a t before the epoch: an edge captured while a run's
 * epoch was being latched belongs to the run's start, not 2^64 ticks later. */
static inline uint64_t timecalc_since(uint64_t t, uint64_t epoch)
{
    return t > epoch ? t - epoch : 0u;
}

/* A square wave that is `level` (0 or 1) until its next change at `*next`, then high for
 * `high` and low for `low` (both >= 1), taken up to `now` (>= *next) in closed form: returns
 * the number of changes at or before now (>= 1), leaves *next at the first change after
 * now, *level at the level then and *last at the time of the last change. One 64-bit
 * division, and only when more than a whole period has passed. */
static inline uint64_t timecalc_toggles(uint64_t *next, uint32_t *level, uint64_t high,
                                        uint64_t low, uint64_t now, uint64_t *last)
{
    uint64_t period = high + low;
    uint64_t first = *level ? low : high;   /* the phase the next change starts */
    uint64_t d = now - *next;
    uint64_t full = d < period ? 0u : d / period;
    uint64_t rem = d - full * period;
    uint64_t n = 2u * full + 1u + (rem >= first ? 1u : 0u);
    *next += full * period + (rem >= first ? period : first);
    *level ^= (uint32_t)(n & 1u);
    *last = *next - (*level ? high : low);
    return n;
}

/* Compare value to arm for an edge due at `due` (low 32 bits of the time base) when the
 * counter reads `count`: the edge itself, or count + margin if it is already (nearly) due
 * (*late is set then). Edges must be less than 2^31 ticks ahead. */
static inline uint32_t timecalc_arm(uint32_t due, uint32_t count, uint32_t margin, bool *late)
{
    if ((int32_t)(due - count) < (int32_t)margin) {
        *late = true;
        return count + margin;
    }
    *late = false;
    return due;
}

/* Whether an armed compare `ccr` was missed: the counter, read again after the CCR write, is
 * at or past it (`count`) and the channel's match flag is not set, so the write landed after
 * the counter went by and the match would only come 2^32 ticks later. A match flag set means
 * the match happened (after the write): not missed. */
static inline bool timecalc_missed(uint32_t ccr, uint32_t count, bool matched)
{
    return (int32_t)(count - ccr) >= 0 && !matched;
}

#endif
