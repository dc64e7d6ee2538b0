#include "firmware/app/loopcheck.h"

#include <string.h>

const uint32_t loop_gap_ticks[LOOP_GAP_COUNT] = {1681u, 2521u, 4203u, 8405u, 16807u, 42011u};

static uint32_t gap(const struct loopcheck *l, uint32_t o, uint32_t j)
{
    return loop_gap_ticks[(j + o) % LOOP_GAP_COUNT] / l->speed | 1u;
}

void loop_init(struct loopcheck *l, uint32_t n_out, uint64_t start, uint64_t latency)
{
    loop_init_speed(l, n_out, start, latency, 1u);
}

void loop_init_speed(struct loopcheck *l, uint32_t n_out, uint64_t start, uint64_t latency,
                     uint32_t speed)
{
    memset(l, 0, sizeof *l);
    l->speed = speed ? speed : 1u;
    l->n_out = n_out < LOOP_MAX_OUT ? n_out : LOOP_MAX_OUT;
    l->latency = latency;
    l->delay_min = INT64_MAX;
    l->delay_max = INT64_MIN;
    for (uint32_t o = 0; o < l->n_out; o++) {
        uint64_t t = start;
        l->out[o].push_tick = start;
        l->out[o].expect_tick = start + latency;
        for (uint32_t j = 0; j + 1u < LOOP_EDGES; j++) {
            t += gap(l, o, j);
        }
        l->last_tick = t > l->last_tick ? t : l->last_tick;
    }
}

bool loop_next(const struct loopcheck *l, uint32_t o, uint64_t until, uint64_t *tick,
               bool *level)
{
    const struct loop_out *p = &l->out[o];
    if (o >= l->n_out || p->pushed >= LOOP_EDGES || p->push_tick >= until) {
        return false;
    }
    *tick = p->push_tick;
    *level = p->pushed % 2u == 0u;
    return true;
}

void loop_pushed(struct loopcheck *l, uint32_t o)
{
    struct loop_out *p = &l->out[o];
    p->push_tick += gap(l, o, p->pushed);
    p->pushed++;
}

void loop_capture(struct loopcheck *l, uint32_t line, uint64_t tick, bool level)
{
    if (line >= l->n_out) {
        l->extra++;
        return;
    }
    struct loop_out *p = &l->out[line];
    /* Skip expected edges the capture has passed by more than half the next gap: lost. */
    while (p->expect + 1u < LOOP_EDGES &&
           tick > p->expect_tick + gap(l, line, p->expect) / 2u) {
        p->expect_tick += gap(l, line, p->expect);
        p->expect++;
    }
    if (p->expect >= LOOP_EDGES || p->expect >= p->pushed) {
        l->extra++;                       /* after the pattern, or before the edge left */
        return;
    }
    int64_t d = (int64_t)(tick - p->expect_tick);
    l->delay_min = d < l->delay_min ? d : l->delay_min;
    l->delay_max = d > l->delay_max ? d : l->delay_max;
    if (level != (p->expect % 2u == 0u)) {
        p->bad_level++;
    }
    p->captured++;
    p->expect_tick += gap(l, line, p->expect);
    p->expect++;
}

bool loop_done(const struct loopcheck *l, uint64_t now)
{
    for (uint32_t o = 0; o < l->n_out; o++) {
        if (l->out[o].pushed < LOOP_EDGES) {
            return false;
        }
    }
    return now > l->last_tick + 2u * l->latency;
}

uint32_t loop_lost(const struct loopcheck *l, uint32_t o)
{
    return o < l->n_out && l->out[o].pushed > l->out[o].captured
               ? l->out[o].pushed - l->out[o].captured
               : 0u;
}

static uint32_t mag(int64_t v) { return (uint32_t)(v < 0 ? -v : v); }

void loop_result(const struct loopcheck *l, struct loop_result *r)
{
    memset(r, 0, sizeof *r);
    for (uint32_t o = 0; o < l->n_out; o++) {
        r->sent += l->out[o].pushed;
        r->captured += l->out[o].captured;
        r->lost += loop_lost(l, o);
        r->bad_level += l->out[o].bad_level;
    }
    r->extra = l->extra;
    if (l->delay_min <= l->delay_max) {
        uint32_t a = mag(l->delay_min), b = mag(l->delay_max);
        r->error_max = a > b ? a : b;
        r->jitter = (uint32_t)(l->delay_max - l->delay_min);
        r->delay_min = (int32_t)l->delay_min;
        r->delay_max = (int32_t)l->delay_max;
    }
}
