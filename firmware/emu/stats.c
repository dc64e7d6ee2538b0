#include "firmware/emu/stats.h"

#include "model/fmath.h"

void stats_reset(struct run_stats *st, float v0)
{
    *st = (struct run_stats){0};
    st->v0 = v0;
}

/* Every step: the plant's outputs are read into locals first (a float store to
 * max_creep[] could otherwise alias them and force reloads). */
void stats_update(struct run_stats *st, const struct plant_consts *c, const struct plant_state *s,
                  const enum valve_state *valve, float v_stop)
{
    const float v_body = s->v_body;
    st->steps++;
    if (!st->stopped && v_body < v_stop) {
        st->stopped = 1;
        st->stop_time_s = plant_time_s(c, s);
        st->stop_distance_m = plant_position_m(s);
    }
    const int lock_check = v_body > STATS_LOCK_MIN_V;
    const float v_lock = STATS_LOCK_RATIO * v_body;
    for (int i = 0; i < PLANT_AXLES; i++) {
        const float cr = s->out[i].creep;
        const float vw = s->out[i].v_wheel;
        if (cr > st->max_creep[i]) {
            st->max_creep[i] = cr;
        }
        if (cr > STATS_SLIDE_CREEP) {
            st->slide_steps[i]++;
        }
        if (lock_check && vw < v_lock) {
            st->locked_steps[i]++;
        }
    }
    for (int k = 0; k < c->n_cyl; k++) {
        const enum valve_state v = valve[k];
        if (v == VALVE_VENT) {
            st->vent_steps[k]++;
            if (st->last_valve[k] != VALVE_VENT) {
                st->vent_cycles[k]++;
            }
        }
        st->last_valve[k] = v;
    }
}
