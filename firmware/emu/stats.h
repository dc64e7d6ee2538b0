/* Run statistics for the end-of-run summary: stopping distance and time, and per wheelset
 * how much it slid and how long it was locked. Updated once per model step. */
#ifndef WSP_FIRMWARE_STATS_H
#define WSP_FIRMWARE_STATS_H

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
    enum valve_state last_valve[BRAKE_MAX_CYL];
    unsigned long steps;
};

void stats_reset(struct run_stats *st, float v0);
/* After a plant step; valve states as given to that step; v_stop in m/s. */
void stats_update(struct run_stats *st, const struct plant_consts *c, const struct plant_state *s,
                  const enum valve_state *valve, float v_stop);

#endif
