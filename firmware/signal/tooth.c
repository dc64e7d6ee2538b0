/* Tooth engine; conventions and contract in firmware/signal/tooth.h.
 *
 * Scaled units. Every output works in "2N-scaled" angle units: angle * 2N (N = its effective
 * tooth count). In those units a half-tooth is exactly 2^32 long and channel B's quarter-tooth
 * lag is exactly 2^31, so all boundary positions and distances are exact integers. Only the
 * fraction of a revolution matters for the level (2N half-teeth per revolution is even): the
 * scaled position within the revolution is 2N times the angle's low word, its high word the
 * half-tooth and its low word the fraction of that half-tooth. A step never exceeds half a
 * revolution, so its scaled advance D = 2N * |angle advance| fits 64 bits, and the step crosses
 * as many boundaries as the high word of (start fraction + D), the fraction measured up from
 * the half-tooth's start forwards and down from its end backwards: one 32x32->64 multiply-
 * accumulate.
 *
 * Windows. Most steps at 10 kHz cross nothing. Each output keeps the range of raw angles that
 * stay inside its current half-tooth (set_window); a step whose new angles all lie inside
 * their outputs' windows costs a 64-bit subtraction and comparison per output. Only outputs
 * outside their window are looked at; a fault change empties the window so that the next step
 * looks at the output. Around a healthy output's window lies its reach (set_plain): a step
 * from the window's angle to one within reach crosses one boundary at most, and the same
 * subtraction tells, for the cost of an addition and a comparison, whether it ends there.
 *
 * Timing. A boundary at scaled distance x from the step-start angle is crossed at
 *     t0 + x * dt / D   (linear interpolation in the step).
 * The Cortex-M4F divides 64-bit integers in a library call of a hundred instructions or more
 * but single-precision floats in one, so this is done in float: k = dt / D once per output and
 * step, then per edge offset = x * k, rounded by adding 0.5 and truncating. x is the exact
 * 32-bit distance to the step's first boundary plus a whole number of half-teeth (a multiple
 * of 2^32, exact in float), so every operand is a rounding of an exact quantity of the same
 * sign and the error is relative to the offset itself: the bound in tooth.h. Only + - * / and
 * conversions between float and 32-bit integers appear, which IEEE 754 rounds the same way on
 * every target (built with -ffp-contract=off): host and MCU emit identical ticks.
 *
 * Three ways through a step, the same edges and output states whichever is taken. The near way,
 * the usual one: every output that leaves its window has no fault change waiting and ends within
 * reach, and the caller has room for an edge per output. near_step() then takes each such output
 * once, updating it in place and inserting its edge, if any, among the step's others (sorted by
 * insertion: next to nothing for so few); with channel A only, near_step_a() unrolled over the
 * axles, asking each output its way, or near_step_plain() when the scan found every such output
 * plain (no LEAVE_SLOW bit), without asking; an output with missing teeth the only fault in
 * force takes the healthy output's way, which swallows its boundary where the level stays
 * (near_output(): only a rising edge can be swallowed); one with jitter or a drive fault has its
 * one boundary filtered and moved there (near_faulted(): jitter moves it, a drive fault has none),
 * so a faulted step costs about what a healthy one does; so does an output whose previous edge
 * lies past the step's end (set_plain(): late). Each of these runs apart from tooth_step(), whose
 * step without an edge then keeps its few registers. Else the direct way, when those outputs
 * cross up to DIRECT_MAX boundaries in all, counting a transition edge for each fault change
 * that flips its output's level: run_direct() checks that first, changing nothing, then does
 * the same with an output's edges in turn (a fault change applied first, its transition edge
 * the output's first, at the step start or its previous edge + 1). Else (many edges, where
 * insertion would cost the square of their number) plan()
 * bounds the step's edges against the caller's capacity, then run_merged() lets each output's
 * sweep yield its edges one at a time and takes the earliest pending one next. Both sort by tick,
 * the lower output first on a tie. */
#include "firmware/signal/tooth.h"

#define PHASE_B 0x80000000u        /* channel B lag: a quarter tooth, scaled units */
#define HALF_TOOTH_F 4294967296.0f /* one half-tooth, scaled units (2^32, exact in float) */
#define SEED_FOR_ZERO 0x9E3779B9u  /* xorshift32 must never hold 0 */
#define DIRECT_MAX 8u              /* most edges a direct step takes (sorted by insertion) */
#define INDIRECT (-1)              /* run_direct(): the step takes the merged way */
#define LEAVE_FAR 0x80000000u      /* tooth_step(): not the near way (bits 0..7: outputs) */
#define LEAVE_SLOW 0x100u          /* tooth_step(): an output not NEAR_PLAIN left its window */
#define LEAVE_OUTPUTS 0xFFu        /* tooth_step(): the outputs' bits */
/* struct tooth_output's near: how a near step takes the output */
#define NEAR_FAULTED 0u /* near_faulted(): jitter or a drive fault in force, or a change waiting */
#define NEAR_PLAIN 1u   /* near_output(): no fault, every boundary an edge */
#define NEAR_GAPS 2u    /* near_output() with missing teeth the only fault */

/* The steps with edges run in functions of their own, so that the common step without any
 * keeps its few registers; an output's near step is inline in each of them (GCC's -O2 for the
 * host would call it) (code-generation hints only: C11 does not need them). */
#if defined(__GNUC__)
#define NOINLINE __attribute__((noinline))
#define INLINE __attribute__((always_inline)) inline
#define UNROLL_AXLES _Pragma("GCC unroll 4") /* TOOTH_MAX_AXLES */
/* an axle count, most likely TOOTH_MAX_AXLES (a car's four): the switches test that first */
#define AXLES_LIKELY_ALL(n) __builtin_expect((long)(n), (long)TOOTH_MAX_AXLES)
#else
#define NOINLINE
#define INLINE inline
#define UNROLL_AXLES
#define AXLES_LIKELY_ALL(n) (n)
#endif

/* tooth_step's channel-A scan and kept angles are switches over 1..4 axles, and
 * near_step_a() and near_step_plain() are unrolled over 4. */
_Static_assert(TOOTH_MAX_AXLES == 4u, "tooth_step: the axle switches and the unroll list 4 axles");
_Static_assert(TOOTH_MAX_STEP_TICKS == (uint64_t)1 << 24, "tooth_step: the time check's shift");

/* An output outside its window in a step that takes the merged way. */
struct planned {
    uint32_t mag;   /* |angle advance| of its axle, <= 2^31 */
    uint32_t d0;    /* the step's boundaries lie at scaled distances d0 + m * 2^32 */
    uint32_t m;     /*   from the start angle, m counting up from this value */
    uint32_t left;  /* boundaries crossed that are edges (none under a drive fault) */
    uint32_t frac1; /* fraction of its half-tooth the step ends at, for the new window */
    uint8_t o;      /* output */
    bool back;      /* the axle turns backwards */
};

/* The outputs a merged step attends to, in output order. */
struct plan {
    uint32_t count;
    struct planned s[TOOTH_MAX_OUTPUTS];
};

/* An output's progress through the step's boundaries when edges are merged one at a time. */
struct sweep {
    const struct planned *pl;
    uint64_t tick;   /* the pending edge */
    uint64_t next;   /* earliest tick the output's next edge may take */
    float k;         /* ticks per scaled unit this step, dt / D */
    uint32_t m;      /* of the next boundary to visit */
    uint32_t left;   /* boundaries still to visit */
    uint32_t kl;     /* half-tooth reached (walked for missing teeth only) */
    uint32_t edges;  /* edges emitted so far, */
    uint32_t turned; /*   the angle-driven ones */
    uint8_t level;   /* the output's level once the pending edge is out */
    bool transition; /* the pending edge is the fault transition at the step start */
};

static bool active(const struct tooth_config *c, uint32_t o)
{
    return o < 2u * c->axles && ((o & 1u) == 0u || c->channel_b);
}

static uint32_t phase_of(uint32_t o)
{
    return (o & 1u) ? PHASE_B : 0u;
}

/* Half-tooth 0..2N-1 containing an angle, from its fraction of a revolution (the low word). */
static uint32_t locate(uint32_t rev_frac, uint32_t two_n, uint32_t phase)
{
    /* scaled position within the revolution, less B's lag (which wraps below zero in B's
     * last half-tooth of the previous revolution: the high word is then all ones) */
    uint32_t k = (uint32_t)(((uint64_t)two_n * rev_frac - phase) >> 32);
    return phase == 0u || k < two_n ? k : two_n - 1u; /* no lag: k < two_n already */
}

/* Effective tooth count n: 2N and r = floor((2^32 - 1) / 2N) for the windows (set_plain()
 * must follow: the reach depends on r). */
static void set_teeth(struct tooth_output *out, uint32_t n)
{
    out->two_n = 2u * n;
    out->two_n_f = (float)out->two_n;
    out->r = 0xFFFFFFFFu / out->two_n;
}

/* The angles around `angle` (at fraction `frac` of its half-tooth) that stay inside that
 * half-tooth, conservatively: r under-estimates the raw units per scaled unit, so the window
 * down = floor(frac * r / 2^32) below and r - 2 - down above lies inside the half-tooth
 * [b_k, b_k+1) (r - 2 - down <= floor((2^32 - 1 - frac) * r / 2^32), as the two floors add up
 * to at least r - 2), and a step ending inside crosses no boundary and (the window being under
 * half a revolution) is within range. The angle itself is at most r - 1 above win_lo. */
static uint64_t window_lo(const struct tooth_output *out, int64_t angle, uint32_t frac)
{
    return (uint64_t)angle - (uint32_t)(((uint64_t)frac * out->r) >> 32);
}

static void set_window(struct tooth_output *out, int64_t angle, uint32_t frac)
{
    out->win_lo = window_lo(out, angle, frac);
    out->win_len = out->r - 1u;
}

/* Whether every boundary of the output is an edge, which way a near step takes it (tooth.h,
 * near), and with it the reach of its windows. `end` is the tick the output's state is at (the
 * end of the last step, or of the one being taken): an output whose next edge may not come
 * before end + 2 (next_min > end + 1: jitter just cleared, or boundaries less than a tick
 * apart) is late and takes the faulted way until its next edge there finds it on time
 * (near_faulted()), so that the healthy way's edges are at or after next_min with no 64-bit
 * comparison (near_output()). The reach:
 * the angles at most r below win_lo or less than 2r - 1 above it. From the angle a window was
 * made for (win_lo .. win_lo + r - 1, in half-tooth k) a step to one of them moves less than
 * 2r (< TOOTH_MAX_STEP_ANGLE once 2N >= 4) and stays in half-teeth k-1 .. k+1 (r is less than
 * a half-tooth), so it crosses one boundary at most, whatever fault is in force. 0: none (a
 * fault change waits: the step applying it takes the merged way; or N = 1). */
static void set_plain(struct tooth_output *out, uint32_t o, uint64_t end)
{
    const struct tooth_fault *f = &out->fault;
    const bool angle_only = !out->changed && f->drive == TOOTH_DRIVE_NORMAL &&
                            f->jitter_ticks == 0u && out->next_min <= end + 1u;
    out->near = angle_only ? (f->missing_count == 0u ? NEAR_PLAIN : NEAR_GAPS) : NEAR_FAULTED;
    out->leave_bit = out->near == NEAR_PLAIN ? 1u << o : (1u << o) | LEAVE_SLOW;
    out->reach = !out->changed && out->two_n >= 4u ? 3u * out->r - 1u : 0u;
}

/* In the window: one modular 64-bit subtraction (right across an int64 wrap too). */
static bool inside(const struct tooth_output *out, int64_t angle)
{
    return (uint64_t)angle - out->win_lo < out->win_len;
}

/* inside() for tooth_step's scan: outside the window, the output's leave_bit is set in *leave,
 * and LEAVE_FAR too unless the angle is within the window's reach (below win_lo wraps to just
 * under 2^64: adding r brings the whole reach to 0 .. 3r - 2; an unhealthy output has no
 * reach). */
static void outside(const struct tooth_output *out, int64_t angle, uint32_t *leave)
{
    const uint64_t d = (uint64_t)angle - out->win_lo;
    if (d >= out->win_len) {
        *leave |= out->leave_bit;
        if (d + out->r >= out->reach) {
            *leave |= LEAVE_FAR;
        }
    }
}

/* The two's-complement advance of an angle in a step (right for any |advance| <= 2^31, even
 * across an int64 wrap, which the level, periodic in 2^32, does not notice) as its magnitude
 * and direction; false when it moved more than TOOTH_MAX_STEP_ANGLE. Backwards, fractions of
 * half-teeth are measured down from the top (their complement, flip = all ones), so that
 * either way the step adds mag * 2N to them. */
static bool motion(int64_t a0, int64_t a1, uint32_t *mag, uint32_t *flip)
{
    const uint64_t adv = (uint64_t)a1 - (uint64_t)a0;
    *flip = 0u - (uint32_t)(adv >> 63);
    *mag = ((uint32_t)adv ^ *flip) - *flip;
    return adv + TOOTH_MAX_STEP_ANGLE <= 2u * TOOTH_MAX_STEP_ANGLE;
}

/* motion() for a step within reach (set_plain()): the advance is less than 2r <= 2^31 - 2 in
 * magnitude, so its low word holds it, sign and all. */
static void near_motion(int64_t a0, int64_t a1, uint32_t *mag, uint32_t *flip)
{
    const uint32_t adv = (uint32_t)a1 - (uint32_t)a0;
    *flip = 0u - (adv >> 31);
    *mag = (adv ^ *flip) - *flip;
}

/* The boundaries output o crosses in a step from angle a0 by mag (see motion()). */
struct span {
    uint32_t cross; /* how many */
    uint32_t d0;    /* they lie at scaled distances d0 + m * 2^32 from the start angle, */
    uint32_t m;     /*   m counting up from this value */
    uint32_t frac1; /* fraction of its half-tooth the step ends at */
};

static struct span span_of(const struct tooth_output *out, uint32_t o, int64_t a0, uint32_t mag,
                           uint32_t flip)
{
    const uint32_t frac0 = out->two_n * (uint32_t)a0 - phase_of(o); /* low word, scaled */
    const uint64_t to = (uint64_t)out->two_n * mag + (frac0 ^ flip);
    struct span s;
    s.cross = (uint32_t)(to >> 32);
    s.frac1 = (uint32_t)to ^ flip;
    /* forwards the first boundary is the next half-tooth's start (2^32 away when the step
     * starts on one), backwards the start of the step's own half-tooth */
    s.d0 = flip != 0u ? frac0 : 0u - frac0;
    s.m = (flip == 0u && frac0 == 0u) ? 1u : 0u;
    return s;
}

/* Level of half-tooth kl for an output with missing teeth (missing_count != 0). */
static uint8_t gap_level(const struct tooth_fault *f, uint32_t kl, uint32_t teeth)
{
    if ((kl & 1u) != 0u) {
        return 0u;
    }
    uint32_t t = kl >> 1;
    uint32_t rel = t >= f->missing_first ? t - f->missing_first : t + teeth - f->missing_first;
    if (rel < f->missing_count) {
        return 0u;
    }
    return 1u;
}

/* Level of half-tooth kl for an output driven from the angle. */
static uint8_t angle_level(const struct tooth_fault *f, uint32_t kl, uint32_t teeth)
{
    if (f->missing_count != 0u) {
        return gap_level(f, kl, teeth);
    }
    if ((kl & 1u) != 0u) {
        return 0u;
    }
    return 1u;
}

static uint8_t target_level(const struct tooth_fault *f, uint32_t kl, uint32_t teeth)
{
    switch (f->drive) {
    case TOOTH_DRIVE_STUCK_HIGH:
        return 1u;
    case TOOTH_DRIVE_OPEN:
    case TOOTH_DRIVE_STUCK_LOW:
        return 0u;
    case TOOTH_DRIVE_NORMAL:
    default:
        return angle_level(f, kl, teeth);
    }
}

/* A fault change is due to flip output o's level at the start of a step from angle a0. */
static bool transition_due(const struct tooth_output *out, uint32_t o, uint32_t a0)
{
    return out->changed &&
           target_level(&out->fault, locate(a0, out->two_n, phase_of(o)), out->two_n >> 1) !=
               out->level;
}

static uint32_t xorshift32(uint32_t *s)
{
    uint32_t x = *s;
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    *s = x;
    return x;
}

/* Nominal tick offset from the step start of the boundary at scaled distance x (as a float):
 * the crossing rounded to the nearest tick and, as the crossing itself, not past the step's
 * end dtf (the step's length as a float, exact as dt <= TOOTH_MAX_STEP_TICKS: clamping before
 * the truncation gives the clamped truncation, as it is monotonic and dtf an integer). */
static uint32_t crossing_at(float x, float k, float dtf)
{
    const float y = x * k + 0.5f;
    return (uint32_t)(y < dtf ? y : dtf);
}

/* The same for boundary d0 + m * 2^32 (the product exact in float). */
static uint32_t crossing(uint32_t d0, uint32_t m, float k, uint32_t dt)
{
    return crossing_at((float)d0 + (float)m * HALF_TOOTH_F, k, (float)dt);
}

/* Output o's counters and state after a step ending at `end` that emitted `edges` edges,
 * `turned` of them angle-driven, ending at `level` with the last edge just before `next`. */
static void record(struct tooth_output *out, uint32_t o, bool back, uint8_t level,
                   uint32_t edges, uint32_t turned, uint64_t next, uint64_t end)
{
    out->level = level;
    if (back) {
        out->down += 2u * (uint64_t)turned;
    } else {
        out->up += 2u * (uint64_t)turned;
    }
    out->up += edges - turned;
    out->down += edges - turned;
    out->next_min = next;
    if (next > end + 1u) { /* late (set_plain()): its edges were pushed past the step's end */
        set_plain(out, o, end);
    }
}

/* Edge (t, o, level) into the n sorted edges[], after those not later (stable: ties stay in
 * output order, as the outputs come in order); the new number of edges. A step's edges lie
 * within 2^31 ticks of each other (from its start to at most its length, the jitter and the
 * previous edges' + 1 past it: 2^24, 2^24 and a few thousand ticks), so the sign of their low
 * words' difference orders them. */
static uint32_t insert(struct tooth_edge *edges, uint32_t n, uint64_t t, uint32_t o,
                       uint8_t level)
{
    struct tooth_edge *p = edges + n;
    for (; p != edges && (int32_t)((uint32_t)t - (uint32_t)p[-1].tick) < 0; p--) {
        p[0] = p[-1];
    }
    p->tick = t;
    p->output = (uint8_t)o;
    p->level = level;
    return n + 1u;
}

/* The half-tooth after kl (of 2N) turning forwards, or before it turning backwards. */
static uint32_t next_half(uint32_t kl, uint32_t two_n, bool back)
{
    if (!back) {
        return (kl + 1u == two_n) ? 0u : kl + 1u;
    }
    return (kl == 0u ? two_n : kl) - 1u;
}

/* Final tick of an angle-driven edge `off` ticks after t0 (its nominal tick): jitter, then
 * never before the step start nor before `next` (the output's previous edge + 1, or later). */
static uint64_t place(struct tooth_output *out, uint64_t t0, uint32_t off, uint64_t next)
{
    uint64_t t = t0 + off;
    const uint32_t j = out->fault.jitter_ticks;
    if (j != 0u) {
        /* multiply-high maps the 32-bit draw onto 0..2J without a division (2J + 1 < 2^32) */
        const uint32_t u = (uint32_t)(((uint64_t)xorshift32(&out->rng) * (2u * j + 1u)) >> 32);
        if (u >= j) {
            t += u - j;
        } else {
            const uint32_t back = j - u;
            t = off > back ? t - back : t0;
        }
    }
    return t < next ? next : t;
}

/* Output o of a near step (see near_output()) with a fault in force, or late (set_plain()),
 * from e->angle to a1 in a step dt ticks long: its new window and its one boundary, if any, as
 * run_direct() would emit it: a drive fault has no edge, missing teeth swallow it where the
 * level stays, jitter moves it, and none comes before next_min; inserted among the n edges[];
 * their new number. Apart, so that the healthy outputs' way keeps its registers. */
static NOINLINE uint32_t near_faulted(struct tooth_engine *e, uint32_t o, const int64_t *a1p,
                                      float dtf, struct tooth_edge *edges, uint32_t n)
{
    struct tooth_output *out = &e->out[o];
    const int64_t a0 = e->angle[o >> 1], a1 = *a1p;
    uint32_t mag, flip;
    near_motion(a0, a1, &mag, &flip); /* within reach */
    const struct span sp = span_of(out, o, a0, mag, flip);
    out->win_lo = window_lo(out, a1, sp.frac1); /* win_len is r - 1: no change waiting */
    const struct tooth_fault *f = &out->fault;
    if (sp.cross == 0u || f->drive != TOOTH_DRIVE_NORMAL) {
        return n;
    }
    const bool back = flip != 0u;
    uint8_t level = out->level ^ 1u;
    if (f->missing_count != 0u) {
        const uint32_t two_n = out->two_n;
        level = angle_level(f, next_half(locate((uint32_t)a0, two_n, phase_of(o)), two_n, back),
                            two_n >> 1);
        if (level == out->level) {
            return n;
        }
    }
    const uint64_t t0 = e->tick;
    const float k = dtf / (out->two_n_f * (float)mag);
    const float x = sp.m != 0u ? HALF_TOOTH_F : (float)sp.d0;
    const uint64_t t = place(out, t0, crossing_at(x, k, dtf), out->next_min);
    if (back) {
        out->down += 2u;
    } else {
        out->up += 2u;
    }
    out->level = level;
    out->next_min = t + 1u;
    if (f->jitter_ticks == 0u) {
        set_plain(out, o, t0 + (uint32_t)dtf); /* no fault: a late output back on the healthy way */
    }
    return insert(edges, n, t, o, level);
}

/* Output o of a near step (see near_step()) from a0 to a1, healthy or (gaps) with missing
 * teeth its only fault in force: its new window and, if it crosses its one boundary and that
 * changes the level, its edge inserted among the n edges[] and its counters; their number.
 * With missing teeth the level only stays where it is 0: at 1 the output is in the high half
 * of a tooth that is there, and every boundary out of it falls; at 0 the half-tooth the step
 * ends in (the one after the start's, as the step crosses one boundary) gives the level. */
static INLINE uint32_t near_output(struct tooth_output *out, uint32_t o, int64_t a0, int64_t a1,
                                   const uint64_t *t0, float dtf, struct tooth_edge *edges,
                                   uint32_t n, bool gaps)
{
    uint32_t mag, flip;
    near_motion(a0, a1, &mag, &flip);
    const struct span sp = span_of(out, o, a0, mag, flip);
    out->win_lo = window_lo(out, a1, sp.frac1); /* no change waiting: win_len is r - 1 */
    if (sp.cross == 0u) {
        return n;
    }
    if (gaps && out->level == 0u &&
        gap_level(&out->fault, locate((uint32_t)a1, out->two_n, phase_of(o)),
                  out->two_n >> 1) == 0u) {
        return n; /* into or out of a missing tooth's high half */
    }
    if (flip != 0u) {
        out->down += 2u;
    } else {
        out->up += 2u;
    }
    const float k = dtf / (out->two_n_f * (float)mag);
    /* crossing(d0, m): m = 1 only from a boundary forwards, where d0 = 0 */
    const float x = sp.m != 0u ? HALF_TOOTH_F : (float)sp.d0;
    const uint32_t off = crossing_at(x, k, dtf);
    uint64_t t = *t0 + off;
    if (off == 0u && out->next_min > *t0) {
        t = out->next_min; /* t0 + 1 at most (set_plain()): later offsets are past it */
    }
    out->level ^= 1u; /* an edge: the level flips */
    out->next_min = t + 1u;
    return insert(edges, n, t, o, out->level);
}

/* A near step (see above) from e->angle to angle[], dtf ticks long (the step's length as a
 * float, exact as dt <= TOOTH_MAX_STEP_TICKS), the outputs outside their windows bit o of
 * `leave` (within reach, room for one edge each): its edges in edges[] and their number. */
static NOINLINE int near_step(struct tooth_engine *e, const int64_t *angle,
                              struct tooth_edge *edges, uint32_t leave, float dtf)
{
    uint32_t n = 0u;
    for (uint32_t o = 0u; leave != 0u; o++, leave >>= 1) {
        if ((leave & 1u) != 0u) {
            struct tooth_output *out = &e->out[o];
            const int64_t a0 = e->angle[o >> 1], a1 = angle[o >> 1];
            if (out->near == NEAR_PLAIN) {
                n = near_output(out, o, a0, a1, &e->tick, dtf, edges, n, false);
            } else if (out->near == NEAR_GAPS) {
                n = near_output(out, o, a0, a1, &e->tick, dtf, edges, n, true);
            } else {
                n = near_faulted(e, o, &angle[o >> 1], dtf, edges, n);
            }
        }
    }
    return (int)n;
}

/* near_step() with channel A only, unrolled over the axles: each output's fields and angles at
 * fixed offsets. plain: every output in `leave` is known NEAR_PLAIN, so none is asked its way
 * (near_step_plain()); else each takes its own (near_step_a()). */
static INLINE int near_step_a_body(struct tooth_engine *e, const int64_t *angle,
                                   struct tooth_edge *edges, uint32_t leave, float dtf,
                                   const bool plain)
{
    uint32_t n = 0u;
    UNROLL_AXLES
    for (uint32_t a = 0u; a < TOOTH_MAX_AXLES; a++) {
        if ((leave & (1u << (2u * a))) != 0u) {
            struct tooth_output *out = &e->out[2u * a];
            if (plain || out->near == NEAR_PLAIN) {
                n = near_output(out, 2u * a, e->angle[a], angle[a], &e->tick, dtf, edges, n, false);
            } else if (out->near == NEAR_GAPS) {
                n = near_output(out, 2u * a, e->angle[a], angle[a], &e->tick, dtf, edges, n, true);
            } else {
                n = near_faulted(e, 2u * a, &angle[a], dtf, edges, n);
            }
        }
    }
    return (int)n;
}

static NOINLINE int near_step_a(struct tooth_engine *e, const int64_t *angle,
                                struct tooth_edge *edges, uint32_t leave, float dtf)
{
    return near_step_a_body(e, angle, edges, leave, dtf, false);
}

static NOINLINE int near_step_plain(struct tooth_engine *e, const int64_t *angle,
                                    struct tooth_edge *edges, uint32_t leave, float dtf)
{
    return near_step_a_body(e, angle, edges, leave, dtf, true);
}

/* The edges of a direct step's output with missing teeth or jitter in force, drive normal (see
 * run_direct()): each boundary of sp that changes the level (missing teeth swallow some) at its
 * crossing, jittered, inserted among the *n sorted edges[]; *next and *level follow the output,
 * from its own. Returns the number of edges. */
static uint32_t faulted_edges(struct tooth_output *out, uint32_t o, uint32_t a0,
                              const struct span *sp, bool back, float k, uint64_t t0, uint32_t dt,
                              uint64_t *next, uint8_t *level, struct tooth_edge *edges,
                              uint32_t *n)
{
    const uint32_t two_n = out->two_n;
    uint32_t kl = locate(a0, two_n, phase_of(o)); /* half-tooth reached */
    uint32_t emitted = 0u;
    for (uint32_t j = 0u; j < sp->cross; j++) {
        if (out->fault.missing_count == 0u) {
            *level ^= 1u; /* every boundary flips the level */
        } else {
            kl = next_half(kl, two_n, back);
            const uint8_t lv = angle_level(&out->fault, kl, two_n >> 1);
            if (lv == *level) {
                continue;
            }
            *level = lv;
        }
        const uint64_t t = place(out, t0, crossing(sp->d0, sp->m + j, k, dt), *next);
        *next = t + 1u;
        *n = insert(edges, *n, t, o, *level);
        emitted++;
    }
    return emitted;
}

/* Output o's fault change waiting, applied in a step ending at `end`: its open flag and its
 * way (the window and the transition edge are the caller's). */
static void apply_change(struct tooth_engine *e, struct tooth_output *out, uint32_t o,
                         uint64_t end)
{
    out->changed = false;
    out->open = out->fault.drive == TOOTH_DRIVE_OPEN;
    e->open_mask = out->open ? e->open_mask | (1u << o) : e->open_mask & ~(1u << o);
    set_plain(out, o, end);
}

/* A direct step (see above) from e->angle to angle[] ending at `tick`, the outputs outside
 * their windows bit o of `leave`: its edges in edges[] and their number, or INDIRECT with the
 * engine unchanged. */
static int run_direct(struct tooth_engine *e, const int64_t *angle, uint64_t tick,
                      struct tooth_edge *edges, size_t capacity, uint32_t leave)
{
    /* first, changing nothing: in range, within room (counting crossings, missing teeth may
     * swallow some, and the transitions of the fault changes waiting)? */
    const uint32_t room = capacity < DIRECT_MAX ? (uint32_t)capacity : DIRECT_MAX;
    uint32_t need = 0u, due = 0u; /* due: bit o, output o's change flips its level */
    for (uint32_t o = 0u; o < TOOTH_MAX_OUTPUTS; o++) {
        if ((leave & (1u << o)) == 0u) {
            continue;
        }
        const struct tooth_output *out = &e->out[o];
        const int64_t a0 = e->angle[o >> 1];
        uint32_t mag, flip;
        if (!motion(a0, angle[o >> 1], &mag, &flip)) {
            return INDIRECT;
        }
        need += out->fault.drive == TOOTH_DRIVE_NORMAL ? span_of(out, o, a0, mag, flip).cross : 0u;
        if (transition_due(out, o, (uint32_t)a0)) {
            due |= 1u << o;
            need++;
        }
    }
    if (need > room) {
        return INDIRECT;
    }
    /* then each output in turn, its edges inserted among the others' */
    const uint64_t t0 = e->tick;
    const uint32_t dt = (uint32_t)(tick - t0); /* <= TOOTH_MAX_STEP_TICKS, exact in float */
    uint32_t n = 0u;
    for (uint32_t o = 0u; o < TOOTH_MAX_OUTPUTS; o++) {
        if ((leave & (1u << o)) == 0u) {
            continue;
        }
        struct tooth_output *out = &e->out[o];
        const int64_t a0 = e->angle[o >> 1], a1 = angle[o >> 1];
        uint32_t mag, flip;
        (void)motion(a0, a1, &mag, &flip);
        const struct span sp = span_of(out, o, a0, mag, flip);
        uint64_t next = out->next_min; /* edges are at or after t0 anyway */
        uint8_t level = out->level;
        uint32_t turns = 0u; /* the transition edge, if any */
        if (out->changed) {
            apply_change(e, out, o, tick);
            set_window(out, a1, sp.frac1);
            if ((due & (1u << o)) != 0u) {
                const uint64_t t = next > t0 ? next : t0; /* before the step's others */
                next = t + 1u;
                level ^= 1u;
                n = insert(edges, n, t, o, level);
                turns = 1u;
            }
        } else {
            out->win_lo = window_lo(out, a1, sp.frac1); /* win_len is r - 1 already */
        }
        if (sp.cross == 0u || out->fault.drive != TOOTH_DRIVE_NORMAL) {
            if (turns != 0u) {
                record(out, o, flip != 0u, level, 1u, 0u, next, tick);
            }
            continue; /* a drive fault: no edges but the transition */
        }
        const float k = (float)dt / (out->two_n_f * (float)mag);
        uint32_t emitted = sp.cross;
        if (out->near == NEAR_PLAIN) {
            for (uint32_t j = 0u; j < sp.cross; j++) {
                uint64_t t = t0 + crossing(sp.d0, sp.m + j, k, dt);
                t = t < next ? next : t;
                next = t + 1u;
                level ^= 1u; /* every boundary of a healthy output is an edge */
                n = insert(edges, n, t, o, level);
            }
        } else {
            emitted = faulted_edges(out, o, (uint32_t)a0, &sp, flip != 0u, k, t0, dt, &next,
                                    &level, edges, &n);
        }
        if (emitted + turns != 0u) {
            record(out, o, flip != 0u, level, emitted + turns, emitted, next, tick);
        }
    }
    return (int)n;
}

/* The outputs outside their windows in a step from e->angle to angle[]; returns the edge
 * bound or an error. Reads the engine only. */
static int plan(const struct tooth_engine *e, const int64_t *angle, struct plan *p)
{
    const uint32_t stride = e->cfg.channel_b ? 1u : 2u;
    int need = 0;
    uint32_t n = 0u;
    for (uint32_t o = 0u; o < 2u * e->cfg.axles; o += stride) {
        const struct tooth_output *out = &e->out[o];
        const int64_t a1 = angle[o >> 1];
        if (inside(out, a1)) {
            continue;
        }
        const int64_t a0 = e->angle[o >> 1];
        uint32_t mag, flip;
        if (!motion(a0, a1, &mag, &flip)) {
            return TOOTH_ERR_RANGE;
        }
        const struct span sp = span_of(out, o, a0, mag, flip);
        struct planned *pl = &p->s[n++];
        pl->o = (uint8_t)o;
        pl->back = flip != 0u;
        pl->mag = mag;
        pl->left = out->fault.drive == TOOTH_DRIVE_NORMAL ? sp.cross : 0u;
        pl->frac1 = sp.frac1;
        pl->d0 = sp.d0;
        pl->m = sp.m;
        need += (int)pl->left + (transition_due(out, o, (uint32_t)a0) ? 1 : 0);
    }
    p->count = n;
    return need;
}

/* Visits boundaries up to the next one that changes the level (missing teeth swallow some)
 * and times its edge; false when the step has no more. */
static bool advance(struct tooth_output *out, struct sweep *w, uint64_t t0, uint32_t dt)
{
    for (;;) {
        if (w->left == 0u) {
            return false;
        }
        w->left--;
        w->m++;
        if (out->fault.missing_count == 0u) {
            w->level ^= 1u; /* every boundary flips the level */
            break;
        }
        const uint32_t two_n = out->two_n;
        w->kl = next_half(w->kl, two_n, w->pl->back);
        uint8_t lv = angle_level(&out->fault, w->kl, two_n >> 1);
        if (lv != w->level) {
            w->level = lv;
            break;
        }
    }
    w->transition = false;
    w->tick = place(out, t0, crossing(w->pl->d0, w->m - 1u, w->k, dt), w->next);
    return true;
}

/* A merged step (see above), planned and within capacity: each output's fault change applied,
 * its sweep started, then the earliest pending edge taken next, the lower output on a tie. */
static int run_merged(struct tooth_engine *e, const int64_t *angle, uint64_t tick,
                      const struct plan *p, struct tooth_edge *edges)
{
    const uint64_t t0 = e->tick;
    const uint32_t dt = (uint32_t)(tick - t0);
    struct sweep ws[TOOTH_MAX_OUTPUTS];
    struct sweep *pend[TOOTH_MAX_OUTPUTS]; /* the sweeps with an edge pending */
    uint32_t np = 0u;
    for (uint32_t i = 0u; i < p->count; i++) {
        const struct planned *pl = &p->s[i];
        const uint32_t a0 = (uint32_t)e->angle[pl->o >> 1];
        struct sweep *w = &ws[i];
        struct tooth_output *out = &e->out[pl->o];
        w->pl = pl;
        w->transition = transition_due(out, pl->o, a0);
        if (out->changed) {
            apply_change(e, out, pl->o, tick);
        }
        set_window(out, angle[pl->o >> 1], pl->frac1);
        w->next = out->next_min > t0 ? out->next_min : t0;
        w->m = pl->m;
        w->left = pl->left;
        w->kl = locate(a0, out->two_n, phase_of(pl->o));
        w->edges = 0u;
        w->turned = 0u;
        w->level = out->level ^ (w->transition ? 1u : 0u); /* that of half-tooth kl */
        if (w->left != 0u) {
            w->k = (float)dt / (out->two_n_f * (float)pl->mag);
        }
        if (w->transition) {
            w->tick = w->next;
            pend[np++] = w;
        } else if (advance(out, w, t0, dt)) {
            pend[np++] = w;
        }
    }
    int n = 0;
    while (np != 0u) {
        uint32_t best = 0u;
        for (uint32_t j = 1u; j < np; j++) {
            const struct sweep *c = pend[j], *b = pend[best];
            if (c->tick < b->tick || (c->tick == b->tick && c->pl->o < b->pl->o)) {
                best = j;
            }
        }
        struct sweep *w = pend[best];
        struct tooth_output *out = &e->out[w->pl->o];
        edges[n].tick = w->tick;
        edges[n].output = w->pl->o;
        edges[n].level = w->level;
        n++;
        w->edges++;
        w->turned += w->transition ? 0u : 1u;
        w->next = w->tick + 1u;
        if (!advance(out, w, t0, dt)) {
            record(out, w->pl->o, w->pl->back, w->level, w->edges, w->turned, w->next, tick);
            pend[best] = pend[--np]; /* order in pend[] does not matter */
        }
    }
    return n;
}

int tooth_init(struct tooth_engine *e, const struct tooth_config *cfg, const int64_t *angle,
               uint64_t tick)
{
    if (e == NULL || cfg == NULL || angle == NULL || cfg->axles < 1u ||
        cfg->axles > TOOTH_MAX_AXLES) {
        return TOOTH_ERR_ARG;
    }
    for (uint32_t a = 0; a < cfg->axles; a++) {
        if (cfg->teeth[a] < TOOTH_TEETH_MIN || cfg->teeth[a] > TOOTH_TEETH_MAX) {
            return TOOTH_ERR_ARG;
        }
    }
    *e = (struct tooth_engine){0};
    e->cfg = *cfg;
    e->tick = tick;
    for (uint32_t a = 0; a < cfg->axles; a++) {
        e->angle[a] = angle[a];
    }
    for (uint32_t o = 0; o < TOOTH_MAX_OUTPUTS; o++) {
        struct tooth_output *out = &e->out[o];
        out->rng = SEED_FOR_ZERO;
        out->next_min = tick;
        if (active(cfg, o)) {
            const uint32_t a = (uint32_t)angle[o >> 1];
            set_teeth(out, cfg->teeth[o >> 1]);
            out->level = angle_level(&out->fault, locate(a, out->two_n, phase_of(o)),
                                     cfg->teeth[o >> 1]);
            set_plain(out, o, tick);
            set_window(out, angle[o >> 1], out->two_n * a - phase_of(o));
        }
    }
    return 0;
}

int tooth_set_fault(struct tooth_engine *e, uint32_t output, const struct tooth_fault *f)
{
    if (e == NULL || f == NULL || !active(&e->cfg, output) ||
        (uint32_t)f->drive > (uint32_t)TOOTH_DRIVE_STUCK_LOW ||
        (f->teeth != 0u && (f->teeth < TOOTH_TEETH_MIN || f->teeth > TOOTH_TEETH_MAX)) ||
        f->jitter_ticks > TOOTH_JITTER_MAX) {
        return TOOTH_ERR_ARG;
    }
    uint32_t n = f->teeth != 0u ? f->teeth : e->cfg.teeth[output >> 1];
    if (f->missing_count > n || (f->missing_count != 0u && f->missing_first >= n)) {
        return TOOTH_ERR_ARG;
    }
    struct tooth_output *out = &e->out[output];
    const struct tooth_fault *cur = &out->fault;
    const bool same = f->drive == cur->drive && f->teeth == cur->teeth &&
                      f->missing_first == cur->missing_first &&
                      f->missing_count == cur->missing_count && f->jitter_ticks == cur->jitter_ticks;
    out->fault = *f;
    out->rng = f->jitter_seed != 0u ? f->jitter_seed : SEED_FOR_ZERO;
    if (same && !out->changed) {
        return 0; /* as in force: only the jitter sequence restarts */
    }
    set_teeth(out, n);
    out->changed = true;
    set_plain(out, output, e->tick); /* not plain until the change is applied; no reach meanwhile */
    /* an empty window: the next step looks at the output (transition, open flag, new N) */
    out->win_len = 0u;
    return 0;
}

int tooth_step_need(const struct tooth_engine *e, const int64_t *angle)
{
    struct plan p;
    if (e == NULL || angle == NULL) {
        return TOOTH_ERR_ARG;
    }
    return plan(e, angle, &p);
}

/* A step that does not take the near way: direct if it can, else merged (leave: see
 * tooth_step()). */
static NOINLINE int step_general(struct tooth_engine *e, const int64_t *angle, uint64_t tick,
                                 struct tooth_edge *edges, size_t capacity, uint32_t leave)
{
    int n = run_direct(e, angle, tick, edges, capacity, leave);
    if (n == INDIRECT) {
        struct plan p;
        n = plan(e, angle, &p);
        if (n < 0) {
            return n;
        }
        if ((size_t)n > capacity) {
            return TOOTH_ERR_CAPACITY;
        }
        n = run_merged(e, angle, tick, &p, edges); /* cannot fail */
    }
    return n;
}

int tooth_step(struct tooth_engine *e, const int64_t *angle, uint64_t tick,
               struct tooth_edge *edges, size_t capacity)
{
    if (e == NULL || angle == NULL || (edges == NULL && capacity != 0u)) {
        return TOOTH_ERR_ARG;
    }
    const uint64_t d = tick - e->tick;
    const uint32_t dt = (uint32_t)d;
    /* d not in 1 .. TOOTH_MAX_STEP_TICKS (not after e->tick, as it wraps, or too long): a high
     * word, or dt - 1 at 2^24 or above */
    if (((uint32_t)(d >> 32) | ((dt - 1u) >> 24)) != 0u) {
        return TOOTH_ERR_TIME;
    }
    const bool both = e->cfg.channel_b;
    const struct tooth_output *out = e->out;
    /* bit o: output o outside its window; LEAVE_SLOW: one of them not NEAR_PLAIN; LEAVE_FAR:
     * one of them not within reach */
    uint32_t leave = 0u;
    if (both) {
        for (uint32_t a = 0u; a < e->cfg.axles; a++, out += 2) {
            outside(&out[0], angle[a], &leave);
            outside(&out[1], angle[a], &leave);
        }
    } else {
        switch (AXLES_LIKELY_ALL(e->cfg.axles)) { /* channel A: from the last axle, no loop */
        case 4u:
            outside(&out[6], angle[3], &leave);
            /* fall through */
        case 3u:
            outside(&out[4], angle[2], &leave);
            /* fall through */
        case 2u:
            outside(&out[2], angle[1], &leave);
            /* fall through */
        default:
            outside(&out[0], angle[0], &leave);
            break;
        }
    }
    int n = 0; /* most steps: every output inside its window, no edge, only the angles kept */
    if (leave != 0u) {
        const float dtf = (float)dt; /* exact: dt <= TOOTH_MAX_STEP_TICKS */
        /* the near way when there is room for an edge per output */
        if (leave < LEAVE_SLOW && !both && capacity >= DIRECT_MAX) {
            n = near_step_plain(e, angle, edges, leave, dtf);
        } else if (leave < LEAVE_FAR && capacity >= DIRECT_MAX) {
            n = both ? near_step(e, angle, edges, leave & LEAVE_OUTPUTS, dtf)
                     : near_step_a(e, angle, edges, leave & LEAVE_OUTPUTS, dtf);
        } else {
            n = step_general(e, angle, tick, edges, capacity, leave & LEAVE_OUTPUTS);
            if (n < 0) {
                return n;
            }
        }
    }
    switch (AXLES_LIKELY_ALL(e->cfg.axles)) { /* the angles kept, from the last axle */
    case 4u:
        e->angle[3] = angle[3];
        /* fall through */
    case 3u:
        e->angle[2] = angle[2];
        /* fall through */
    case 2u:
        e->angle[1] = angle[1];
        /* fall through */
    default:
        e->angle[0] = angle[0];
        break;
    }
    e->tick = tick;
    return n;
}

uint32_t tooth_edges_bound(uint32_t teeth, uint32_t outputs, uint64_t max_step_angle)
{
    if (teeth > TOOTH_TEETH_MAX) {
        teeth = TOOTH_TEETH_MAX;
    }
    if (max_step_angle > TOOTH_MAX_STEP_ANGLE) {
        max_step_angle = TOOTH_MAX_STEP_ANGLE; /* tooth_step rejects larger advances anyway */
    }
    uint32_t per_output = (uint32_t)(((uint64_t)(2u * teeth) * max_step_angle) >> 32) + 2u;
    return per_output * outputs;
}

uint8_t tooth_level(const struct tooth_engine *e, uint32_t output)
{
    return (e != NULL && output < TOOTH_MAX_OUTPUTS) ? e->out[output].level : 0u;
}

uint8_t tooth_level_due(const struct tooth_engine *e, uint32_t output)
{
    if (e == NULL || !active(&e->cfg, output)) {
        return 0u;
    }
    const struct tooth_output *out = &e->out[output];
    if (!out->changed) {
        return out->level;
    }
    uint32_t a = (uint32_t)e->angle[output >> 1];
    return target_level(&out->fault, locate(a, out->two_n, phase_of(output)), out->two_n >> 1);
}

bool tooth_open_due(const struct tooth_engine *e, uint32_t output)
{
    if (e == NULL || !active(&e->cfg, output)) {
        return false;
    }
    const struct tooth_output *out = &e->out[output];
    return out->changed ? out->fault.drive == TOOTH_DRIVE_OPEN : out->open;
}

bool tooth_is_open(const struct tooth_engine *e, uint32_t output)
{
    return e != NULL && output < TOOTH_MAX_OUTPUTS && e->out[output].open;
}

uint64_t tooth_edge_count(const struct tooth_engine *e, uint32_t output)
{
    if (e == NULL || output >= TOOTH_MAX_OUTPUTS) {
        return 0u;
    }
    const struct tooth_output *out = &e->out[output];
    /* (up + down) / 2 without overflow: up and down have the parity of the transitions */
    return (out->up >> 1) + (out->down >> 1) + (out->up & 1u);
}

int64_t tooth_net_count(const struct tooth_engine *e, uint32_t output)
{
    if (e == NULL || output >= TOOTH_MAX_OUTPUTS) {
        return 0;
    }
    const struct tooth_output *out = &e->out[output];
    return (int64_t)(out->up >> 1) - (int64_t)(out->down >> 1); /* (up - down) / 2 */
}

bool tooth_output_active(const struct tooth_engine *e, uint32_t output)
{
    return e != NULL && active(&e->cfg, output);
}

bool tooth_faulted(const struct tooth_engine *e, uint32_t output)
{
    if (e == NULL || output >= TOOTH_MAX_OUTPUTS) {
        return false;
    }
    const struct tooth_fault *f = &e->out[output].fault;
    return f->drive != TOOTH_DRIVE_NORMAL || f->teeth != 0u || f->missing_count != 0u ||
           f->jitter_ticks != 0u;
}
