/* Loopback self-test scoring (firmware/app/loopcheck.c) against a wire simulated here: every
 * pushed edge comes back on its line after the pulse latency plus a constant input delay,
 * then the same with one edge lost, one edge late, two wires crossed. The pattern's length
 * is checked against its closed form (166 whole cycles of the six gaps plus three). */
#include <string.h>

#include "firmware/app/loopcheck.h"
#include "tests/check.h"

#define P 8400u                /* 10 kHz step */
#define LATENCY (2u * P)

/* Edges on their way back, per line in time order (a line's edges never overtake). */
#define PENDING 64u
struct wire_line {
    uint64_t tick[PENDING];
    bool level[PENDING];
    uint32_t head, tail;
};

static struct wire_line lines[LOOP_MAX_OUT];

/* Deliver every edge that arrived before `before`. */
static void deliver(struct loopcheck *l, uint64_t before)
{
    for (uint32_t k = 0; k < LOOP_MAX_OUT; k++) {
        struct wire_line *w = &lines[k];
        while (w->tail != w->head && w->tick[w->tail % PENDING] < before) {
            loop_capture(l, k, w->tick[w->tail % PENDING], w->level[w->tail % PENDING]);
            w->tail++;
        }
    }
}

/* Run the pattern step by step; wire[o] is the line output o reaches (or -1: not wired);
 * drop / late: the edge (output, index) lost or moved by `late_by` ticks. */
static void run(struct loopcheck *l, uint32_t n_out, uint32_t delay, const int *wire,
                int drop_o, uint32_t drop_j, int late_o, uint32_t late_j, uint32_t late_by)
{
    loop_init(l, n_out, 1000u, LATENCY);
    memset(lines, 0, sizeof lines);
    uint32_t idx[LOOP_MAX_OUT] = {0};
    uint64_t step = 0;
    for (; !loop_done(l, (step + 1u) * P) && step < 1000000u; step++) {
        uint64_t end = (step + 1u) * P;
        deliver(l, step * P);             /* what arrived up to the start of this step */
        for (uint32_t o = 0; o < n_out; o++) {
            uint64_t t;
            bool lv;
            while (loop_next(l, o, end, &t, &lv)) {
                CHECK(t >= step * P && t < end);
                uint32_t j = idx[o]++;
                loop_pushed(l, o);
                if (wire[o] < 0 || ((int)o == drop_o && j == drop_j)) {
                    continue;
                }
                struct wire_line *w = &lines[wire[o]];
                CHECK(w->head - w->tail < PENDING);
                w->tick[w->head % PENDING] =
                    t + LATENCY + delay + (((int)o == late_o && j == late_j) ? late_by : 0u);
                w->level[w->head % PENDING] = lv;
                w->head++;
            }
        }
    }
    deliver(l, UINT64_MAX);
}

int main(void)
{
    static const int straight[LOOP_MAX_OUT] = {0, 1, 2, 3, 4, 5, 6, 7};
    static struct loopcheck l;
    struct loop_result r;

    /* The pattern: gaps of 20 us to 500 us at 84 MHz; length in closed form. */
    uint32_t gmin = 0xFFFFFFFFu, gmax = 0u, gsum = 0u;
    for (uint32_t k = 0; k < LOOP_GAP_COUNT; k++) {
        gmin = loop_gap_ticks[k] < gmin ? loop_gap_ticks[k] : gmin;
        gmax = loop_gap_ticks[k] > gmax ? loop_gap_ticks[k] : gmax;
        gsum += loop_gap_ticks[k];
    }
    CHECK(gmin >= 20u * 84u && gmax <= 500u * 84u + 84u);
    loop_init(&l, 8u, 1000u, LATENCY);
    uint64_t longest = 0;
    for (uint32_t o = 0; o < 8u; o++) {
        uint64_t len = 166u * (uint64_t)gsum;          /* 999 gaps = 166 x 6 + 3 */
        for (uint32_t k = 0; k < 3u; k++) {
            len += loop_gap_ticks[(996u + k + o) % LOOP_GAP_COUNT];
        }
        longest = len > longest ? len : longest;
    }
    CHECK(l.last_tick == 1000u + longest);
    CHECK(longest > 84000u * 100u && longest < 84000u * 200u);   /* 100-200 ms */

    /* A good wire with the board's capture filter delay: nothing lost, constant error. */
    run(&l, 8u, 8u, straight, -1, 0u, -1, 0u, 0u);
    loop_result(&l, &r);
    CHECK(r.sent == 8u * LOOP_EDGES && r.captured == r.sent && r.lost == 0u);
    CHECK(r.extra == 0u && r.bad_level == 0u);
    CHECK(r.error_max == 8u && r.jitter == 0u && r.delay_min == 8 && r.delay_max == 8);

    /* The virtual pin bus: no delay at all. Six outputs (LQFP64). */
    run(&l, 6u, 0u, straight, -1, 0u, -1, 0u, 0u);
    loop_result(&l, &r);
    CHECK(r.sent == 6u * LOOP_EDGES && r.captured == r.sent && r.error_max == 0u);

    /* One edge lost on output 3: counted there, the edges after it still match. */
    run(&l, 8u, 8u, straight, 3, 500u, -1, 0u, 0u);
    loop_result(&l, &r);
    CHECK(r.lost == 1u && loop_lost(&l, 3u) == 1u && loop_lost(&l, 2u) == 0u);
    CHECK(r.captured == r.sent - 1u && r.jitter == 0u && r.bad_level == 0u);

    /* One edge 2 ticks late: the error and the jitter show it. */
    run(&l, 8u, 8u, straight, -1, 0u, 5, 77u, 2u);
    loop_result(&l, &r);
    CHECK(r.lost == 0u && r.error_max == 10u && r.jitter == 2u);

    /* Outputs 1 and 2 crossed: their lines see another pattern, far off in time. */
    static const int crossed[LOOP_MAX_OUT] = {0, 2, 1, 3, 4, 5, 6, 7};
    run(&l, 8u, 8u, crossed, -1, 0u, -1, 0u, 0u);
    loop_result(&l, &r);
    CHECK(r.lost > 0u || r.error_max > 1000u);
    CHECK(loop_lost(&l, 0u) == 0u && loop_lost(&l, 3u) == 0u);

    /* An output not wired at all: all its edges lost, the others fine. */
    static const int open4[LOOP_MAX_OUT] = {0, 1, 2, 3, -1, 5, 6, 7};
    run(&l, 8u, 8u, open4, -1, 0u, -1, 0u, 0u);
    loop_result(&l, &r);
    CHECK(loop_lost(&l, 4u) == LOOP_EDGES && r.lost == LOOP_EDGES && r.error_max == 8u);

    /* A capture on a line without an output, and one before anything was pushed. */
    loop_init(&l, 6u, 1000u, LATENCY);
    loop_capture(&l, 7u, 5000u, true);
    loop_capture(&l, 0u, 5000u, true);
    loop_result(&l, &r);
    CHECK(r.extra == 2u && r.captured == 0u && r.lost == 0u);
    CHECK(!loop_done(&l, 1u << 30));

    return check_report("test_loopcheck");
}
