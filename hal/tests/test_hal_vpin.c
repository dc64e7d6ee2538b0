/* Virtual pin bus (hal/common/vpin.c) with a fake time source: edges come out stamped with
 * model tick + 2 step periods, in order per output; a level already set is not an edge; a
 * full queue refuses (counted) exactly as the board's; without a consumer the bus is a sink;
 * drive-line edges come back through hal_capture_pop(); the fault hook opens every output;
 * a stop (hal_pulse_flush) takes back exactly the edges not emitted by its tick, from the pin
 * and from the consumer's queue, and the pin holds the level of the last one emitted;
 * hal_pulse_set_level changes the level at once (one edge, stamped now, or none). */
#include <string.h>

#include "hal/common/hal_internal.h"
#include "hal/hal_capture.h"
#include "hal/hal_pulse.h"
#include "hal/hal_time.h"
#include "hal/hal_vpin.h"
#include "tests/check.h"

/* fake hal_time.h: a 10 kHz step, and the time base's tick now */
uint32_t hal_step_period_ticks(void) { return 8400u; }
static uint64_t fake_now;
uint64_t hal_ticks_now(void) { return fake_now; }

/* Stop and start on output 4 with a consumer, then in the sink with more edges pending than
 * the pin's timeline holds. */
static void check_flush(void)
{
    hal_vpin_edge_t e;
    hal_pulse_pin_t pin;
    hal_vpin_attach(true);
    hal_pulse_begin();
    for (unsigned i = 0; i < 10u; i++) {             /* 1 0 1 0 ... at 0, 1000, ... 9000 */
        CHECK(hal_pulse_push(4u, 1000u * i, (i & 1u) == 0u));
    }
    fake_now = 4500u + 16800u;                       /* emitted: model ticks 0..4000 */
    hal_pulse_flush();
    hal_pulse_pin(4u, &pin);
    CHECK(pin.edges == 5u && pin.level == 1u && pin.last_tick == 4000u + 16800u);
    unsigned n = 0u;
    while (hal_vpin_pulse_pop(4u, &e)) {
        CHECK(e.tick <= fake_now && e.tick == 1000u * n + 16800u);
        n++;
    }
    CHECK(n == 5u);
    hal_pulse_stats_t st;
    hal_pulse_stats(4u, &st);
    CHECK(st.pushed == 10u);                         /* a stop takes back edges, not pushes */
    CHECK(hal_pulse_push(4u, 4600u, true) == true);  /* the level it holds: redundant */
    hal_pulse_stats(4u, &st);
    CHECK(st.redundant == 1u);
    hal_pulse_set_level(4u, false);                  /* one edge, now, not a push */
    hal_pulse_pin(4u, &pin);
    CHECK(pin.edges == 6u && pin.level == 0u && pin.last_tick == fake_now);
    hal_pulse_stats(4u, &st);
    CHECK(st.pushed == 10u);
    CHECK(hal_vpin_pulse_pop(4u, &e) && e.tick == fake_now && e.level == 0u);
    hal_pulse_set_level(4u, false);                  /* no change, no edge */
    hal_pulse_pin(4u, &pin);
    CHECK(pin.edges == 6u && !hal_vpin_pulse_pop(4u, &e));
    fake_now = 0u;                                   /* a new run: the level stays */
    hal_pulse_begin();
    hal_pulse_pin(4u, &pin);
    CHECK(pin.edges == 0u && pin.level == 0u && pin.last_tick == 0u);
    hal_pulse_stats(4u, &st);
    CHECK(st.pushed == 0u && st.redundant == 0u);

    hal_vpin_attach(false);
    for (unsigned i = 0; i < 100u; i++) {            /* 1 0 1 0 ... at 0, 100, ... 9900 */
        CHECK(hal_pulse_push(5u, 100u * i, (i & 1u) == 0u));
    }
    fake_now = 9000u + 16800u;                       /* the last 9 not emitted */
    hal_pulse_flush();
    hal_pulse_pin(5u, &pin);
    CHECK(pin.edges == 91u && pin.level == 1u && pin.last_tick == 9000u + 16800u);
    /* the record still has the last 32 emitted (edges 59..90), none taken back */
    uint64_t rec[HAL_PULSE_QUEUE];
    CHECK(hal_pulse_recent(5u, rec, HAL_PULSE_QUEUE) == HAL_PULSE_QUEUE);
    for (unsigned k = 0; k < HAL_PULSE_QUEUE; k++) {
        CHECK(rec[k] == 100u * (59u + k) + 16800u);
    }
    /* a stop that takes back the whole timeline (its 64 changes all pending, after 236 that
     * left it): the last change left shows, the one before the 64 */
    hal_pulse_reset();
    for (unsigned i = 0; i < 300u; i++) {            /* 1 0 1 0 ... at 0, 100, ... 29900 */
        CHECK(hal_pulse_push(5u, 100u * i, (i & 1u) == 0u));
    }
    fake_now = 100u * 235u + 16800u;                 /* changes 236..299 not emitted */
    hal_pulse_flush();
    hal_pulse_pin(5u, &pin);
    CHECK(pin.edges == 236u && pin.level == 0u && pin.last_tick == 100u * 235u + 16800u);
    CHECK(hal_pulse_recent(5u, rec, HAL_PULSE_QUEUE) == 0u);
    fake_now = 0u;
    hal_pulse_reset();
}

/* A step's edges in one call (hal_pulse_push_edges): each routed from its sensor signal to
 * its output, refused where the signal is out of range or the queue full (counted), redundant
 * where the level stays, in order; the same queues, pins and statistics as hal_pulse_push of
 * each edge in turn. */
static void check_batch(void)
{
    hal_vpin_edge_t e;
    hal_pulse_stats_t st;
    hal_pulse_reset();
    hal_vpin_attach(true);
    const hal_pulse_edge_t mixed[] = {
        {100u, 0u, 1u},  /* axle 0 A: output 0 */
        {150u, 1u, 1u},  /* axle 0 B: output 4 */
        {200u, 0u, 1u},  /* redundant */
        {250u, 8u, 1u},  /* no such signal: refused */
        {300u, 0u, 0u},
        {400u, 3u, 3u},  /* axle 1 B: output 5; the level is bit 0 */
        {500u, 6u, 1u},  /* axle 3 A: output 3 */
    };
    CHECK(hal_pulse_push_edges(mixed, 7u) == 1u);
    CHECK(hal_vpin_pulse_pop(0u, &e) && e.tick == 100u + 16800u && e.level == 1u && e.index == 0u);
    CHECK(hal_vpin_pulse_pop(0u, &e) && e.tick == 300u + 16800u && e.level == 0u);
    CHECK(!hal_vpin_pulse_pop(0u, &e));
    CHECK(hal_vpin_pulse_pop(4u, &e) && e.tick == 150u + 16800u && e.level == 1u && e.index == 4u);
    CHECK(hal_vpin_pulse_pop(5u, &e) && e.tick == 400u + 16800u && e.level == 1u && e.index == 5u);
    CHECK(hal_vpin_pulse_pop(3u, &e) && e.tick == 500u + 16800u && e.index == 3u);
    CHECK(!hal_vpin_pulse_pop(1u, &e) && !hal_vpin_pulse_pop(2u, &e) && !hal_vpin_pulse_pop(6u, &e));
    hal_pulse_stats(0u, &st);
    CHECK(st.pushed == 2u && st.redundant == 1u && st.dropped == 0u);
    CHECK(hal_pulse_push_edges(mixed, 0u) == 0u);   /* none: nothing changes */
    hal_pulse_stats(0u, &st);
    CHECK(st.pushed == 2u && st.redundant == 1u && hal_pulse_pending(0u) == 0u);

    /* A full queue: 32 accepted, then high refused, low redundant, high refused. */
    hal_pulse_edge_t full[HAL_PULSE_QUEUE + 3u];
    for (unsigned i = 0; i < HAL_PULSE_QUEUE + 3u; i++) {
        full[i] = (hal_pulse_edge_t){i, 2u, (uint8_t)((i & 1u) == 0u)}; /* axle 1 A: output 1 */
    }
    CHECK(hal_pulse_push_edges(full, HAL_PULSE_QUEUE + 3u) == 2u);
    hal_pulse_stats(1u, &st);
    CHECK(st.pushed == HAL_PULSE_QUEUE && st.dropped == 2u && st.redundant == 1u &&
          hal_pulse_pending(1u) == HAL_PULSE_QUEUE);

    /* A long mixed sequence, with a consumer that lags (queues fill, edges are refused): the
     * batch and single pushes leave the same pins, queues and statistics. */
    enum { N = 600 };
    static hal_pulse_edge_t seq[N];
    uint32_t x = 12345u;
    for (unsigned i = 0; i < N; i++) {
        x = x * 1103515245u + 12345u;
        seq[i] = (hal_pulse_edge_t){1000u + 7u * i, (uint8_t)((x >> 16) % 9u),
                                    (uint8_t)((x >> 8) & 3u)};
    }
    hal_vpin_pin_t pin_b[HAL_PULSE_MAX], pin_s[HAL_PULSE_MAX];
    hal_pulse_stats_t st_b[HAL_PULSE_MAX], st_s[HAL_PULSE_MAX];
    uint64_t pop_b[HAL_PULSE_MAX] = {0}, pop_s[HAL_PULSE_MAX] = {0};
    unsigned refused_b = 0u, refused_s = 0u;
    for (unsigned pass = 0; pass < 2u; pass++) {
        hal_pulse_reset();
        hal_vpin_attach(true);
        uint64_t *pop = pass == 0u ? pop_b : pop_s;
        for (unsigned i = 0; i < N; i += 20u) {
            if (pass == 0u) {
                refused_b += hal_pulse_push_edges(&seq[i], 20u);
            } else {
                for (unsigned k = i; k < i + 20u; k++) {
                    const unsigned sig = seq[k].signal;
                    refused_s += sig < HAL_PULSE_MAX &&
                                         hal_pulse_push(HAL_PULSE_OF_SIGNAL(sig), seq[k].tick,
                                                        (seq[k].level & 1u) != 0u)
                                     ? 0u
                                     : 1u;
                }
            }
            for (unsigned o = 0; o < HAL_PULSE_MAX; o++) {
                if ((i / 20u + o) % 3u == 0u && hal_vpin_pulse_pop(o, &e)) {
                    pop[o] = pop[o] * 31u + e.tick * 2u + e.level + 97u * e.index;
                }
            }
        }
        for (unsigned o = 0; o < HAL_PULSE_MAX; o++) {
            hal_vpin_pulse_pin(o, pass == 0u ? &pin_b[o] : &pin_s[o]);
            hal_pulse_stats(o, pass == 0u ? &st_b[o] : &st_s[o]);
            while (hal_vpin_pulse_pop(o, &e)) {
                pop[o] = pop[o] * 31u + e.tick * 2u + e.level + 97u * e.index;
            }
        }
    }
    CHECK(refused_b == refused_s && refused_b > 0u);
    unsigned dropped = 0u;
    for (unsigned o = 0; o < HAL_PULSE_MAX; o++) {
        CHECK(pin_b[o].level == pin_s[o].level && pin_b[o].edges == pin_s[o].edges &&
              pin_b[o].last_tick == pin_s[o].last_tick && pop_b[o] == pop_s[o]);
        CHECK(st_b[o].pushed == st_s[o].pushed && st_b[o].dropped == st_s[o].dropped &&
              st_b[o].redundant == st_s[o].redundant);
        dropped += st_b[o].dropped;
    }
    CHECK(dropped > 0u && dropped < refused_b); /* refusals of both kinds */
    hal_pulse_reset();
}

/* hal_vpin_pulse_pop_each: one edge of each output not skipped whose queue holds one, into
 * its own slot; the outputs popped as bits; a skipped output's slot and queue untouched. */
static void check_pop_each(void)
{
    hal_vpin_edge_t e[HAL_PULSE_MAX];
    hal_pulse_reset();
    hal_vpin_attach(true);
    CHECK(hal_vpin_pulse_pop_each(0u, e) == 0u);    /* every queue empty */
    CHECK(hal_pulse_push(0u, 100u, true) && hal_pulse_push(3u, 200u, true) &&
          hal_pulse_push(3u, 300u, false) && hal_pulse_push(5u, 400u, true) &&
          hal_pulse_push(7u, 500u, true));
    memset(e, 0, sizeof e);
    e[5].tick = 77u;
    CHECK(hal_vpin_pulse_pop_each(1u << 5, e) == ((1u << 0) | (1u << 3) | (1u << 7)));
    CHECK(e[0].tick == 100u + 16800u && e[0].index == 0u && e[0].level == 1u);
    CHECK(e[3].tick == 200u + 16800u && e[3].index == 3u && e[3].level == 1u);
    CHECK(e[7].tick == 500u + 16800u && e[7].index == 7u);
    CHECK(e[5].tick == 77u && hal_pulse_pending(5u) == 1u && hal_pulse_pending(3u) == 1u);
    CHECK(hal_vpin_pulse_pop_each(0u, e) == ((1u << 3) | (1u << 5)));
    CHECK(e[3].tick == 300u + 16800u && e[3].level == 0u && e[5].tick == 400u + 16800u);
    CHECK(hal_vpin_pulse_pop_each(0u, e) == 0u);
    hal_pulse_reset();
}

int main(void)
{
    hal_vpin_edge_t e;
    hal_pulse_stats_t st;
    hal_vpin_attach(true);
    CHECK(hal_pulse_latency_ticks() == 16800u);

    uint64_t t = 1000u;
    for (unsigned i = 0; i < 10u; i++) {
        CHECK(hal_pulse_push(0u, t + 500u * i, (i & 1u) == 0u));
    }
    CHECK(hal_pulse_pending(0u) == 10u);
    for (unsigned i = 0; i < 10u; i++) {
        CHECK(hal_vpin_pulse_pop(0u, &e));
        CHECK(e.tick == t + 500u * i + 16800u && e.level == ((i & 1u) == 0u) && e.index == 0u);
    }
    CHECK(!hal_vpin_pulse_pop(0u, &e));

    CHECK(hal_pulse_push(1u, 10u, false));          /* already low */
    CHECK(!hal_vpin_pulse_pop(1u, &e));
    hal_pulse_stats(1u, &st);
    CHECK(st.redundant == 1u && st.pushed == 0u);

    unsigned ok = 0u;
    for (unsigned i = 0; i < HAL_PULSE_QUEUE + 3u; i++) {
        ok += hal_pulse_push(7u, i, (i & 1u) == 0u) ? 1u : 0u;
    }
    hal_pulse_stats(7u, &st);
    /* 32 accepted (the last one low); then high refused, low redundant (the pin never went
     * high: a refused edge does not change the level), high refused */
    CHECK(ok == HAL_PULSE_QUEUE + 1u && st.pushed == HAL_PULSE_QUEUE && st.dropped == 2u &&
          st.redundant == 1u);
    CHECK(hal_vpin_pulse_pop(7u, &e) && e.level == 1u);
    CHECK(hal_pulse_push(7u, 100u, true));          /* room again */
    hal_vpin_pin_t pin;
    hal_vpin_pulse_pin(7u, &pin);
    CHECK(pin.level == 1u && pin.edges == HAL_PULSE_QUEUE + 1u);

    CHECK(!hal_pulse_push(8u, 0u, true));           /* no such output */

    hal_vpin_attach(false);
    for (unsigned i = 0; i < 1000u; i++) {
        CHECK(hal_pulse_push(3u, i, (i & 1u) == 0u));
    }
    hal_vpin_pulse_pin(3u, &pin);
    CHECK(hal_pulse_pending(3u) == 0u && pin.edges == 1000u && pin.level == 0u &&
          pin.last_tick == 999u + 16800u);

    hal_capture_event_t ev;
    CHECK(hal_vpin_drive(0u, 5u, true) && hal_vpin_drive(7u, 6u, true) &&
          hal_vpin_drive(0u, 9u, false));
    CHECK(hal_capture_pop(&ev) && ev.line == 0u && ev.tick == 5u && ev.level == 1u);
    CHECK(hal_capture_pop(&ev) && ev.line == 7u && ev.tick == 6u && ev.level == 1u);
    CHECK(hal_capture_pop(&ev) && ev.line == 0u && ev.tick == 9u && ev.level == 0u);
    CHECK(!hal_capture_pop(&ev));
    CHECK(!hal_capture_level(0u) && hal_capture_level(7u));
    unsigned accepted = 0u;
    for (unsigned i = 0; i < HAL_CAPTURE_QUEUE + 5u; i++) {
        accepted += hal_vpin_drive(2u, i, (i & 1u) == 0u) ? 1u : 0u;
    }
    hal_capture_stats_t cs;
    hal_capture_stats(&cs);
    CHECK(accepted == HAL_CAPTURE_QUEUE && cs.dropped == 5u);
    /* The line that found the queue full is off (one `masked`) until half the queue is free;
     * an edge meanwhile is lost too; then one event carries the level of its last edge. */
    CHECK(cs.masked == 1u && hal_capture_level(2u));
    CHECK(!hal_vpin_drive(2u, 100u, false) && !hal_capture_level(2u));
    unsigned popped = 0u;
    while (popped < HAL_CAPTURE_QUEUE / 2u - 1u && hal_capture_pop(&ev)) {
        popped++;
    }
    CHECK(!hal_vpin_drive(2u, 101u, true));      /* still off: room for fewer than half */
    hal_capture_event_t last = {0u, 0u, 0u};
    while (hal_capture_pop(&ev)) {
        popped++;
        last = ev;
    }
    hal_capture_stats(&cs);
    CHECK(popped == HAL_CAPTURE_QUEUE + 1u && last.line == 2u && last.tick == 101u &&
          last.level == 1u && cs.dropped == 7u && cs.masked == 1u);
    CHECK(hal_vpin_drive(2u, 102u, false) && hal_capture_pop(&ev) && ev.tick == 102u);

    /* A take: up to HAL_CAPTURE_TAKE events in arrival order across the ring's wrap (the tail
     * is past the queue's size by now), the rest left for the next; none from an empty one. */
    hal_capture_event_t batch[HAL_CAPTURE_TAKE];
    for (unsigned i = 0; i < HAL_CAPTURE_TAKE + 3u; i++) {
        CHECK(hal_vpin_drive(i % HAL_CAPTURE_MAX, 200u + i, (i & 1u) == 0u));
    }
    CHECK(hal_capture_take(batch) == HAL_CAPTURE_TAKE);
    bool in_order = true;
    for (unsigned k = 0; k < HAL_CAPTURE_TAKE; k++) {
        in_order = in_order && batch[k].line == k % HAL_CAPTURE_MAX &&
                   batch[k].tick == 200u + k && batch[k].level == ((k & 1u) == 0u);
    }
    CHECK(in_order);
    CHECK(hal_capture_take(batch) == 3u && batch[0].tick == 200u + HAL_CAPTURE_TAKE &&
          batch[2].tick == 202u + HAL_CAPTURE_TAKE);
    CHECK(hal_capture_take(batch) == 0u);
    /* A full queue masks line 6; the take that leaves half the queue free turns it on again,
     * its event (its last edge's level) behind the events still queued. */
    for (unsigned i = 0; i < HAL_CAPTURE_QUEUE; i++) {
        CHECK(hal_vpin_drive(5u, 300u + i, (i & 1u) == 0u));
    }
    CHECK(!hal_vpin_drive(6u, 400u, true) && (hal_vpin_masked_lines() & (1u << 6)) != 0u);
    unsigned taken = 0u;
    while (taken + HAL_CAPTURE_TAKE < HAL_CAPTURE_QUEUE / 2u) {
        taken += hal_capture_take(batch);
    }
    CHECK((hal_vpin_masked_lines() & (1u << 6)) != 0u);  /* fewer than half free */
    taken += hal_capture_take(batch);
    CHECK(taken == HAL_CAPTURE_QUEUE / 2u && hal_vpin_masked_lines() == 0u);
    unsigned n = 0u;
    while (taken < HAL_CAPTURE_QUEUE) {
        n = hal_capture_take(batch);
        taken += n;
    }
    CHECK(taken == HAL_CAPTURE_QUEUE && batch[n - 1u].line == 5u);
    CHECK(hal_capture_take(batch) == 1u && batch[0].line == 6u && batch[0].tick == 400u &&
          batch[0].level == 1u);

    hal_plat_outputs_safe();
    unsigned open = 0u;
    for (unsigned i = 0; i < HAL_PULSE_MAX; i++) {
        open += hal_pulse_is_open(i) ? 1u : 0u;
    }
    CHECK(open == HAL_PULSE_MAX);
    hal_pulse_reset();
    CHECK(!hal_pulse_is_open(0u));
    check_flush();
    check_batch();
    check_pop_each();
    return check_report("test_hal_vpin");
}
