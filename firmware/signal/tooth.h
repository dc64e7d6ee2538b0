/* Tooth engine: wheel spin angles -> edge times of the simulated tooth-wheel speed sensors.
 * Pure C11, no I/O, no globals, no allocation; the HAL turns the edges into output-compare
 * toggles (32-bit timers, one tick resolution).
 *
 * Angles and time.
 *   Each axle's spin angle is an int64_t in units of 2^-32 revolution (TOOTH_ONE_REV), as the
 *   plant model accumulates it. Time is a uint64_t count of timer ticks (the board's timer clock: 84, 90 or
 *   100 MHz).
 *   tooth_step() is given the angles at the end of a model step and that step's end tick;
 *   within the step the angle is taken as linear between the previous and the new sample.
 *
 * Outputs (numbering fixed whether or not channel B is enabled):
 *   output 2k   = axle k, channel A
 *   output 2k+1 = axle k, channel B (lags A by a quarter tooth = 90 electrical degrees);
 *                 inactive (no edges, level 0, calls on it rejected) unless cfg.channel_b.
 *
 * Level convention (a pure function of the angle, N teeth, 50 % duty):
 *   channel A: k = floor(angle * 2N / 2^32),          level = (k even) ? 1 : 0
 *   channel B: k = floor((angle * 2N - 2^31) / 2^32),  level = (k even) ? 1 : 0
 *   So half-tooth 2t is the high half of tooth t and 2t+1 its low half; at angle 0, A has just
 *   risen. B(angle) = A(angle - quarter tooth): when the wheel rolls forwards B rises a quarter
 *   tooth after A, rolling backwards it rises a quarter tooth before.
 *
 * Boundary convention (half-open): half-tooth k is the angle interval [b_k, b_(k+1)), with
 *   b_k the smallest integer angle whose k above equals k. A step from a0 to a1 > a0 crosses
 *   exactly the boundaries with a0 < b <= a1; a step to a1 < a0 those with a1 < b <= a0. A
 *   sample landing exactly on a boundary therefore emits its edge in the step that arrives
 *   there, once; the next step leaving it forwards emits nothing for it. Edge ticks come from
 *   the real-valued boundary position (k * 2^32 / 2N, exact in the 2N-scaled integers used
 *   here), not from the integer b_k, so slow wheels are not quantised by the angle unit.
 *
 * Edges.
 *   Per step every level change of every active output is emitted into the caller's array,
 *   sorted by tick (ties: lower output first; across calls only per output, as jitter may put
 *   an edge up to J ticks after its step's end). Tick = exact interpolated crossing rounded to
 *   the nearest tick, the interpolation done in single precision: the error is at most
 *   0.5 + dt/2^21 ticks, dt = step length in ticks (the second term is float rounding, relative
 *   to the crossing's offset in the step: 0.004 tick for 100 us steps at 84 MHz, 0.04 for 1 ms,
 *   8 for the longest step). Every crossing of a step lies in [step start, step end], and so
 *   does its nominal tick.
 *   Ticks of one output strictly increase over the whole run: an edge that would land on or
 *   before its output's previous edge is moved to previous + 1 (only happens with jitter, or
 *   if the wheel reverses exactly on a boundary, which gives a one-tick pulse, or at rates no
 *   wheel reaches: consecutive boundaries less than a tick apart).
 *   Edge counts (invariant, tested): with no fault, the edges an output emits in a step equal
 *   the number of its half-tooth boundaries crossed, |k(a1) - k(a0)|; the cumulative
 *   tooth_edge_count() counts both directions, tooth_net_count() is signed (+1 forwards, -1
 *   backwards) and always equals k(now) - k(at init) for an output that has never had a fault.
 *
 * Capacity policy: all or nothing. Before changing anything tooth_step() computes the number
 *   of edges this step can emit (tooth_step_need(): crossings plus one possible fault
 *   transition per output); if that exceeds the capacity it returns TOOTH_ERR_CAPACITY and
 *   changes nothing (angles, tick, levels, counters, PRNGs), so the step can be retried with a
 *   bigger array. Size the array once with tooth_edges_bound(): per output
 *   floor(2N * max_step_angle / 2^32) + 2 (the +2: one partial half-tooth and one transition).
 *   Example: 400 km/h, wheel radius 0.43 m -> 41.1 rev/s; 1 ms steps -> max_step_angle =
 *   0.0411 * 2^32 = 1.77e8; N = 120 -> 11 edges per output, 88 for 8 outputs.
 *
 * Faults (per output, changeable at any time between steps; see struct tooth_fault).
 *   A fault change takes effect at the start of the next tooth_step(), i.e. at the previous
 *   step's end tick. If the output's level under the new setting (from the angle at that
 *   instant) differs from its current level, exactly one transition edge is emitted at that
 *   tick (or previous edge + 1). This covers setting and clearing alike: clearing any fault
 *   therefore returns the output to the exact angle-derived level with at most one edge, and
 *   exact edges from then on. Transition edges count in tooth_edge_count(), not in the net.
 *
 * Cost per step on a Cortex-M4F, in instructions (QEMU -icount, the cross builds' -O3
 * -fno-schedule-insns): no library calls and no 64-bit division. With 4 axles of N = 100,
 * channel A only, tooth_step itself: a step in which no output leaves its window of angles that
 * cross none of its boundaries (72 % of the steps of a 1.3 m/s^2 stop from 100 km/h at 10 kHz)
 * costs 72 (the time check one 64-bit subtraction, its high word or'd with the low word less
 * one shifted down 24; a 64-bit subtraction and comparison per output, the axles without a
 * loop; counted on that path in the object code, 74 before the time check took one
 * subtraction). The window test takes the whole angle: a step of whole revolutions (plus a
 * little) puts the angle's low word inside its window, and only the high word shows the step
 * too far (TOOTH_ERR_RANGE); that costs two instructions per output, as would any exact test
 * of it (tested: test_tooth's whole-revolution jumps). A step in which one healthy output
 * crosses a boundary costs 183, four 442 (one float division per such output, a few float
 * operations and no 64-bit comparison per edge, the clamp to the step's end in float, edges
 * sorted by insertion on their ticks' low words; the near way apart from tooth_step, unrolled
 * over the axles, the step's length passed to it as a float and its start read from the
 * engine at each edge, which leaves GCC registers for the rest). Measured with TIM2 (one count
 * per instruction under -icount) read around 200000 calls, the axles at about 55 m/s and
 * 10 kHz, a call's own cost taken out, the mean by outputs with an edge (86, 196 and 495 on
 * cb8d278), before the last four changes, which take from the programme's steps (recovery on;
 * /tmp/quick.sh, make bench-profile): 02c's worst step (step 22657, four edges) 2627 -> 2611,
 * the tooth engine 465 -> 449, its mean over the steps with an edge 170 -> 160, over 02c's
 * first 2 s 225.9 -> 214.6 a step; 02c's mean to 4 s 2152.09 -> 2140.38; 08c's worst (step
 * 52890) 2704 -> 2684 (the tooth engine on the faulted near way 539 now), its mean to 5.3 s
 * 2086.81 -> 2076.21. An output with a fault in force (missing teeth, jitter, a
 * drive fault) takes the same near way, its one boundary filtered or moved there: jitter on one
 * output 206 for one edge and 545 for four (226 and 622), missing teeth on one 190 and 485 (207
 * and 560); with channel B too, 120 without an edge (135). In the programme, recovery on (make
 * bench-profile): 02c's worst step (BENCH_PROFILE=02c_low_006_200_service, step 22657, all four
 * axles crossing) 2813 -> 2760, the tooth engine 523 -> 470; 08c's (the default, jitter on 3a,
 * step 2883) 2905 -> 2827, the tooth engine on the faulted near way 652 -> 574; 08a's and 08b's
 * first 10 s (tools/bench_fw.py --set sim.t_end=10) 2820 -> 2770 and 2862 -> 2842. A step in
 * which an output ends more than about a half-tooth away, or applying a fault change (its
 * transition edge inserted first), takes the direct way, inserting each edge; one with more
 * than 8 edges merges them one at a time. 08b's first 10 s (missing teeth set on 1a at step 1,
 * recovery on): worst step 2768 (step 1, the tooth engine 622 there) -> 2673 (step 48635, the
 * tooth engine 513; its worst over the run 525), mean 2086.14 -> 2080.64; 08a's (open circuit
 * on 1a at step 50001): 2687 (step 50001, the tooth engine 485) -> 2654 (step 19704), mean
 * 2090.71 -> 2085.31. */
#ifndef WSP_FIRMWARE_TOOTH_H
#define WSP_FIRMWARE_TOOTH_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "model/status.h"

#define TOOTH_ONE_REV ((int64_t)1 << 32) /* angle units per revolution */
#define TOOTH_MAX_AXLES 4u
#define TOOTH_MAX_OUTPUTS (2u * TOOTH_MAX_AXLES)
#define TOOTH_TEETH_MIN 1u
#define TOOTH_TEETH_MAX 1000u
/* Per-step limits: half a revolution (5000 rev/s at 100 us steps) keeps the crossing count
 * below 2N and the advance in 32 bits; 2^24 ticks (0.2 s at 84 MHz) keep the step length
 * exact in single precision and every tick offset within a step in 32 bits. */
#define TOOTH_MAX_STEP_ANGLE ((uint64_t)1 << 31)
#define TOOTH_MAX_STEP_TICKS ((uint64_t)1 << 24)
#define TOOTH_JITTER_MAX ((uint32_t)1 << 24) /* ticks; 0.2 s at 84 MHz */

/* Return codes: TOOTH_ERR_* of model/status.h (negative); a failing call changes nothing. */

struct tooth_config {
    uint32_t axles;                  /* 1..TOOTH_MAX_AXLES */
    uint32_t teeth[TOOTH_MAX_AXLES]; /* N per axle, TOOTH_TEETH_MIN..TOOTH_TEETH_MAX */
    bool channel_b;                  /* emit the quadrature channel on the odd outputs */
};

/* What drives an output pin. */
enum tooth_drive {
    TOOTH_DRIVE_NORMAL = 0, /* level from the angle (with the other fault fields applied) */
    TOOTH_DRIVE_OPEN,       /* open circuit: no edges, level 0 (idle), tooth_is_open() true:
                               the HAL tri-states the pin. On clearing, the transition edge
                               (if the angle's level is 1) restores the level, so the glue
                               should drive the pin again from that edge's time on */
    TOOTH_DRIVE_STUCK_HIGH, /* level 1, no edges */
    TOOTH_DRIVE_STUCK_LOW   /* level 0, no edges */
};

/* Fault settings of one output; all zero = healthy. The fields combine: e.g. wrong tooth count
 * plus missing teeth plus jitter. A non-NORMAL drive overrides the others while it is set. */
struct tooth_fault {
    enum tooth_drive drive;
    uint32_t teeth;         /* 0: as configured; else wrong tooth count N' (1..1000): the output
                               behaves exactly as if the wheel had N' teeth */
    uint32_t missing_first; /* missing teeth: teeth missing_first .. missing_first+count-1 */
    uint32_t missing_count; /*   (mod N_eff) of every revolution; the output stays at 0 through
                               each missing tooth (its high half is suppressed); 0: none */
    uint32_t jitter_ticks;  /* J: each angle-driven edge moved by a uniform integer in [-J, +J]
                               from a xorshift32 PRNG (one draw per edge), then clamped to
                               >= the step start and > the output's previous edge, so edges
                               never reorder (near those limits the spread is truncated);
                               0: none. Counts are unaffected. */
    uint32_t jitter_seed;   /* PRNG seed, applied when the fault is set (0 -> a fixed nonzero
                               seed): the same seed reproduces the same jitter sequence */
};

struct tooth_output {
    struct tooth_fault fault;
    uint64_t up;         /* edges + net: 2 per edge emitted turning forwards, 1 per transition */
    uint64_t down;       /* edges - net: 2 per edge turning backwards, 1 per fault transition
                            (one addition per edge; exact up to 2^63 edges each way) */
    uint64_t next_min;   /* earliest tick the next edge may take (previous edge + 1) */
    uint64_t win_lo;     /* angles win_lo .. win_lo + win_len - 1 (mod 2^64) of this axle */
    uint32_t win_len;    /*   cross none of this output's boundaries (a conservative window,
                             for speed; r - 1, empty after a fault change) */
    uint32_t two_n;      /* 2N, N the effective tooth count (follows the fault's) */
    float two_n_f;       /* 2N as a float (exact), for the edge timing */
    uint32_t r;          /* floor((2^32 - 1) / 2N), for the window */
    uint32_t reach;      /* angles with angle - win_lo + r (mod 2^64) below this cross one
                            boundary at most from the window's: 3r - 1; 0 while a fault change
                            waits, or for N = 1 */
    uint32_t rng;        /* xorshift32 state for jitter */
    uint32_t leave_bit;  /* bit o for output o, and bit 8 unless near is plain (tooth.c) */
    uint8_t level;       /* current logical level, 0 or 1 */
    uint8_t near;        /* how a step takes the output (tooth.c: NEAR_*): plain (no drive
                            fault, missing teeth or jitter in force and no change waiting:
                            every boundary an edge), with missing teeth the only fault in
                            force, or the faulted way (also while next_min lies past the last
                            step's end + 1: after jitter, or boundaries under a tick apart) */
    bool changed;        /* fault set since the last step: the next one applies it */
    bool open;           /* open circuit applied by the last step: the HAL tri-states the pin */
};

struct tooth_engine {
    struct tooth_config cfg;
    int64_t angle[TOOTH_MAX_AXLES]; /* angles at the end of the last accepted step */
    uint64_t tick;                  /* end tick of the last accepted step */
    struct tooth_output out[TOOTH_MAX_OUTPUTS];
    uint32_t open_mask;             /* bit o: output o's open flag */
};

struct tooth_edge {
    uint64_t tick;
    uint8_t output; /* 0..TOOTH_MAX_OUTPUTS-1, numbering above */
    uint8_t level;  /* new level, 0 or 1 */
};

/* Validates cfg, starts every output at the level of angle[] (cfg.axles entries) with no
 * edges, no faults, counters zero. The HAL sets its pins from tooth_level() after this. */
int tooth_init(struct tooth_engine *e, const struct tooth_config *cfg, const int64_t *angle,
               uint64_t tick);

/* Replaces the fault settings of an active output (all-zero fault = clear) and reseeds its
 * jitter PRNG. Validated against the output's effective tooth count; takes effect at the next
 * tooth_step() (setting the ones in force again only reseeds). Returns 0, or TOOTH_ERR_ARG
 * with the engine unchanged (everything is checked before anything is written). */
int tooth_set_fault(struct tooth_engine *e, uint32_t output, const struct tooth_fault *f);

/* One model step: angle[] (cfg.axles entries) at `tick`, the end of the step. Writes the step's
 * edges to edges[0..], returns their number, or a negative TOOTH_ERR_* with nothing changed. */
int tooth_step(struct tooth_engine *e, const int64_t *angle, uint64_t tick,
               struct tooth_edge *edges, size_t capacity);

/* Edges a tooth_step(e, angle, ...) would need room for (upper bound: crossings plus
 * transitions, before missing teeth remove some); a negative TOOTH_ERR_RANGE if an angle moved
 * too far. */
int tooth_step_need(const struct tooth_engine *e, const int64_t *angle);

/* Worst-case edges per step for `outputs` outputs of at most `teeth` teeth (include any wrong
 * tooth count you will inject) when no angle moves more than max_step_angle per step. */
uint32_t tooth_edges_bound(uint32_t teeth, uint32_t outputs, uint64_t max_step_angle);

/* Telemetry; an out-of-range or inactive output reads as level 0, not open, 0 edges. */
uint8_t tooth_level(const struct tooth_engine *e, uint32_t output);
bool tooth_is_open(const struct tooth_engine *e, uint32_t output);
/* The level and open state output has once a fault change waiting for the next step is
 * applied (at the present angle); tooth_level() and tooth_is_open() when none waits. A run's
 * pins are primed with these, so the first step's transition edge finds them there already. */
uint8_t tooth_level_due(const struct tooth_engine *e, uint32_t output);
bool tooth_open_due(const struct tooth_engine *e, uint32_t output);
/* Every output's tooth_is_open() as bit o (one read per step for the glue: inline). */
static inline uint32_t tooth_open_mask(const struct tooth_engine *e)
{
    return e != NULL ? e->open_mask : 0u;
}
uint64_t tooth_edge_count(const struct tooth_engine *e, uint32_t output);
int64_t tooth_net_count(const struct tooth_engine *e, uint32_t output);
bool tooth_output_active(const struct tooth_engine *e, uint32_t output);
/* Whether a fault is set on the output (a drive override, a wrong tooth count, missing teeth
 * or jitter), from tooth_set_fault() on, before the next step applies it; missing_first
 * without missing_count is no fault. */
bool tooth_faulted(const struct tooth_engine *e, uint32_t output);

#endif
