#include "firmware/stats.h"

#include "model/fmath.h"

void stats_reset(struct run_stats *st, float v0)
{
    *st = (struct run_stats){0};
    st->v0 = v0;
}

void stats_update(struct run_stats *st, const struct plant_consts *c, const struct plant_state *s,
                  const enum valve_state *valve, float v_stop)
{
    st->steps++;
    if (!st->stopped && s->v_body < v_stop) {
        st->stopped = 1;
        st->stop_time_s = plant_time_s(c, s);
        st->stop_distance_m = plant_position_m(s);
    }
    for (int i = 0; i < PLANT_AXLES; i++) {
        float cr = s->out[i].creep;
        if (cr > st->max_creep[i]) {
            st->max_creep[i] = cr;
        }
        if (cr > STATS_SLIDE_CREEP) {
            st->slide_steps[i]++;
        }
        if (s->v_body > STATS_LOCK_MIN_V && s->out[i].v_wheel < STATS_LOCK_RATIO * s->v_body) {
            st->locked_steps[i]++;
        }
    }
    for (int k = 0; k < c->n_cyl; k++) {
        if (valve[k] == VALVE_VENT) {
            st->vent_steps[k]++;
            if (st->last_valve[k] != VALVE_VENT) {
                st->vent_cycles[k]++;
            }
        }
        st->last_valve[k] = valve[k];
    }
}
