#include "firmware/vascu/vascu.h"

/* Every figure is the project's choice for the default car (model/hanvit200.c): */
void vascu_default_config(struct vascu_config *c, uint32_t timer_hz, uint32_t teeth,
                          float diameter, uint32_t valves)
{
    c->timer_hz = timer_hz;
    c->teeth = teeth;
    c->diameter = diameter;
    c->valves = valves;
    c->cycle_s = 0.005f;        /* 5 ms, a typical WSP control cycle */
    c->slip_vent = 0.12f;       /* units of this class act at 10-20 % slip */
    c->slip_hold = 0.08f;
    c->slip_fill = 0.04f;
    c->decel_vent = 4.0f;       /* far above the car's 1.2 m/s^2 emergency deceleration */
    c->accel_hold = 5.0f;       /* a wheel gaining 5 m/s^2: the brake well below the rail's grip */
    c->accel_min = 0.5f;        /* slower than that it would take seconds to catch up */
    c->hold_wait = 0.2f;        /* forty cycles: the filtered deceleration has settled */
    c->reapply_pulse_s = 0.03f; /* 5 % of the gap to the demand per pulse at tau 0.6 s */
    c->reapply_pause_s = 0.1f;
    c->reapply_stages = 6;      /* about 0.8 s back to the full demand */
    c->accel_fast = 6.0f;       /* mu 0.08 on a released wheel (vascu.h) */
    c->reapply_pause_fast_s = 0.03f; /* as long as the pulse: about 0.4 s back to the demand */
    c->a_ref_max = 1.6f;        /* above the emergency deceleration of the car */
    c->v_min = 1.0f;            /* 3.6 km/h */
    c->t_release_max = 4.0f;    /* safety timer */
    c->t_restore_s = 1.0f;      /* brake restored for 1 s after a trip */
    c->speed_window_s = 0.02f;  /* 20 ms: 20 teeth at 120 km/h, lag 10 ms, two cycles */
    c->sensor_timeout_s = 1.5f; /* longer than a vented wheel takes to turn on any rail (vascu.h) */
    c->sensor_v_min = 5.0f;     /* 18 km/h: above it a turning wheel gives edges every 10 ms */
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
    u->window_ticks = (uint64_t)((float)c->timer_hz * c->speed_window_s);
    u->sensor_ticks = (uint64_t)((float)c->timer_hz * c->sensor_timeout_s);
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
    uint32_t n = u->n_rise[axle];
    if (n > 0 && tick <= u->rise[axle][(n - 1u) % VASCU_RING]) return; /* not after the last */
    u->rise[axle][n % VASCU_RING] = tick;
    /* saturate keeping the ring's phase: n counts on modulo a multiple of the ring */
    u->n_rise[axle] = n + 1u < 2u * VASCU_RING ? n + 1u : VASCU_RING + (n + 1u) % VASCU_RING;
    u->failed[axle] = 0;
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
        const uint32_t n = u->n_rise[i];
        const uint64_t *r = u->rise[i];
        if (n >= 2u) {
            const uint64_t last = r[(n - 1u) % VASCU_RING];
            uint32_t k = 1;
            const uint32_t k_max = n - 1u < VASCU_RING - 1u ? n - 1u : VASCU_RING - 1u;
            while (k < k_max && last - r[(n - 1u - k) % VASCU_RING] < u->window_ticks) k++;
            v = (float)k * pitch_hz / span_f(last - r[(n - 1u - k) % VASCU_RING]);
        }
        /* No edge for longer than the last period: the wheel is slower than that period
         * says; bound the speed by one pitch over the time since the last edge. */
        if (n > 0u && now > r[(n - 1u) % VASCU_RING]) {
            const uint64_t quiet = now - r[(n - 1u) % VASCU_RING];
            float bound = pitch_hz / span_f(quiet);
            if (bound < v) v = bound;
            if (quiet > u->sensor_ticks && u->v_ref > u->cfg.sensor_v_min && !u->failed[i]) {
                u->failed[i] = 1;
                u->sensor_faults++;
            }
        } else if (n == 0u && now > 2 * u->cycle_ticks * 20) {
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
    const enum vascu_valve st = u->state[k];
    /* REAPPLY: its pulse fills, its pause holds */
    const int pulse = st == VASCU_REAPPLY && u->in_state_s[k] < u->cfg.reapply_pulse_s;
    u->hold_line[k] = (st == VASCU_HOLD || st == VASCU_VENT || (st == VASCU_REAPPLY && !pulse));
    u->vent_line[k] = st == VASCU_VENT;
}

/* REAPPLY's pause for valve k: short after a release in which the wheel showed the rail's
 * grip back (vascu.h). */
static float pause_s(const struct vascu *u, uint32_t k)
{
    return u->fast[k] ? u->cfg.reapply_pause_fast_s : u->cfg.reapply_pause_s;
}

/* FILL and REAPPLY vent on the same criteria. */
static int starts_slide(const struct vascu_config *c, float slip, float decel)
{
    return slip > c->slip_vent || decel > c->decel_vent;
}

/* The next state of valve k from its state (vascu.h): slip and deceleration of its most
 * slipping axle, and the largest deceleration of its axles (decel_max, for the criteria that
 * start a release: any of its wheels may start a slide). */
static enum vascu_valve next_state(struct vascu *u, uint32_t k, float slip, float decel,
                                   float decel_max)
{
    const struct vascu_config *c = &u->cfg;
    const float t = u->in_state_s[k];
    switch (u->state[k]) {
    case VASCU_FILL:
        return starts_slide(c, slip, decel_max) ? VASCU_VENT : VASCU_FILL;
    case VASCU_VENT:
        return decel < -c->accel_hold || (slip < c->slip_hold && decel_max < c->decel_vent)
                   ? VASCU_HOLD
                   : VASCU_VENT;
    case VASCU_HOLD:
        if (slip < c->slip_fill && decel_max < c->decel_vent) return VASCU_REAPPLY;
        if (decel > 0.0f && starts_slide(c, slip, decel_max)) return VASCU_VENT;
        if (slip > c->slip_fill && decel > -c->accel_min && t >= c->hold_wait) return VASCU_VENT;
        return VASCU_HOLD;
    case VASCU_REAPPLY:
        if (starts_slide(c, slip, decel_max)) return VASCU_VENT;
        if (t >= c->reapply_pulse_s + pause_s(u, k)) {
            /* a stage done: the next, or back to plain fill after the last */
            return u->stage[k] >= c->reapply_stages ? VASCU_FILL : VASCU_REAPPLY;
        }
        return VASCU_REAPPLY;
    case VASCU_RESTORE:
    default:
        return t >= c->t_restore_s ? VASCU_FILL : VASCU_RESTORE;
    }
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
        float slip = -1e9f, decel = 0.0f, decel_max = -1e9f;
        uint32_t seen = 0;
        for (uint32_t i = k * per; i < (k + 1) * per; i++) {
            if (u->failed[i]) continue; /* a failed sensor says nothing about its wheel */
            seen++;
            float s = u->v_ref > 0.1f ? (u->v_ref - u->v[i]) / u->v_ref : 0.0f;
            if (s > slip) {
                slip = s;
                decel = u->decel[i];
            }
            if (u->decel[i] > decel_max) decel_max = u->decel[i];
        }
        const enum vascu_valve was = u->state[k];
        enum vascu_valve st = VASCU_FILL;
        u->in_state_s[k] += c->cycle_s;
        if (u->v_ref >= c->v_min && seen > 0) {
            st = next_state(u, k, slip, decel, decel_max);
        }
        /* The release's strongest re-acceleration of the most slipping axle, from the vent
         * that began it; the re-application after its hold is fast if it was strong. */
        if (st == VASCU_VENT && was != VASCU_VENT && was != VASCU_HOLD) u->reaccel[k] = 0.0f;
        if ((st == VASCU_VENT || st == VASCU_HOLD) && -decel > u->reaccel[k]) {
            u->reaccel[k] = -decel;
        }
        if (st == VASCU_REAPPLY && was == VASCU_HOLD) u->fast[k] = u->reaccel[k] > c->accel_fast;
        if (st != was || (st == VASCU_REAPPLY &&
                          u->in_state_s[k] >= c->reapply_pulse_s + pause_s(u, k))) {
            u->in_state_s[k] = 0.0f; /* a new state, or REAPPLY's next stage */
            u->stage[k] = st == VASCU_REAPPLY ? (was == VASCU_REAPPLY ? u->stage[k] + 1u : 1u) : 0u;
        }
        /* The safety timer runs while the brake is released: VENT, HOLD, REAPPLY's pauses.
         * A fill (FILL, RESTORE, a REAPPLY pulse) restarts it. */
        const int filling = st == VASCU_FILL || st == VASCU_RESTORE ||
                            (st == VASCU_REAPPLY && u->in_state_s[k] < c->reapply_pulse_s);
        if (filling) {
            u->released_s[k] = 0.0f;
        } else {
            u->released_s[k] += c->cycle_s;
            if (u->released_s[k] > c->t_release_max) {
                st = VASCU_RESTORE;
                u->in_state_s[k] = 0.0f;
                u->stage[k] = 0u;
                u->released_s[k] = 0.0f;
                u->watchdog_trips++;
            }
        }
        if (st == VASCU_VENT && was != VASCU_VENT) u->vent_cycles[k]++;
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
