#include "firmware/vascu/vascu.h"

void vascu_default_config(struct vascu_config *c, uint32_t timer_hz, uint32_t teeth,
                          float diameter, uint32_t valves)
{
    c->timer_hz = timer_hz;
    c->teeth = teeth;
    c->diameter = diameter;
    c->valves = valves;
    c->cycle_s = 0.005f;       /* 5 ms, a typical WSP control cycle */
    c->slip_vent = 0.12f;      /* UIC 541-05 class units act at 10-20 % slip */
    c->slip_hold = 0.08f;
    c->slip_fill = 0.04f;
    c->decel_vent = 4.0f;      /* wheel deceleration far above the 1.2 m/s^2 of the car */
    c->a_ref_max = 1.6f;       /* above the emergency deceleration of the car */
    c->v_min = 1.0f;           /* 3.6 km/h */
    c->t_release_max = 4.0f;   /* WSP watchdog */
}

static float pitch_m(const struct vascu *u)
{
    const float PI = 3.14159265f;
    return PI * u->cfg.diameter / (float)u->cfg.teeth;
}

void vascu_init(struct vascu *u, const struct vascu_config *c, float v0)
{
    *u = (struct vascu){0};
    u->cfg = *c;
    u->cycle_ticks = (uint64_t)((float)c->timer_hz * c->cycle_s);
    if (u->cycle_ticks == 0) u->cycle_ticks = 1;
    u->next_cycle = u->cycle_ticks;
    for (uint32_t i = 0; i < VASCU_AXLES; i++) {
        u->v[i] = v0;
        u->v_prev[i] = v0;
    }
    u->v_ref = v0;
    u->pitch_hz = pitch_m(u) * (float)c->timer_hz; /* tooth pitch x timer rate: m/s x ticks */
}

void vascu_pulse(struct vascu *u, uint32_t axle, uint64_t tick)
{
    if (axle >= VASCU_AXLES) return;
    if (u->last_rise[axle] != 0 && tick > u->last_rise[axle]) {
        u->period[axle] = tick - u->last_rise[axle];
    }
    u->last_rise[axle] = tick;
}


/* Tick spans as float through 32 bits (one instruction on the M4F; spans above 51 s at
 * 84 MHz mean a stopped wheel anyway, where the speed is 0 to float precision). */
static float span_f(uint64_t ticks)
{
    return (float)(uint32_t)(ticks > 0xFFFFFFFFu ? 0xFFFFFFFFu : ticks);
}

static void measure(struct vascu *u, uint64_t now)
{
    const float pitch_hz = u->pitch_hz;
    for (uint32_t i = 0; i < VASCU_AXLES; i++) {
        float v = u->v[i];
        if (u->period[i]) {
            v = pitch_hz / span_f(u->period[i]);
        }
        /* No edge for longer than the last period: the wheel is slower than that period
         * says; bound the speed by one pitch over the time since the last edge. */
        if (u->last_rise[i] && now > u->last_rise[i]) {
            float bound = pitch_hz / span_f(now - u->last_rise[i]);
            if (bound < v) v = bound;
        } else if (!u->last_rise[i] && now > 2 * u->cycle_ticks * 20) {
            v = 0.0f; /* never saw a pulse in 0.2 s: stopped (or open circuit) */
        }
        float dt = u->cfg.cycle_s;
        float d = (u->v_prev[i] - v) / dt;
        u->decel[i] += 0.3f * (d - u->decel[i]); /* first-order filter, ~15 ms */
        u->v_prev[i] = v;
        u->v[i] = v;
    }
}

static void set_lines(struct vascu *u, uint32_t k)
{
    u->hold_line[k] = u->state[k] != VASCU_FILL;
    u->vent_line[k] = u->state[k] == VASCU_VENT;
}

static void control(struct vascu *u)
{
    const struct vascu_config *c = &u->cfg;
    float vmax = 0.0f;
    for (uint32_t i = 0; i < VASCU_AXLES; i++) {
        if (u->v[i] > vmax) vmax = u->v[i];
    }
    float floor_ref = u->v_ref - c->a_ref_max * c->cycle_s;
    u->v_ref = vmax > floor_ref ? vmax : floor_ref;
    if (u->v_ref < 0.0f) u->v_ref = 0.0f;
    uint32_t per = VASCU_AXLES / c->valves;
    for (uint32_t k = 0; k < c->valves; k++) {
        float slip = 0.0f, decel = -1e9f;
        for (uint32_t i = k * per; i < (k + 1) * per; i++) {
            float s = u->v_ref > 0.1f ? (u->v_ref - u->v[i]) / u->v_ref : 0.0f;
            if (s > slip) slip = s;
            if (u->decel[i] > decel) decel = u->decel[i];
        }
        enum vascu_valve st = u->state[k];
        if (u->v_ref < c->v_min) {
            st = VASCU_FILL;
        } else if (u->lockout[k]) {
            st = VASCU_FILL;
            if (slip < c->slip_fill) u->lockout[k] = 0;
        } else {
            switch (st) {
            case VASCU_FILL:
                if (slip > c->slip_vent || decel > c->decel_vent) st = VASCU_VENT;
                break;
            case VASCU_VENT:
                if (decel < 0.0f || slip < c->slip_hold) st = VASCU_HOLD;
                break;
            case VASCU_HOLD:
                if (slip > c->slip_vent && decel > 0.0f) st = VASCU_VENT;
                else if (slip < c->slip_fill) st = VASCU_FILL;
                break;
            }
        }
        if (st != VASCU_FILL) {
            u->released_s[k] += c->cycle_s;
            if (u->released_s[k] > c->t_release_max) {
                st = VASCU_FILL;
                u->lockout[k] = 1;
                u->watchdog_trips++;
            }
        } else {
            u->released_s[k] = 0.0f;
        }
        if (st == VASCU_VENT && u->state[k] != VASCU_VENT) u->vent_cycles[k]++;
        u->state[k] = st;
        set_lines(u, k);
    }
}

int vascu_update(struct vascu *u, uint64_t now)
{
    int changed = 0;
    while (u->next_cycle <= now) {
        uint8_t h[VASCU_VALVES], v[VASCU_VALVES];
        for (uint32_t k = 0; k < VASCU_VALVES; k++) {
            h[k] = u->hold_line[k];
            v[k] = u->vent_line[k];
        }
        measure(u, u->next_cycle);
        control(u);
        for (uint32_t k = 0; k < VASCU_VALVES; k++) {
            if (h[k] != u->hold_line[k] || v[k] != u->vent_line[k]) {
                changed = 1;
                u->line_tick = u->next_cycle;
            }
        }
        u->next_cycle += u->cycle_ticks;
    }
    return changed;
}
