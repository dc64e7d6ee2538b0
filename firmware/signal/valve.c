/* Valve drive-line decoder; filter and conventions in firmware/signal/valve.h.
 *
 * A line's filter only changes at an edge or at the tick `at` its current level reaches a filter
 * time, so that tick is what is kept: a rising edge sets it to the energise tick (the edge plus
 * the high time still missing, `need`), a falling edge to the end of t_off quiet (de-energising,
 * or forgetting a partial accumulation, whose `need` it keeps), and it is reached ("fired") by
 * the first edge or update at or after it. Transition ticks are therefore exact, not rounded to
 * the update times, and how edges and updates interleave does not matter. vdec_update() has
 * nothing to do before the earliest `at` (`next_due`) unless an edge fired a change that is
 * still to be reported (it clears `next_due`): most steps, as drive lines switch rarely. Valves
 * are recombined only when one of their lines' filtered levels differs from what was last
 * reported. */
#include "firmware/signal/valve.h"

/* Valve state from its hold (bit 0) and vent (bit 1) lines' filtered levels: FILL, HOLD, FAULT,
 * VENT for 0..3 is the Gray code of the pair. */
static enum vdec_state combine(uint32_t pair)
{
    return (enum vdec_state)(pair ^ (pair >> 1));
}

void vdec_default_config(struct vdec_config *cfg, uint32_t valves, uint32_t timer_hz)
{
    if (cfg == NULL) {
        return;
    }
    cfg->valves = valves;
    cfg->t_on_ticks = (uint64_t)VDEC_DEFAULT_T_ON_US * timer_hz / 1000000u;
    cfg->t_off_ticks = (uint64_t)VDEC_DEFAULT_T_OFF_US * timer_hz / 1000000u;
}

int vdec_init(struct vdec *d, const struct vdec_config *cfg, uint64_t tick)
{
    if (d == NULL || cfg == NULL || cfg->valves < 1u || cfg->valves > VDEC_MAX_VALVES ||
        cfg->t_on_ticks < 1u || cfg->t_on_ticks > VDEC_MAX_FILTER_TICKS ||
        cfg->t_off_ticks < 1u || cfg->t_off_ticks > VDEC_MAX_FILTER_TICKS) {
        return VDEC_ERR_ARG;
    }
    *d = (struct vdec){0};
    d->cfg = *cfg;
    for (uint32_t i = 0; i < VDEC_MAX_LINES; i++) {
        d->line[i].since = tick;
        d->line[i].at = UINT64_MAX;
        d->line[i].need = cfg->t_on_ticks;
        d->changed_at[i] = tick;
    }
    for (uint32_t v = 0; v < VDEC_MAX_VALVES; v++) {
        d->valve[v].state = VDEC_FILL;
        d->valve[v].changed_at = tick;
    }
    d->updated = tick;
    d->next_due = UINT64_MAX;
    return 0;
}

int vdec_edge_in(struct vdec *d, uint32_t line, uint64_t tick, uint8_t level)
{
    return (d != NULL && vdec_edge(d, line, tick, level != 0u)) ? 0 : VDEC_ERR_ARG;
}

size_t vdec_edges_in(struct vdec *d, const struct vdec_edge *edges, size_t n)
{
    size_t rejected = 0;
    for (size_t i = 0; i < n; i++) {
        if (edges == NULL || vdec_edge_in(d, edges[i].line, edges[i].tick, edges[i].level) != 0) {
            rejected++;
        }
    }
    return rejected;
}

bool vdec_evaluate(struct vdec *d, uint64_t now)
{
    uint64_t next = UINT64_MAX;
    /* the levels in registers over the lines, stored once */
    const uint32_t raw = d->raw;
    const uint64_t t_on = d->cfg.t_on_ticks;
    uint32_t energised = d->energised;
    for (uint32_t i = 0; i < 2u * d->cfg.valves; i++) {
        struct vdec_line *l = &d->line[i];
        if (l->at <= now) {
            energised = vdec_fire(d, l, i, raw, energised, t_on);
        }
        next = l->at < next ? l->at : next;
    }
    d->next_due = next;
    d->energised = energised;
    uint32_t diff = energised ^ d->reported;
    const bool changed = diff != 0u;
    d->reported = energised;
    for (uint32_t v = 0; diff != 0u; v++, diff >>= 2) {
        if ((diff & 3u) == 0u) {
            continue; /* neither line changed */
        }
        /* a pair differing from the last reported one is a new state: combine() is one-to-one;
         * it began at the later of the two lines' last changes */
        struct vdec_valve *out = &d->valve[v];
        uint64_t hold = d->changed_at[VDEC_LINE_HOLD(v)], vent = d->changed_at[VDEC_LINE_VENT(v)];
        out->state = combine((energised >> VDEC_LINE_HOLD(v)) & 3u);
        out->changed_at = hold > vent ? hold : vent;
        out->changes++;
        if (out->state == VDEC_FAULT) {
            out->faults++;
        }
    }
    return changed;
}

uint64_t vdec_changed_at(const struct vdec *d, uint32_t valve)
{
    return (d != NULL && valve < VDEC_MAX_VALVES) ? d->valve[valve].changed_at : 0u;
}

uint32_t vdec_change_count(const struct vdec *d, uint32_t valve)
{
    return (d != NULL && valve < VDEC_MAX_VALVES) ? d->valve[valve].changes : 0u;
}

uint32_t vdec_fault_count(const struct vdec *d, uint32_t valve)
{
    return (d != NULL && valve < VDEC_MAX_VALVES) ? d->valve[valve].faults : 0u;
}

bool vdec_line_energised(const struct vdec *d, uint32_t line)
{
    return d != NULL && line < VDEC_MAX_LINES && ((d->energised >> line) & 1u) != 0u;
}
