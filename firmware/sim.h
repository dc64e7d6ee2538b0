/* The emulator core, target-independent: configuration, model, run control and statistics.
 * Board firmware, QEMU image and host-sim all run the model through this one struct. */
#ifndef WSP_FIRMWARE_SIM_H
#define WSP_FIRMWARE_SIM_H

#include "firmware/config.h"
#include "firmware/stats.h"
#include "model/plant.h"

struct sim {
    struct wsp_config cfg;
    struct plant_consts consts;
    struct plant_state state;
    struct plant_inputs in;
    struct run_stats stats;
    int running;  /* a run is going: sim_step advances it */
    int finished; /* the last run ended (stopped at rest or reached sim.t_end) */
};

/* Defaults loaded, no run. */
void sim_init(struct sim *s);
/* Start a run from the configuration. Returns 0, or ERR_INVALID with a reason when the
 * parameters do not make a physical car (nothing changes then). */
int sim_start(struct sim *s, const char **why);
void sim_stop(struct sim *s);
/* One model step of the running sim: live parameters -> inputs, plant step, statistics, end
 * of run check. The valve states in s->in.valve are the caller's (WSP or drive lines). */
void sim_step(struct sim *s);
float sim_time_s(const struct sim *s);

#endif
