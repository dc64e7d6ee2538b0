#include "model/brake.h"

#include "model/fmath.h"

/* 1 - e^(-x) for x >= 0 with full relative precision: 1 - fm_expf(-x) loses it for small x
 * (at h = 10 us and tau = 0.6 s, x = 1.7e-5 and the float difference is 0.4 % off). */
static float one_minus_exp_neg(float x)
{
    if (x < 0.01f) {
        /* x - x^2/2 + x^3/6 - x^4/24: the first term left out is below 1e-10 relative */
        return x * (1.0f - x * (0.5f - x * (1.0f / 6.0f - x * (1.0f / 24.0f))));
    }
    return 1.0f - fm_expf(-x);
}

int brake_prepare(const struct brake_params *p, float dt, struct brake_consts *c)
{
    if (!(dt > 0.0f) || !(p->tau_fill > 0.0f) || !(p->tau_vent > 0.0f) || !(p->t_dead >= 0.0f) ||
        !(p->p_max > 0.0f) || !(p->a_piston > 0.0f) || p->n_disk < 0 || !(p->r_disk > 0.0f)) {
        return ERR_INVALID;
    }
    float gain = p->mu_pad * p->lever * p->eta;
    float k, offset;
    if (p->spring_model == BRAKE_SPRING_THRESHOLD) {
        k = gain * p->a_piston;
        offset = gain * p->f_spring;
    } else {
        k = gain * (p->a_piston - p->f_spring / p->p_max);
        offset = 0.0f;
    }
    float f_max = p->p_max * k - offset;
    if (!(k > 0.0f) || !(f_max > 0.0f)) {
        return ERR_INVALID; /* the return spring would beat the piston at every pressure */
    }
    c->force_per_pa = k;
    c->force_offset = offset;
    c->force_max = f_max;
    c->k_fill = one_minus_exp_neg(dt / p->tau_fill);
    c->k_vent = one_minus_exp_neg(dt / p->tau_vent);
    c->dead_steps = (uint32_t)(p->t_dead / dt + 0.5f);
    if (p->supply) {
        if (!(p->v_res > 0.0f) || !(p->v_cyl > 0.0f) || !(p->q_feed >= 0.0f) ||
            !(p->p_charge > 0.0f)) {
            return ERR_INVALID;
        }
        c->res_per_pa = p->v_cyl / p->v_res;
        c->feed_step = p->q_feed * 101325.0f * dt / p->v_res;
        c->p_charge_pa = p->p_charge;
    } else {
        c->p_charge_pa = 0.0f;
        c->res_per_pa = 0.0f;
        c->feed_step = 0.0f;
    }
    c->draw = c->res_per_pa > 0.0f;
    c->feed = c->feed_step > 0.0f;
    return 0;
}

void brake_reset(struct brake_state *s, float p_start, float p_res)
{
    s->p_res = p_res;
    s->p_res_err = 0.0f;
    for (int i = 0; i < BRAKE_MAX_CYL; i++) {
        s->p_cyl[i] = p_start;
        s->p_err[i] = 0.0f;
    }
    s->p_target = p_start;
    s->p_demand_last = p_start;
    s->head = 0;
    s->count = 0;
}

void brake_step(const struct brake_consts *c, struct brake_state *s, int n_cyl, uint64_t step,
                float p_demand, const enum valve_state *valve)
{
    brake_step_body(c, s, n_cyl, step, p_demand, valve);
}

float brake_pressure_for_force(const struct brake_params *p, const struct brake_consts *c, float f)
{
    return fm_clampf((f + c->force_offset) / c->force_per_pa, 0.0f, p->p_max);
}
