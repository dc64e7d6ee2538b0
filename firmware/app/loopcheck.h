/* Loopback self-test (`selftest loop`): a known edge pattern on every pulse output, taken back
 * on the drive-line inputs through jumper wires (output k to line k; README, "First run on a
 * new board"), each captured edge matched against the edge that left.
 *
 * Pattern: output o sends LOOP_EDGES edges, high first, then alternating (so it ends low);
 * edge 0 at model tick `start` on every output (all outputs switch together once), edge j+1
 * loop_gap_ticks[(j + o) % LOOP_GAP_COUNT] ticks after edge j: 20 us to 500 us, odd tick
 * counts, a different sequence per output (a crossed wire shows as timing errors). At the
 * timer clock of 84 MHz the pattern lasts about 150 ms.
 *
 * An edge pushed at model tick t leaves the pin at t + latency (hal_pulse.h) and is captured
 * at that time plus the input's own delay (board: the capture filter, about 8-10 ticks;
 * virtual pin bus: 0). Each capture on line k is matched to the next edge expected on k; an
 * expected edge that a capture has passed by more than half the gap to the one after is
 * counted lost. Pure: no HAL, unit-tested natively (tests/test_loopcheck.c). */
#ifndef WSP_FIRMWARE_LOOPCHECK_H
#define WSP_FIRMWARE_LOOPCHECK_H

#include <stdbool.h>
#include <stdint.h>

#define LOOP_MAX_OUT 8u
#define LOOP_EDGES 1000u
#define LOOP_GAP_COUNT 6u

extern const uint32_t loop_gap_ticks[LOOP_GAP_COUNT];

struct loop_out {
    uint32_t pushed;       /* edges handed to the pulse output */
    uint64_t push_tick;    /* model tick of the next edge to push */
    uint32_t expect;       /* index of the next edge expected back */
    uint64_t expect_tick;  /* its capture time without the input delay: tick + latency */
    uint32_t captured;     /* edges matched */
    uint32_t bad_level;    /* matched with the wrong level */
};

struct loopcheck {
    uint32_t n_out;
    uint32_t speed;        /* the gaps divided by this (1: the pattern above) */
    uint64_t latency;
    uint64_t last_tick;    /* model tick of the last edge of the pattern (any output) */
    struct loop_out out[LOOP_MAX_OUT];
    uint32_t extra;        /* captures on lines without an output, or after the pattern */
    int64_t delay_min;     /* captured - expected, ticks, over every matched edge */
    int64_t delay_max;
};

void loop_init(struct loopcheck *l, uint32_t n_out, uint64_t start, uint64_t latency);
/* The same pattern `speed` times faster (each gap divided, kept odd): `selftest loop fast`,
 * more edges per step than the capture queue takes, to show the loss is bounded and counted. */
void loop_init_speed(struct loopcheck *l, uint32_t n_out, uint64_t start, uint64_t latency,
                     uint32_t speed);

/* Next edge of output o due before model tick `until`: true and *tick, *level set; the caller
 * pushes it and calls loop_pushed(). false when none is due (or the pattern is done). */
bool loop_next(const struct loopcheck *l, uint32_t o, uint64_t until, uint64_t *tick,
               bool *level);
void loop_pushed(struct loopcheck *l, uint32_t o);

/* A captured edge (line, model tick, level after it). */
void loop_capture(struct loopcheck *l, uint32_t line, uint64_t tick, bool level);

/* Every edge pushed and model tick `now` far enough past the last one for it to be back. */
bool loop_done(const struct loopcheck *l, uint64_t now);

struct loop_result {
    uint32_t sent, captured, lost, extra, bad_level;
    uint32_t error_max;    /* largest |captured - expected| in ticks (the input delay in it) */
    uint32_t jitter;       /* delay_max - delay_min: the error without the constant delay */
    int32_t delay_min, delay_max;
};

void loop_result(const struct loopcheck *l, struct loop_result *r);
/* Edges of output o that did not come back (sent - captured). */
uint32_t loop_lost(const struct loopcheck *l, uint32_t o);

#endif
