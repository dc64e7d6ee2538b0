#include "firmware/emu/pins.h"

#include "hal/hal_bench.h"
#include "hal/hal_capture.h"

void pins_connect(const struct sim *s)
{
    hal_pulse_reset();
    if (s->cfg.wsp == WSP_REF) {
        hal_bench_config_t bc = {(uint32_t)s->cfg.teeth, 2.0f * s->cfg.wheel_radius,
                                 (uint32_t)s->consts.n_cyl, s->cfg.v0_kmh / 3.6f, s->timer_hz};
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

/* The pins were reset low; each output the tooth engine starts high is driven high at model
 * tick 0 (emitted after the pulse latency like every edge). */
void pins_prime(struct sim *s, struct pins_counts *c)
{
    for (uint32_t o = 0; o < TOOTH_MAX_OUTPUTS; o++) {
        if (tooth_output_active(&s->tooth, o) && tooth_level(&s->tooth, o) &&
            !hal_pulse_push(pins_pulse_out(o), 0u, true)) {
            c->pulse_refused++;
        }
    }
}

/* An event stamped more than two steps ahead of the model cannot be real (a stale or wrapped
 * stamp): refused and counted, so the valve decoder never jumps ahead. */
void pins_in(struct sim *s, struct pins_counts *c)
{
    uint64_t ahead = sim_tick(s) + 2u * s->ticks_per_step;
    hal_capture_event_t ev;
    while (hal_capture_pop(&ev)) {
        if (ev.tick > ahead) {
            c->capture_ahead++;
            continue;
        }
        sim_drive_edge(s, ev.line, ev.tick, ev.level);
        c->capture_events++;
    }
}

void pins_out(const struct sim *s, struct pins_counts *c)
{
    for (int k = 0; k < s->n_edges; k++) {
        const struct tooth_edge *e = &s->edges[k];
        if (!hal_pulse_push(pins_pulse_out(e->output), e->tick, e->level != 0u)) {
            c->pulse_refused++;
        }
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
