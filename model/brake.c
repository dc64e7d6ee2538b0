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

/* p_res += d, compensated (Kahan): a cylinder's last draws are far below the reservoir's ulp. */
static void res_add(struct brake_state *s, float d)
{
    float y = d - s->p_res_err;
    float t = s->p_res + y;
    s->p_res_err = (t - s->p_res) - y;
    s->p_res = t;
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
    int arrived = 0;
    while (s->count > 0 && s->due[s->head] <= step) {
        s->p_target = s->value[s->head];
        s->head = (uint8_t)((s->head + 1) % BRAKE_QUEUE);
        s->count--;
        arrived = 1;
    }
    if (arrived) {
        for (int i = 0; i < n_cyl; i++) {
            s->p_err[i] = s->p_cyl[i] - s->p_target; /* same pressure, new target */
        }
    }
    for (int i = 0; i < n_cyl; i++) {
        switch (valve[i]) {
        case VALVE_FILL:
            if (c->draw) {
                /* from the supply reservoir: at most its pressure, its air drawn */
                float before = s->p_cyl[i];
                float err = s->p_err[i] - s->p_err[i] * c->k_fill;
                float dp = (s->p_target + err) - before;
                /* the rise that leaves the cylinder at the reservoir's pressure after every
                 * cylinder's draw at that rise (no cylinder fills above the reservoir; none
                 * flows back into it either: the relay valve only fills) */
                float room = (s->p_res - before) / (1.0f + (float)n_cyl * c->res_per_pa);
                if (dp > 0.0f && dp > room) {
                    dp = room > 0.0f ? room : 0.0f;
                    s->p_cyl[i] = before + dp;
                    s->p_err[i] = s->p_cyl[i] - s->p_target;
                } else {
                    s->p_err[i] = err; /* the lag's own sum: it reaches its target exactly */
                    s->p_cyl[i] = s->p_target + err;
                }
                if (dp > 0.0f) {
                    res_add(s, -(dp * c->res_per_pa));
                }
                break;
            }
            s->p_err[i] -= s->p_err[i] * c->k_fill;
            s->p_cyl[i] = s->p_target + s->p_err[i];
            break;
        case VALVE_VENT:
            s->p_cyl[i] -= s->p_cyl[i] * c->k_vent;
            s->p_err[i] = s->p_cyl[i] - s->p_target;
            break;
        case VALVE_HOLD:
        default:
            break;
        }
    }
    if (c->feed && s->p_res < c->p_charge_pa) {
        float add = c->p_charge_pa - s->p_res;
        res_add(s, add < c->feed_step ? add : c->feed_step);
    }
}

float brake_pressure_for_force(const struct brake_params *p, const struct brake_consts *c, float f)
{
    return fm_clampf((f + c->force_offset) / c->force_per_pa, 0.0f, p->p_max);
}
