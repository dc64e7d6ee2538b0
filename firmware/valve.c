/* Valve drive-line decoder; filter and conventions in firmware/valve.h.
 *
 * Each line's filter is advanced lazily over intervals of constant raw level: at every edge
 * (up to the edge's tick, with the old level) and at every vdec_update() (up to now). Splitting
 * an interval anywhere gives the same result, so the outcome does not depend on how edges and
 * updates interleave, and transition ticks are exact (not rounded to the update times).
 * The same property lets vdec_update() evaluate only the lines that had an edge or whose filter
 * can reach a transition by now (its `due`), and skip the update altogether while there are
 * none: most steps, as drive lines switch rarely. */
#include "firmware/valve.h"

static void line_advance(struct vdec_line *l, const struct vdec_config *c, uint64_t t)
{
    if (t <= l->since) {
        return;
    }
    if (l->raw != 0u) {
        if (!l->energised) {
            uint64_t missing = c->t_on_ticks - l->high_acc; /* > 0 while de-energised */
            uint64_t span = t - l->since;
            if (span >= missing) {
                l->energised = true;
                l->changed_at = l->since + missing;
                l->high_acc = 0u;
            } else {
                l->high_acc += span;
            }
        }
    } else {
        /* quiet for t_off ends both an energised period and a partial accumulation */
        uint64_t quiet_at = l->low_since + c->t_off_ticks;
        if (t >= quiet_at) {
            if (l->energised) {
                l->energised = false;
                l->changed_at = quiet_at;
            }
            l->high_acc = 0u;
        }
    }
    l->since = t;
}

/* Earliest tick at which this line's filter changes if no edge comes: energising after the
 * missing high time, or the end of t_off quiet (de-energising, or forgetting a partial
 * accumulation); never for a quiet, de-energised low line. */
static uint64_t line_due(const struct vdec_line *l, const struct vdec_config *c)
{
    if (l->raw != 0u) {
        return l->energised ? UINT64_MAX : l->since + (c->t_on_ticks - l->high_acc);
    }
    return (l->energised || l->high_acc != 0u) ? l->low_since + c->t_off_ticks : UINT64_MAX;
}

static enum vdec_state combine(bool hold, bool vent)
{
    if (vent) {
        return hold ? VDEC_VENT : VDEC_FAULT;
    }
    return hold ? VDEC_HOLD : VDEC_FILL;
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
        d->line[i].low_since = tick;
        d->line[i].changed_at = tick;
        d->line[i].due = UINT64_MAX;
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
    if (d == NULL || line >= 2u * d->cfg.valves) {
        return VDEC_ERR_ARG;
    }
    struct vdec_line *l = &d->line[line];
    /* What is evaluated: up to the line's last edge or the last update (a skipped update
     * evaluated nothing, but what it would have found is fixed all the same). */
    uint64_t done = l->since > d->updated ? l->since : d->updated;
    if (tick < done) {
        tick = done; /* the past already reported cannot change: take it as now */
        l->late++;
    }
    d->edged |= 1u << line;
    line_advance(l, &d->cfg, tick);
    uint8_t lv = level != 0u ? 1u : 0u;
    if (lv != l->raw) {
        l->raw = lv;
        if (lv == 0u) {
            l->low_since = tick;
        }
    }
    l->edges++;
    return 0;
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

void vdec_update(struct vdec *d, uint64_t now)
{
    if (d == NULL) {
        return;
    }
    if (now > d->updated) {
        d->updated = now;
    }
    if (d->edged == 0u && now < d->next_due) {
        return; /* no filter changes before next_due: the states stand */
    }
    uint32_t done = d->edged; /* lines evaluated now, bit per line */
    d->edged = 0u;
    uint64_t next = UINT64_MAX;
    for (uint32_t i = 0; i < 2u * d->cfg.valves; i++) {
        struct vdec_line *l = &d->line[i];
        if (((done >> i) & 1u) != 0u || l->due <= now) {
            line_advance(l, &d->cfg, now);
            l->due = line_due(l, &d->cfg);
            done |= 1u << i;
        }
        next = l->due < next ? l->due : next;
    }
    d->next_due = next;
    for (uint32_t v = 0; v < d->cfg.valves; v++) {
        if (((done >> VDEC_LINE_HOLD(v)) & 3u) == 0u) {
            continue; /* neither line evaluated: neither changed */
        }
        const struct vdec_line *hold = &d->line[VDEC_LINE_HOLD(v)];
        const struct vdec_line *vent = &d->line[VDEC_LINE_VENT(v)];
        enum vdec_state s = combine(hold->energised, vent->energised);
        struct vdec_valve *out = &d->valve[v];
        if (s != out->state) {
            out->state = s;
            /* the current combination began at the later of the two lines' last changes */
            out->changed_at = hold->changed_at > vent->changed_at ? hold->changed_at
                                                                  : vent->changed_at;
            out->changes++;
            if (s == VDEC_FAULT) {
                out->faults++;
            }
        }
    }
}

enum vdec_state vdec_state_of(const struct vdec *d, uint32_t valve)
{
    return (d != NULL && valve < VDEC_MAX_VALVES) ? d->valve[valve].state : VDEC_FILL;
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
    return d != NULL && line < VDEC_MAX_LINES && d->line[line].energised;
}
