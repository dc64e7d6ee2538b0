#include "model/brake.h"

#include "model/fmath.h"

int brake_prepare(const struct brake_params *p, float dt, struct brake_consts *c)
{
    if (!(dt > 0.0f) || !(p->tau_fill > 0.0f) || !(p->tau_vent > 0.0f) || !(p->t_dead >= 0.0f) ||
        !(p->p_max > 0.0f) || !(p->a_piston > 0.0f) || p->n_disk < 0 || !(p->r_disk > 0.0f)) {
        return -1;
    }
    float k = p->mu_pad * (p->a_piston - p->f_spring / p->p_max) * p->lever * p->eta;
    if (!(k > 0.0f)) {
        return -1; /* the return spring would beat the piston at every pressure */
    }
    c->force_per_pa = k;
    c->k_fill = 1.0f - fm_expf(-dt / p->tau_fill);
    c->k_vent = 1.0f - fm_expf(-dt / p->tau_vent);
    c->dead_steps = (uint32_t)(p->t_dead / dt + 0.5f);
    return 0;
}

void brake_reset(struct brake_state *s, float p_start)
{
    for (int i = 0; i < BRAKE_MAX_CYL; i++) {
        s->p_cyl[i] = p_start;
    }
    s->p_target = p_start;
    s->p_demand_last = p_start;
    s->head = 0;
    s->count = 0;
}

void brake_step(const struct brake_consts *c, struct brake_state *s, int n_cyl, uint64_t step,
                float p_demand, const enum valve_state *valve)
{
    if (p_demand != s->p_demand_last) {
        /* A new demand enters the pipe. If the queue is full (more than BRAKE_QUEUE changes
         * inside one dead time) the newest pending entry takes the new value instead. */
        if (s->count < BRAKE_QUEUE) {
            uint8_t tail = (uint8_t)((s->head + s->count) % BRAKE_QUEUE);
            s->due[tail] = step + c->dead_steps;
            s->value[tail] = p_demand;
            s->count++;
        } else {
            s->value[(s->head + BRAKE_QUEUE - 1) % BRAKE_QUEUE] = p_demand;
        }
        s->p_demand_last = p_demand;
    }
    while (s->count > 0 && s->due[s->head] <= step) {
        s->p_target = s->value[s->head];
        s->head = (uint8_t)((s->head + 1) % BRAKE_QUEUE);
        s->count--;
    }
    for (int i = 0; i < n_cyl; i++) {
        float p = s->p_cyl[i];
        switch (valve[i]) {
        case VALVE_FILL:
            p += (s->p_target - p) * c->k_fill;
            break;
        case VALVE_VENT:
            p -= p * c->k_vent;
            break;
        case VALVE_HOLD:
        default:
            break;
        }
        s->p_cyl[i] = p;
    }
}

float brake_pressure_for_force(const struct brake_params *p, const struct brake_consts *c, float f)
{
    return fm_clampf(f / c->force_per_pa, 0.0f, p->p_max);
}
