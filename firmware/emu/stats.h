/* Run statistics for the end-of-run summary: stopping distance and time, and per wheelset
 * how much it slid and how long it was locked. Updated once per model step. */
#ifndef WSP_FIRMWARE_STATS_H
#define WSP_FIRMWARE_STATS_H

#include "model/fmath.h"
#include "model/plant.h"

#define STATS_SLIDE_CREEP 0.05f  /* creepage above which a wheelset counts as sliding */
#define STATS_LOCK_RATIO 0.05f   /* wheel turning at under 5 % of train speed ... */
#define STATS_LOCK_MIN_V 1.0f    /* ... while the train is above 1 m/s: locked */

struct run_stats {
    float v0;            /* m/s at the start */
    int stopped;         /* the car came to rest */
    float stop_time_s;
    double stop_distance_m;
    float max_creep[PLANT_AXLES];
    /* Durations as step counts (exact); seconds = count * dt. */
    unsigned long slide_steps[PLANT_AXLES];
    unsigned long locked_steps[PLANT_AXLES];
    unsigned long vent_steps[BRAKE_MAX_CYL];
    unsigned long vent_cycles[BRAKE_MAX_CYL]; /* changes into VENT */
    uint32_t vent_now;   /* bit k: valve k in VENT in the next step's inputs (stats_valves) */
    uint32_t vent_last;  /* ... and in the last step's (the valves start in FILL) */
};

void stats_reset(struct run_stats *st, float v0);

/* The valve states the next steps are given (valve[0 .. n_cyl)), whenever they change: the
 * valves are counted from them in every step without reading them (stats_update). */
static inline void stats_valves(struct run_stats *st, const enum valve_state *valve, int n_cyl)
{
    uint32_t vent = 0u;
    for (int k = 0; k < n_cyl; k++) {
        vent |= (valve[k] == VALVE_VENT ? 1u : 0u) << k;
    }
    st->vent_now = vent;
}

/* stats_valves' mask given whole: bit k set for a valve k in VENT. */
static inline void stats_vent_mask(struct run_stats *st, uint32_t vent)
{
    st->vent_now = vent;
}

/* After a plant step, its valve states as stats_valves last had them; v_stop in m/s, > 0. Returns
 * 1 in the step the car came to rest (st->stopped set), else 0. Every
 * step (inline: one caller, sim_step): the plant's outputs are read into locals first (a float
 * store to max_creep[] could otherwise alias them and force reloads). */
static inline int stats_update(struct run_stats *st, const struct plant_consts *c,
                               const struct plant_state *s, float v_stop)
{
    const float v_body = s->v_body;
    /* The comparisons on the floats' bits as signed integers (CMP, not VCMP and VMRS): for
     * floats a, b, not NaN, with b >= +0, a > b exactly when bits(a) > bits(b) as signed
     * (the negative floats are the negative integers). No NaN: the creep is the last state's
     * slip over a speed of at least contact.v_reg, the state checked finite by the step
     * guard, and max_creep starts at 0; v_wheel passed the guard's range test; v_lock > 0
     * while the train is above STATS_LOCK_MIN_V (v_body > 1 compared so too: v_body passed the
     * guard's range test), and below it no bits are below lock_bits. */
    int32_t slide_bits = (int32_t)fm_float_to_bits(STATS_SLIDE_CREEP);
#if defined(__GNUC__)
    __asm__("" : "+r"(slide_bits)); /* held in a register, not reloaded for every axle */
#endif
    const int32_t lock_bits = (int32_t)fm_float_to_bits(v_body) >
                                      (int32_t)fm_float_to_bits(STATS_LOCK_MIN_V)
                                  ? (int32_t)fm_float_to_bits(STATS_LOCK_RATIO * v_body)
                                  : INT32_MIN;
    for (int i = 0; i < PLANT_AXLES; i++) {
        if ((int32_t)fm_float_to_bits(s->out[i].v_wheel) < lock_bits) {
            st->locked_steps[i]++;
        }
    }
    for (int i = 0; i < PLANT_AXLES; i++) {
        const int32_t cr = (int32_t)fm_float_to_bits(s->out[i].creep);
        if (cr > (int32_t)fm_float_to_bits(st->max_creep[i])) {
            st->max_creep[i] = fm_bits_to_float((uint32_t)cr);
        }
        if (cr > slide_bits) {
            st->slide_steps[i]++;
        }
    }
    /* A valve's step in VENT, and a cycle where the last step's was not. */
    const uint32_t vent = st->vent_now;
    if (vent != st->vent_last) {
        const uint32_t into = vent & ~st->vent_last;
        for (int k = 0; k < BRAKE_MAX_CYL; k++) {
            st->vent_cycles[k] += (into >> k) & 1u;
        }
        st->vent_last = vent;
    }
    for (uint32_t m = vent; m != 0u; m &= m - 1u) {
        st->vent_steps[__builtin_ctz(m)]++; /* the venting valves only */
    }
    /* v_body < v_stop on the bits as signed (above): v_stop > 0 (sim.v_stop's range); tested
     * first, as it is false in every step before the car comes to rest. Last: the caller's
     * test of the result follows it at once. */
    if ((int32_t)fm_float_to_bits(v_body) < (int32_t)fm_float_to_bits(v_stop) &&
        !st->stopped) {
        st->stopped = 1;
        st->stop_time_s = plant_time_s(c, s);
        st->stop_distance_m = plant_position_m(s);
        return 1;
    }
    return 0;
}

#endif
