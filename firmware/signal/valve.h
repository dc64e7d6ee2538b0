/* Valve drive-line decoder: timestamped edges of the ASCU's dump-valve coil drive lines ->
 * filtered valve state per model step. Pure C11, no I/O, no globals, no allocation.
 *
 * Lines. Each dump valve has a hold coil line and a vent coil line; up to VDEC_MAX_VALVES
 * valves (2 by default: one per bogie; 4 for per-axle valves). Line numbering:
 *   line 2v = hold coil of valve v,  line 2v+1 = vent coil of valve v.
 * Input capture delivers (line, tick, new level) for both edges, in time order per line
 * (lines may interleave in any order). A line never seen is low (de-energised) since init.
 * The HAL can feed a line's level at start-up as an edge at the init tick.
 *
 * Filter, per line (asymmetric, retriggerable; ticks of the input-capture timer):
 *   - The line is "active" unless it has been continuously low for t_off.
 *   - De-energised -> energised once the line has been HIGH FOR A TOTAL OF t_on since it
 *     became active (high time accumulates across short low gaps, so contact bounce on closing
 *     and a drive that chops from the start both count; a single glitch shorter than t_on
 *     followed by t_off of quiet is forgotten).
 *   - Energised -> de-energised once the line has been CONTINUOUSLY LOW for t_off.
 *   t_off must exceed the longest low phase of a chopped holding drive (1 kHz at 20 % duty:
 *   0.8 ms) and the longest gap inside a contact-bounce burst; t_on must exceed the longest
 *   isolated glitch.
 *   Defaults (vdec_default_config): t_on = 100 us, t_off = 2 ms (8400 and 168000 ticks at
 *   84 MHz): 2.5x margin over the 0.8 ms chop gap, and far below the tens of ms a pneumatic
 *   dump valve takes to move, so the filter never dominates the valve's own response.
 *
 * Latency (ASCU switching -> reported state):
 *   energise:    exactly t_on after a clean rising edge; with a bounce burst, t_on of
 *                accumulated high time (at most burst length + t_on); with a drive chopped
 *                from the start at duty D and period T, at most t_on / D + T;
 *   de-energise: exactly t_off after the last falling edge (after the last bounce);
 *   reporting:   vdec_update(now) evaluates the filter at `now`, and the model consumes the
 *                state in that step, so the worst case is the filter time plus one model step
 *                (100 us). vdec_changed_at() gives the exact tick a change happened.
 *   The filter is exact at tick resolution for any spacing of edges and updates: a line with
 *   no edge for hours keeps its state; all times are 64-bit (no wrap handling needed).
 *
 * Valve state from the two filtered lines (values equal model/brake.h's enum valve_state for
 * the three legal states, so the glue can cast them):
 *   neither = FILL, hold = HOLD, hold + vent = VENT, vent without hold = FAULT.
 *   FAULT is a distinct state and is never guessed away; note that an ASCU switching both
 *   coils together can show a FAULT for the skew between its lines' filters (e.g. the hold
 *   line's release bounce ending before the vent line's), which vdec_fault_count() shows. */
#ifndef WSP_FIRMWARE_VALVE_H
#define WSP_FIRMWARE_VALVE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "model/status.h"

#define VDEC_MAX_VALVES 4u
#define VDEC_MAX_LINES (2u * VDEC_MAX_VALVES)
#define VDEC_LINE_HOLD(v) (2u * (v))
#define VDEC_LINE_VENT(v) (2u * (v) + 1u)
#define VDEC_DEFAULT_T_ON_US 100u
#define VDEC_DEFAULT_T_OFF_US 2000u
#define VDEC_MAX_FILTER_TICKS ((uint64_t)1 << 40) /* 3.6 h at 84 MHz; keeps sums in 64 bits */

/* Return code: VDEC_ERR_ARG of model/status.h (null pointer, bad line index or bad config;
 * nothing changed). */

enum vdec_state { VDEC_FILL = 0, VDEC_HOLD = 1, VDEC_VENT = 2, VDEC_FAULT = 3 };

struct vdec_config {
    uint32_t valves;      /* 1..VDEC_MAX_VALVES */
    uint64_t t_on_ticks;  /* accumulated high time to energise, 1..VDEC_MAX_FILTER_TICKS */
    uint64_t t_off_ticks; /* continuous low time to de-energise, 1..VDEC_MAX_FILTER_TICKS */
};

/* A line's filter is kept as the tick of its next change: edges move it, and it only has to be
 * looked at again when it is reached. 32 bytes (levels and transition ticks are kept apart): a
 * line's address is one shift from its index. */
struct vdec_line {
    uint64_t since; /* tick of the last edge (or init) */
    uint64_t at;    /* tick of the filter's next change if no edge comes; UINT64_MAX: none */
    uint64_t need;  /* high time still missing to energise (t_on: nothing gathered yet) */
    uint32_t edges; /* edges received */
    uint32_t late;  /* edges older than `since` or the last update, taken as arriving then */
};

struct vdec_valve {
    enum vdec_state state;
    uint64_t changed_at; /* tick at which the current state began */
    uint32_t changes;    /* reported state changes */
    uint32_t faults;     /* reported changes into FAULT */
};

struct vdec {
    struct vdec_line line[VDEC_MAX_LINES]; /* first: a line's address is its index shifted */
    struct vdec_config cfg;
    struct vdec_valve valve[VDEC_MAX_VALVES];
    uint64_t updated;                    /* `now` of the last vdec_update() */
    uint64_t next_due;                   /* vdec_update() has nothing to do before this tick */
    uint64_t changed_at[VDEC_MAX_LINES]; /* tick of each line's last filtered transition */
    uint32_t raw;                        /* last level received, bit per line */
    uint32_t energised;                  /* filtered level, bit per line */
    uint32_t reported;                   /* `energised` as the valve states last showed it */
};

struct vdec_edge {
    uint64_t tick;
    uint8_t line;  /* numbering above */
    uint8_t level; /* 0 or nonzero (= 1) */
};

/* Defaults for `valves` valves at a timer clock of timer_hz (t_on 100 us, t_off 2 ms). */
void vdec_default_config(struct vdec_config *cfg, uint32_t valves, uint32_t timer_hz);

/* All lines low and de-energised since `tick`, every valve FILL. */
int vdec_init(struct vdec *d, const struct vdec_config *cfg, uint64_t tick);

/* The line's filter reaches l->at with the level of its last edge (the filter: valve.c), from
 * the decoder's raw levels `raw`, filtered levels `energised` and t_on (cfg.t_on_ticks): returns
 * the filtered levels after it. */
static inline uint32_t vdec_fire(struct vdec *d, struct vdec_line *l, uint32_t line,
                                 uint32_t raw, uint32_t energised, uint64_t t_on)
{
    uint32_t bit = 1u << line;
    bool high = (raw & bit) != 0u;
    /* high: t_on of high time gathered (`at` is only set while de-energised); low: t_off of
     * quiet, which ends an energised period, if any */
    if (high || (energised & bit) != 0u) {
        energised ^= bit;
        d->changed_at[line] = l->at;
    }
    if (!high) {
        l->need = t_on; /* and forgets a partial accumulation */
    }
    l->at = UINT64_MAX;
    return energised;
}

/* vdec_fire on the decoder's own levels. */
static inline void vdec_line_fire(struct vdec *d, struct vdec_line *l, uint32_t line)
{
    d->energised = vdec_fire(d, l, line, d->raw, d->energised, d->cfg.t_on_ticks);
}

/* A code-generation hint (GCC, Clang; C11 does not need it): the pointer is taken as it is,
 * so the fields are addressed from it rather than rebuilt from the containing object's base
 * per access. */
#if defined(__GNUC__)
#define VDEC_OPAQUE(p) __asm__("" : "+r"(p))
#else
#define VDEC_OPAQUE(p) ((void)0)
#endif

/* An edge into line l (number `line`) at a tick the filter has not evaluated yet. */
static inline void vdec_edge_at(struct vdec *d, struct vdec_line *l, uint32_t line,
                                uint64_t tick, bool high)
{
    l->since = tick;
    l->edges++;
    if (tick >= l->at) {
        vdec_line_fire(d, l, line);
        d->next_due = 0u; /* the next update reports it */
    }
    uint32_t bit = 1u << line;
    if (((d->raw ^ (high ? bit : 0u)) & bit) == 0u) {
        return; /* a repeated level */
    }
    d->raw ^= bit;
    bool on = (d->energised & bit) != 0u;
    if (high) {
        /* energised: a pending release is off; otherwise gather the missing high time */
        l->at = on ? UINT64_MAX : tick + l->need;
    } else {
        if (!on) {
            l->need = l->at - tick; /* the energise tick was still ahead: > 0 */
        }
        /* quiet for t_off ends an energised period or a partial accumulation, if any */
        l->at = (on || l->need != d->cfg.t_on_ticks) ? tick + d->cfg.t_off_ticks : UINT64_MAX;
    }
    if (l->at < d->next_due) {
        d->next_due = l->at;
    }
}

/* vdec_edge_in() of a decoder known to be there, level as a bool; false (nothing changed) for
 * a line out of range. current: the caller knows the edge is at or after the last update (tick
 * >= d->updated), so only the line's last edge can be later. Inline: the step hands each
 * captured edge in through vdec_edge() or vdec_edge_current(). */
static inline bool vdec_edge_body(struct vdec *d, uint32_t line, uint64_t tick, bool high,
                                  const bool current)
{
    VDEC_OPAQUE(d);
    if (line >= 2u * d->cfg.valves) {
        return false;
    }
    struct vdec_line *l = &d->line[line];
    VDEC_OPAQUE(l);
    /* What is evaluated: up to the line's last edge or the last update (a skipped update
     * evaluated nothing, but what it would have found is fixed all the same). */
    if (tick < l->since || (!current && tick < d->updated)) {
        /* the past already reported cannot change: take it as now */
        tick = current || l->since > d->updated ? l->since : d->updated;
        l->late++;
    }
    vdec_edge_at(d, l, line, tick, high);
    return true;
}

static inline bool vdec_edge(struct vdec *d, uint32_t line, uint64_t tick, bool high)
{
    return vdec_edge_body(d, line, tick, high, false);
}

static inline bool vdec_edge_current(struct vdec *d, uint32_t line, uint64_t tick, bool high)
{
    return vdec_edge_body(d, line, tick, high, true);
}

/* One captured edge. Returns 0 or VDEC_ERR_ARG (line out of range: ignored). An edge older
 * than what the filter has already evaluated (a capture delivered after the vdec_update() it
 * belonged before) is taken at that time and counted in `late`; a repeated level is a no-op
 * apart from the count. */
int vdec_edge_in(struct vdec *d, uint32_t line, uint64_t tick, uint8_t level);

/* A batch of edges (each as vdec_edge_in); returns how many were rejected. */
size_t vdec_edges_in(struct vdec *d, const struct vdec_edge *edges, size_t n);

/* vdec_update's evaluation once a filter change is due (or one to report). */
bool vdec_evaluate(struct vdec *d, uint64_t now);

/* Evaluate every line's filter at `now` (once per model step, after feeding the step's edges;
 * `now` earlier than a previous call or an edge changes nothing) and update the valve states.
 * Returns whether a valve state changed (most steps none: the caller's copy stands). Inline:
 * most steps end at the first comparison. */
static inline bool vdec_update(struct vdec *d, uint64_t now)
{
    if (d == NULL) {
        return false;
    }
    if (now > d->updated) {
        d->updated = now;
    }
    if (now < d->next_due) {
        return false; /* no filter changes before next_due and none to report: the states stand */
    }
    return vdec_evaluate(d, now);
}

/* vdec_update() at a `now` later than every earlier update's (the model step's end tick, which
 * grows by a step each step from the init tick): `updated` is `now` without a comparison. */
static inline bool vdec_update_later(struct vdec *d, uint64_t now)
{
    d->updated = now;
    if (now < d->next_due) {
        return false;
    }
    return vdec_evaluate(d, now);
}

/* Valve readings as of the last vdec_update(); a line's filter as of its last edge or update.
 * Out-of-range indices read FILL / false / 0. vdec_state_of is inline: the step reads it per
 * valve. */
static inline enum vdec_state vdec_state_of(const struct vdec *d, uint32_t valve)
{
    return (d != NULL && valve < VDEC_MAX_VALVES) ? d->valve[valve].state : VDEC_FILL;
}
/* The lines' filtered levels as the valve states of the last vdec_update() show them, bit
 * per line (hold 2v, vent 2v+1): valve v's state is their pair's (the table above). */
static inline uint32_t vdec_reported(const struct vdec *d)
{
    return d->reported;
}
uint64_t vdec_changed_at(const struct vdec *d, uint32_t valve);
uint32_t vdec_change_count(const struct vdec *d, uint32_t valve);
uint32_t vdec_fault_count(const struct vdec *d, uint32_t valve);
bool vdec_line_energised(const struct vdec *d, uint32_t line);

#endif
