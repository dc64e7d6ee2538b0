/* Brake pneumatics and friction brake, per brake cylinder.
 *
 * Demand path (brake control -> relay valve -> pipe): a change of the demanded pressure reaches
 * the cylinder after the dead time t_dead, then the cylinder follows it as a first-order lag
 * with time constant tau_fill (seed: 0.6 s lag, 0.15 s dead time).
 * Dump valve at the cylinder, acting within the step it is set:
 *   FILL (no coil): pressure -> delayed demand with tau_fill;
 *   HOLD (hold coil): pressure frozen;
 *   VENT (hold + vent coils): pressure -> 0 with tau_vent.
 * Both lags are integrated exactly for piecewise-constant targets. In fill the state is the
 * error e = P - target, decayed by e *= e^(-h/tau) (as e -= e k with k = 1 - e^(-h/tau) from
 * a series, so k keeps its precision at small h): a float error keeps its relative precision
 * while it shrinks, so P reaches its target exactly at any step size (P += (target - P) k would
 * stop moving once the increment is under half an ulp of P: 390.6 kPa for 400 at 1 us). Vent
 * multiplies P itself, which also never stalls.
 * Brake force per disk, F = mu_pad l_r eta (P A_p - spring) with the return spring:
 *   seed       spring = F_spring P / P_max: linear through zero, no threshold; the seed's form
 *              (at 1 bar it gives 71 % more force than a constant 1.5 kN spring would);
 *   threshold  spring = F_spring, constant: no force until P A_p > F_spring (47.8 kPa for the
 *              default car), then linear: the physical form for a preloaded return spring.
 * The two agree at P_max.
 * Air supply (supply = 1): the brake supply reservoir (volume v_res, charged to p_charge, fed
 * at q_feed) that every fill draws from: a cylinder's rise dp takes v_cyl dp / v_res from the
 * reservoir (isothermal mass balance, the same for gauge and absolute pressures), a cylinder
 * fills to at most the reservoir's pressure, and the feed refills the reservoir at q_feed
 * (free air, N m^3/s x 101325 Pa = Pa m^3/s) up to p_charge. Off: the supply is unlimited. */
#ifndef WSP_MODEL_BRAKE_H
#define WSP_MODEL_BRAKE_H

#include <stdint.h>

#include "model/status.h"

#define BRAKE_MAX_CYL 4
#define BRAKE_QUEUE 8 /* pending demand changes inside the dead time, per cylinder set */

enum valve_state { VALVE_FILL = 0, VALVE_HOLD = 1, VALVE_VENT = 2 };

struct brake_params {
    float mu_pad;    /* pad/disk friction coefficient */
    float a_piston;  /* effective piston area, m^2 */
    float f_spring;  /* return spring force at P_max, N */
    float p_max;     /* maximum cylinder pressure, Pa */
    float lever;     /* caliper lever ratio */
    float eta;       /* brake rigging efficiency */
    float r_disk;    /* friction radius of a disk, m */
    int32_t n_disk;  /* disks per wheelset */
    float tau_fill;  /* cylinder fill time constant, s */
    float t_dead;    /* dead time of the demand path, s */
    float tau_vent;  /* cylinder vent time constant through the dump valve, s */
    int32_t per_axle; /* 0: one cylinder and dump valve per bogie (seed); 1: per axle */
    int32_t spring_model; /* enum brake_spring_model */
    int32_t supply;  /* 1: cylinders fill from the supply reservoir below */
    float v_res;     /* supply reservoir volume, m^3 */
    float p_charge;  /* its charge pressure, Pa */
    float q_feed;    /* its feed capacity, free air, m^3/s at 101325 Pa */
    float v_cyl;     /* air volume of one cylinder (all it serves), m^3 */
    int32_t ideal;   /* 1: an ideal brake controller in the plant (model/plant.c, step 3): each
                        wheelset's pad force limited so its wheel stays at the peak of its
                        adhesion curve, BRAKE_IDEAL_MARGIN below it */
};

/* The ideal brake holds the creep force BRAKE_IDEAL_MARGIN below the peak: on the rising side,
 * where the wheel's creep is stable (at the peak itself a step's rounding can tip it onto the
 * falling side). The reference stop it gives is that much longer than a perfect one. */
#define BRAKE_IDEAL_MARGIN 0.005f

enum brake_spring_model { BRAKE_SPRING_SEED = 0, BRAKE_SPRING_THRESHOLD = 1 };

struct brake_consts {
    float force_per_pa;  /* disk friction force per cylinder pascal, N/Pa */
    float force_offset;  /* force lost to the return spring (threshold model), N; 0 seed */
    float force_max;     /* disk friction force at p_max, N */
    float k_fill;        /* 1 - e^(-h / tau_fill) */
    float k_vent;        /* 1 - e^(-h / tau_vent) */
    uint32_t dead_steps; /* dead time in steps */
    float res_per_pa;    /* reservoir pressure drop per pascal of one cylinder's rise */
    float feed_step;     /* reservoir pressure the feed adds in a step, Pa */
    float p_charge_pa;   /* the feed's upper limit, Pa */
    int32_t draw;        /* res_per_pa > 0: fills draw from the reservoir */
    int32_t feed;        /* feed_step > 0: the feed refills it */
};

struct brake_state {
    float p_cyl[BRAKE_MAX_CYL]; /* cylinder pressure, Pa: p_target + p_err */
    float p_err[BRAKE_MAX_CYL]; /* its difference from p_target, Pa (what fill decays) */
    float p_target;             /* demand that has passed the dead time, Pa */
    float p_demand_last;        /* last demand seen, to detect changes */
    uint64_t due[BRAKE_QUEUE];  /* step at which each pending demand arrives */
    float value[BRAKE_QUEUE];
    uint8_t head, count;
    float p_res;                /* supply reservoir pressure, Pa (p_charge at reset) */
    float p_res_err;            /* rounding residual of its sum: draws below its ulp add up */
};

/* Returns 0, or ERR_INVALID (consts untouched) for non-physical parameters. */
int brake_prepare(const struct brake_params *p, float dt, struct brake_consts *c);
void brake_reset(struct brake_state *s, float p_start, float p_res);
/* Advance the pressures of n_cyl cylinders by one step taken at step number `step`. */
void brake_step(const struct brake_consts *c, struct brake_state *s, int n_cyl, uint64_t step,
                float p_demand, const enum valve_state *valve);

/* p_res += d, compensated (Kahan): a cylinder's last draws are far below the reservoir's ulp. */
static inline void brake_res_add(struct brake_state *s, float d)
{
    float y = d - s->p_res_err;
    float t = s->p_res + y;
    s->p_res_err = (t - s->p_res) - y;
    s->p_res = t;
}

/* brake_step's body, inline: plant_step's specialised copy steps its two cylinders with it
 * (model/plant.c), brake_step is it out of line. */
static inline __attribute__((always_inline)) void
brake_step_body(const struct brake_consts *c, struct brake_state *s, int n_cyl, uint64_t step,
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
    if (s->count > 0 && s->due[s->head] <= step) {
        do {
            s->p_target = s->value[s->head];
            s->head = (uint8_t)((s->head + 1) % BRAKE_QUEUE);
            s->count--;
        } while (s->count > 0 && s->due[s->head] <= step);
        for (int i = 0; i < n_cyl; i++) {
            s->p_err[i] = s->p_cyl[i] - s->p_target; /* same pressure, new target */
        }
    }
    const int32_t draw = c->draw; /* one load for every cylinder */
    for (int i = 0; i < n_cyl; i++) {
        switch (valve[i]) {
        case VALVE_FILL:
            if (draw) {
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
                    brake_res_add(s, -(dp * c->res_per_pa));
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
        brake_res_add(s, add < c->feed_step ? add : c->feed_step);
    }
}

/* Pressure that makes a disk friction force f (N); clamped to [0, p_max] (callers refuse a
 * force above c->force_max: firmware/emu/config.c). */
float brake_pressure_for_force(const struct brake_params *p, const struct brake_consts *c, float f);

/* Disk friction force capacity (N) at cylinder pressure p (Pa). */
static inline float brake_disk_force(const struct brake_consts *c, float p)
{
    float f = p * c->force_per_pa - c->force_offset;
    return f > 0.0f ? f : 0.0f;
}

#endif
