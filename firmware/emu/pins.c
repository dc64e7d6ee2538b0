#include "firmware/emu/pins.h"

#include "hal/hal_bench.h"
#include "hal/hal_capture.h"

#include <stddef.h>

void pins_connect(const struct sim *s)
{
    hal_pulse_begin();
    if (s->cfg.wsp == WSP_REF) {
        hal_bench_config_t bc = {(uint32_t)s->cfg.teeth, 2.0f * s->cfg.wheel_radius,
                                 (uint32_t)s->consts.n_cyl, s->cfg.v0_kmh / 3.6f, s->timer_hz,
                                 (uint32_t)s->cfg.wsp_variant};
        (void)hal_bench_start(&bc);      /* false on the board: the real unit is on the pins */
    } else {
        hal_bench_stop();
    }
}

void pins_capture_start(struct sim *s)
{
    hal_capture_event_t ev;
    while (hal_capture_pop(&ev)) {
    }
    for (uint32_t line = 0; line < hal_capture_count(); line++) {
        if (hal_capture_level(line)) {
            sim_drive_edge(s, line, 0u, 1u);
        }
    }
}

uint32_t pins_prime(const struct sim *s)
{
    uint32_t open_mask = 0u;
    for (uint32_t o = 0; o < TOOTH_MAX_OUTPUTS; o++) {
        unsigned p = pins_pulse_out(o);
        if (p >= hal_pulse_count()) {
            continue;
        }
        bool open = tooth_open_due(&s->tooth, o);
        bool level = tooth_level_due(&s->tooth, o) != 0u;
        hal_pulse_pin_t pin;
        hal_pulse_pin(p, &pin);
        if ((pin.level != 0u) != level) {
            (void)hal_pulse_push(p, 0u, level);   /* the queues are empty at the start */
        }
        if (open != hal_pulse_is_open(p)) {
            hal_pulse_set_open(p, open);
        }
        open_mask |= open ? 1u << o : 0u;
    }
    return open_mask;
}

/* An event stamped more than two steps ahead of the model cannot be real (a stale or wrapped
 * stamp): refused and counted, so the valve decoder never jumps ahead. One of a period before
 * the last one waited in the queue: counted (the valve decoder takes it as arriving now,
 * valve.h). With P the step period, the usual event is stamped in [now, now + P) (the next
 * step's period, hal_capture.h): one unsigned test, tick - now <= 2P. The decoder's last
 * update was at sim_tick(s) (sim_step), so such an event is not behind it
 * (vdec_edge_current()); any other goes through vdec_edge(), as sim_drive_edge() does. */
static inline void capture_in(struct vdec *d, struct pins_counts *c, const hal_capture_event_t *e,
                              uint64_t now, uint64_t p)
{
    if (e->tick - now > 2u * p) {
        if (e->tick > now + 2u * p) {        /* ahead */
            c->capture_ahead++;
            return;
        }
        if (e->tick + p < now) {             /* before now - P */
            c->capture_late++;
        }
        (void)vdec_edge(d, e->line, e->tick, e->level != 0u);
    } else {
        (void)vdec_edge_current(d, e->line, e->tick, e->level != 0u);
    }
    c->capture_events++;
}

/* The events after a take's first, ev[1..n), then further takes up to PINS_CAPTURE_PER_STEP
 * events in all. Apart from pins_in(): the usual step has one event. */
__attribute__((noinline)) static void capture_more(struct sim *s, struct pins_counts *c,
                                                   hal_capture_event_t *ev, unsigned n)
{
    const uint64_t now = sim_tick(s);
    const uint64_t p = s->ticks_per_step;
    unsigned takes = PINS_CAPTURE_PER_STEP / PINS_CAPTURE_TAKE;
    unsigned i = 1u;
    for (;;) {
        for (; i < n; i++) {
            capture_in(&s->dec, c, &ev[i], now, p);
        }
        if (n != PINS_CAPTURE_TAKE) {
            return;
        }
        if (--takes == 0u) {
            c->capture_deferred++;
            return;
        }
        n = hal_capture_take(ev);
        i = 0u;
    }
}

/* The events come in takes of PINS_CAPTURE_TAKE: one take for the usual single event. */
void pins_in(struct sim *s, struct pins_counts *c)
{
    hal_capture_event_t ev[PINS_CAPTURE_TAKE];
    const unsigned n = hal_capture_take(ev);
    if (n == 0u) {
        return;                       /* most steps: the drive lines did not switch */
    }
    capture_in(&s->dec, c, &ev[0], sim_tick(s), s->ticks_per_step);
    if (n != 1u) {
        capture_more(s, c, ev, n);
    }
}

/* The tooth engine's edges are the HAL's batch records (same members, same places), its
 * outputs the HAL's sensor signals: the step's edges go out as the engine wrote them. */
_Static_assert(sizeof(struct tooth_edge) == sizeof(hal_pulse_edge_t) &&
                   offsetof(struct tooth_edge, tick) == offsetof(hal_pulse_edge_t, tick) &&
                   offsetof(struct tooth_edge, output) == offsetof(hal_pulse_edge_t, signal) &&
                   offsetof(struct tooth_edge, level) == offsetof(hal_pulse_edge_t, level),
               "pins_out: struct tooth_edge laid out as hal_pulse_edge_t");

void pins_out(const struct sim *s, struct pins_counts *c)
{
    if (s->n_edges > 0) {
        c->pulse_refused +=
            hal_pulse_push_edges((const hal_pulse_edge_t *)s->edges, (unsigned)s->n_edges);
    }
}

/* Step k runs when its model interval [kP, (k+1)P) ends (hal_time.h), so the next step runs
 * one period after this step's end tick and reads what the unit drove up to then, as a board's
 * step drains what its capture timer stamped before it. After a run's last step there is no
 * next one: the unit is run to the run's end. */
void pins_bench(const struct sim *s)
{
    uint64_t now = sim_tick(s);
    hal_bench_step(s->running ? now + s->ticks_per_step : now);
}
