#include "firmware/sim.h"

void sim_init(struct sim *s)
{
    *s = (struct sim){0};
    config_defaults(&s->cfg);
}

static void update_inputs(struct sim *s)
{
    for (int i = 0; i < PLANT_AXLES; i++) {
        s->in.mu[i] = s->cfg.mu[i];
    }
    s->in.p_demand = config_brake_demand(&s->cfg, &s->consts);
}

int sim_start(struct sim *s, const char **why)
{
    struct plant_params p;
    config_to_plant(&s->cfg, &p);
    struct plant_consts c;
    if (plant_prepare(&p, &c) != 0) {
        *why = "parameters do not make a physical car (check masses, pressures, spring force)";
        return ERR_INVALID;
    }
    s->consts = c;
    float v0 = s->cfg.v0_kmh / 3.6f;
    update_inputs(s);
    /* Constant-force mode is the seed's validation case: the force acts from t = 0. Every
     * other mode starts with empty cylinders and goes through dead time and lag. */
    float p_start = s->cfg.brake_mode == BRAKE_CONSTANT ? s->in.p_demand : 0.0f;
    plant_reset(&s->consts, &s->state, v0, p_start);
    for (int k = 0; k < BRAKE_MAX_CYL; k++) {
        s->in.valve[k] = VALVE_FILL;
    }
    stats_reset(&s->stats, v0);
    s->running = 1;
    s->finished = 0;
    return 0;
}

void sim_stop(struct sim *s) { s->running = 0; }

float sim_time_s(const struct sim *s) { return plant_time_s(&s->consts, &s->state); }

void sim_step(struct sim *s)
{
    if (!s->running) {
        return;
    }
    update_inputs(s);
    plant_step(&s->consts, &s->state, &s->in);
    stats_update(&s->stats, &s->consts, &s->state, s->in.valve, s->cfg.v_stop_kmh / 3.6f);
    if ((s->cfg.stop_at_rest && s->stats.stopped) || sim_time_s(s) >= s->cfg.t_end) {
        s->running = 0;
        s->finished = 1;
    }
}
