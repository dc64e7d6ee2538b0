/* The step's drive-line input (pins_in, firmware/emu/pins.c) on the virtual pin bus: events
 * queued with hal_vpin_drive() at chosen ticks around the model's time `now`, then one
 * pins_in(). What it checks:
 *   - an event stamped beyond now + 2P (P the step period) is refused (capture_ahead) and
 *     never reaches the valve decoder; one at now + 2P is taken;
 *   - one before now - P is counted late (capture_late) and still taken; one in [now - P, now)
 *     is neither;
 *   - every taken event leaves the decoder exactly as vdec_edge_in() leaves a copy of it fed
 *     the same events (its own late count included: the usual event, in [now, now + 2P], goes
 *     the decoder's short way, vdec_edge_current());
 *   - the takes: more events than one take holds are all taken; a full queue is taken up to
 *     PINS_CAPTURE_PER_STEP and the step counted in capture_deferred, the rest left. */
#include <string.h>

#include "firmware/emu/pins.h"
#include "firmware/emu/sim.h"
#include "hal/hal_time.h"
#include "hal/hal_vpin.h"
#include "tests/check.h"

#define P 8400u /* ticks per step at 10 kHz, 84 MHz */

uint32_t hal_step_period_ticks(void) { return P; }
uint64_t hal_ticks_now(void) { return 0u; }

static struct sim s;
static struct vdec ref;

static bool same_decoder(const struct vdec *a, const struct vdec *b)
{
    bool same = a->raw == b->raw && a->energised == b->energised && a->next_due == b->next_due;
    for (uint32_t i = 0; i < VDEC_MAX_LINES; i++) {
        const struct vdec_line *x = &a->line[i], *y = &b->line[i];
        same = same && x->since == y->since && x->at == y->at && x->need == y->need &&
               x->edges == y->edges && x->late == y->late &&
               a->changed_at[i] == b->changed_at[i];
    }
    return same;
}

/* An event queued on the bus and, unless `ahead`, fed to the reference decoder. */
static void drive(unsigned line, uint64_t tick, bool level, bool ahead)
{
    CHECK(hal_vpin_drive(line, tick, level));
    if (!ahead) {
        CHECK(vdec_edge_in(&ref, line, tick, level) == 0);
    }
}

int main(void)
{
    const char *why = NULL;
    sim_init(&s);
    CHECK(sim_start(&s, &why) == 0);
    CHECK(s.ticks_per_step == P);
    hal_vpin_attach(false);
    /* The model at step 100, its decoder updated there (as sim_step leaves it). */
    const uint64_t now = 100u * (uint64_t)P;
    s.tick = now;
    (void)vdec_update(&s.dec, now);
    ref = s.dec;
    struct pins_counts c;
    memset(&c, 0, sizeof c);

    drive(0u, now + 10u, true, false);           /* the usual: this step's period */
    drive(1u, now + 2u * P + 1u, true, true);    /* ahead: refused */
    drive(1u, now + 2u * P, true, false);        /* the last tick taken */
    drive(2u, now - 5u, true, false);            /* in [now - P, now): taken, not late */
    drive(3u, now - P - 1u, true, false);        /* late: counted, taken */
    drive(0u, now + 5u, false, false);           /* older than its line's last edge */
    pins_in(&s, &c);
    CHECK(c.capture_ahead == 1u && c.capture_late == 1u && c.capture_events == 5u &&
          c.capture_deferred == 0u);
    CHECK(same_decoder(&s.dec, &ref));
    CHECK(s.dec.line[0].late == 1u && s.dec.line[2].late == 1u && s.dec.line[1].edges == 1u);
    hal_capture_event_t ev;
    CHECK(!hal_capture_pop(&ev));

    /* More than a take: all of them, in two takes. */
    memset(&c, 0, sizeof c);
    for (unsigned i = 0; i < PINS_CAPTURE_TAKE + 3u; i++) {
        drive(i % 4u, now + 100u + i, (i & 4u) == 0u, false);
    }
    pins_in(&s, &c);
    CHECK(c.capture_events == PINS_CAPTURE_TAKE + 3u && c.capture_deferred == 0u &&
          c.capture_ahead == 0u && c.capture_late == 0u);
    CHECK(same_decoder(&s.dec, &ref));

    /* A full queue and one more: PINS_CAPTURE_PER_STEP taken, the step counted deferred; the
     * line that found the queue full comes back with its level at the next step. */
    memset(&c, 0, sizeof c);
    for (unsigned i = 0; i < HAL_CAPTURE_QUEUE; i++) {
        drive(i % 4u, now + 200u + i, (i & 1u) == 0u, false);
    }
    CHECK(!hal_vpin_drive(0u, now + 300u, true));
    pins_in(&s, &c);
    CHECK(c.capture_events == PINS_CAPTURE_PER_STEP && c.capture_deferred == 1u);
    CHECK(same_decoder(&s.dec, &ref));
    CHECK(hal_capture_pop(&ev) && ev.line == 0u && ev.tick == now + 300u && ev.level == 1u);
    CHECK(!hal_capture_pop(&ev));
    return check_report("test_pins");
}
