#include "firmware/vascu/vascu.h"

/* Every figure is the project's choice for the default car (model/hanvit200.c); README.md
 * gives the reasoning and the sources each is checked against. */
void vascu_default_config(struct vascu_config *c, uint32_t timer_hz, uint32_t teeth,
                          float diameter, uint32_t valves)
{
    *c = (struct vascu_config){0};
    c->timer_hz = timer_hz;
    c->teeth = teeth;
    c->diameter = diameter;
    c->valves = valves;
    c->variant = VASCU_REF;
    c->cycle_s = 0.005f;        /* 5 ms, a typical WSP control cycle */
    c->dv_vent0 = 0.5f;         /* vent: 1.8 km/h + 8 % (3.2 m/s = 9.6 % at 120 km/h) */
    c->k_vent = 0.08f;
    c->dv_lap0 = 0.3f;          /* stop filling: 1.1 km/h + 4 % */
    c->k_lap = 0.04f;
    c->dv_fill0 = 0.2f;         /* caught up: 0.7 km/h + 2 % */
    c->k_fill = 0.02f;
    c->decel_vent = 4.0f;       /* far above the car's 1.2 m/s^2 emergency deceleration */
    c->blind_gain = 0.5f;       /* thresholds of a valve with a failed sensor */
    c->blind_cap = 0.6f;        /* its pressure limit: share of the pressure memory */
    c->blind_band = 0.05f;      /* above the limit by this much it vents down to it */
    c->blind_free = 0.5f;       /* on the failure: first vented to this share of the limit */
    c->decel_lap = 1.5f;        /* a wheel decelerating 1.5 m/s^2 more than the train */
    c->accel_hold = 2.0f;       /* re-accelerating: the brake is below what the rail takes */
    c->accel_min = 0.5f;        /* slower than that it would take seconds to catch up */
    c->hold_wait = 0.2f;        /* forty cycles: the filtered deceleration has settled */
    c->reapply_pulse_s = 0.03f; /* 5 % of the gap to the demand per pulse at tau 0.6 s */
    c->reapply_pause_s = 0.1f;
    c->reapply_pause_fast_s = 0.03f;
    c->reapply_stages = 6;      /* past the first fill: 6 x 5 % of the gap, then fill */
    c->accel_fast = 6.0f;       /* mu 0.04 on a released wheelset (vascu.h) */
    c->mem_first = 0.8f;        /* first fill to 80 % of the pressure at which it slid */
    c->tau_fill_s = 0.6f;       /* the car's cylinder time constants (brake.tau_fill/vent) */
    c->tau_vent_s = 0.3f;
    c->a_up = 5.0f;             /* a braked trailer car never accelerates: bounds a high sensor */
    c->a_gain = 1.25f;          /* fall bound 25 % + 0.2 m/s^2 over the learned deceleration */
    c->a_margin = 0.2f;
    c->a_ref_min = 0.3f;
    c->a_ref_max = 1.6f;        /* above the car's emergency deceleration on dry rail */
    c->a_learn0 = 0.3f;
    c->a_learn_tau_s = 0.3f;
    c->t_remeasure_s = 1.0f;    /* every axle below the bound for 1 s: under-brake one bogie */
    c->t_remeasure_max_s = 1.2f;
    c->t_slope_min_s = 1.0f;
    c->v_min = 1.0f;            /* 3.6 km/h */
    c->t_release_max = 4.0f;    /* below CA 2025196's 5 s (README) */
    c->t_fill_reset_s = 0.1f;   /* over three re-application pulses: a re-application, not a pulse */
    c->t_restore_s = 1.0f;      /* latched fill after a trip */
    c->t_probe_s = 3.0f;        /* the control re-applies a second before the timer would trip */
    c->speed_window_s = 0.02f;  /* 20 ms: 20 teeth at 120 km/h, lag 10 ms, two cycles */
    c->a_plaus = 150.0f;        /* over a free wheelset's mu 0.55 x 147 m/s^2 on dry rail */
    c->a_plaus_count = 3.0f;
    c->a_plaus_leak_s = 0.1f;
    c->sensor_v_min = 5.0f;     /* 18 km/h: above it a turning wheel gives edges every 10 ms */
    c->cal_max = 0.12f;         /* diameter 840-920 mm (worn-new) is 9 %: 12 % is a fault */
    c->cal_tau_s = 2.0f;
    c->cal_tau_first_s = 0.04f;
    c->cal_first_s = 0.15f;     /* within the brake's 0.15 s dead time */
    c->cal_quiet_s = 0.5f;
    c->cal_wait_s = 0.2f;       /* control waits at most this long for the first calibration */
    c->cal_decel_spread = 0.5f;
    c->cal_decel_max = 1.5f;
    c->cal_fail_s = 0.1f;
}

void vascu_variant(struct vascu_config *c, uint32_t variant)
{
    if (variant >= VASCU_VARIANTS) return;
    c->variant = variant;
    if (variant == VASCU_FIXED_SLOPE) {
        c->a_gain = 0.0f;       /* the old unit: 1.6 m/s^2 whatever the train does */
        c->a_margin = 1.6f;
        c->a_ref_min = 1.6f;
        c->a_ref_max = 1.6f;
    } else if (variant == VASCU_OVERSENSITIVE) {
        c->dv_vent0 *= 0.5f;
        c->k_vent *= 0.5f;
        c->dv_lap0 *= 0.5f;
        c->k_lap *= 0.5f;
        c->dv_fill0 *= 0.5f;
        c->k_fill *= 0.5f;
        c->decel_vent *= 0.5f;
        c->decel_lap *= 0.5f;
    }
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
    for (uint32_t i = 0; i < VASCU_AXLES; i++) {
        u->v[i] = v0;
        u->v_prev[i] = v0;
        u->v_ok[i] = v0;
        u->t_ok[i] = 1e6f; /* no reading yet: the first is taken as it comes */
        u->cal[i] = 1.0f;
    }
    u->v_ref = v0;
    u->a_learn = c->a_learn0;
    u->a_meas = -1.0f;
    u->t_true = -1.0f;
    u->pitch_hz = pitch_m(u) * (float)c->timer_hz; /* tooth pitch x timer rate: m/s x ticks */
}

void vascu_pulse(struct vascu *u, uint32_t axle, uint64_t tick)
{
    if (axle >= VASCU_AXLES) return;
    uint32_t n = u->n_rise[axle];
    if (n > 0 && tick <= u->rise[axle][(n - 1u) % VASCU_RING]) return; /* not after the last */
    u->rise[axle][n % VASCU_RING] = tick;
    u->fresh[axle] += u->fresh[axle] < VASCU_RING;
    /* saturate keeping the ring's phase: n counts on modulo a multiple of the ring */
    u->n_rise[axle] = n + 1u < 2u * VASCU_RING ? n + 1u : VASCU_RING + (n + 1u) % VASCU_RING;
}

/* Tick spans as float through 32 bits (one instruction on the M4F; spans above 51 s at
 * 84 MHz mean a stopped wheel anyway, where the speed is 0 to float precision). */
static float span_f(uint64_t ticks)
{
    return (float)(uint32_t)(ticks > 0xFFFFFFFFu ? 0xFFFFFFFFu : ticks);
}

static float absf(float x) { return x < 0.0f ? -x : x; }

/* Axle i's speed from its edges up to `now` (vascu.h, 1). */
static float reading(struct vascu *u, uint32_t i, uint64_t now)
{
    float v = u->v_ok[i];
    const uint32_t n = u->n_rise[i];
    const uint64_t *r = u->rise[i];
    if (n >= 2u) {
        /* k: the fewest periods back from the last edge that span window_ticks, at most
         * k_max (what the ring holds). The edge the last reading's k reached is `fresh`
         * periods further back now and spans the window from this later last edge too (or
         * it was the ring's limit, which that count reaches again), so k is at most the
         * last k + fresh: from there, one period fewer while the edge one period nearer
         * also spans the window (the edges' ticks rise). */
        const uint64_t last = r[(n - 1u) % VASCU_RING];
        const uint32_t k_max = n - 1u < VASCU_RING - 1u ? n - 1u : VASCU_RING - 1u;
        const uint32_t from = u->span_k[i] + u->fresh[i];
        uint32_t k = from < k_max ? from : k_max;
        while (k > 1u && last - r[(n - k) % VASCU_RING] >= u->window_ticks) k--;
        u->span_k[i] = k;
        u->fresh[i] = 0u;
        v = (float)k * u->pitch_hz / span_f(last - r[(n - 1u - k) % VASCU_RING]);
    }
    /* No edge for longer than the last period: the wheel is slower than that period says. */
    if (n > 0u && now > r[(n - 1u) % VASCU_RING]) {
        float bound = u->pitch_hz / span_f(now - r[(n - 1u) % VASCU_RING]);
        if (bound < v) v = bound;
    } else if (n == 0u && now > 2 * u->cycle_ticks * 20) {
        v = 0.0f; /* never saw a pulse in 0.2 s: stopped (or open circuit) */
    }
    return v;
}

static void fail_sensor(struct vascu *u, uint32_t i, uint8_t why)
{
    if (u->failed[i]) return;
    u->failed[i] = 1;
    u->fail_why[i] = why;
    u->t_failed[i] = u->t_s;
    u->sensor_faults++;
}

static void measure(struct vascu *u, uint64_t now)
{
    const struct vascu_config *c = &u->cfg;
    const int check = c->variant != VASCU_NO_PLAUSIBILITY && u->v_ref > c->sensor_v_min;
    for (uint32_t i = 0; i < VASCU_AXLES; i++) {
        if (u->n_rise[i] < 2u) continue; /* no period yet: v0 as the first estimate */
        float raw = reading(u, i, now);
        const int first = u->t_ok[i] > 1e5f;
        u->t_ok[i] += c->cycle_s;
        /* A change no wheelset can make since the last plausible reading: not used. */
        if (check && !first && absf(raw - u->v_ok[i]) > c->a_plaus * u->t_ok[i]) {
            u->suspect[i] += 1.0f;
            if (u->suspect[i] >= c->a_plaus_count) fail_sensor(u, i, 1u);
        } else {
            u->v_ok[i] = raw;
            u->t_ok[i] = 0.0f;
        }
        u->suspect[i] -= c->cycle_s / c->a_plaus_leak_s;
        if (u->suspect[i] < 0.0f) u->suspect[i] = 0.0f;
        /* from the readings, so that a calibration step is no deceleration */
        if (first) u->v_prev[i] = u->v_ok[i];
        float d = (u->v_prev[i] - u->v_ok[i]) / (c->cycle_s * u->cal[i]);
        u->decel[i] += 0.3f * (d - u->decel[i]); /* first-order filter, ~15 ms */
        u->v_prev[i] = u->v_ok[i];
        u->v[i] = u->v_ok[i] / u->cal[i];
    }
}

/* Diameter calibration and the cross-axle comparison (vascu.h, 2-3). */
static void calibrate(struct vascu *u)
{
    const struct vascu_config *c = &u->cfg;
    if (c->variant == VASCU_NO_PLAUSIBILITY) {
        u->cal_s = c->cal_first_s;
        return;
    }
    float s[VASCU_AXLES];
    uint32_t n = 0;
    float dmin = 1e9f, dmax = -1e9f;
    for (uint32_t i = 0; i < VASCU_AXLES; i++) {
        if (u->failed[i]) continue;
        s[n++] = u->v_ok[i];
        if (u->decel[i] < dmin) dmin = u->decel[i];
        if (u->decel[i] > dmax) dmax = u->decel[i];
    }
    const int first = u->cal_s < c->cal_first_s;
    if (n < 3u || u->v_ref < c->sensor_v_min || dmax - dmin > c->cal_decel_spread ||
        u->a_learn > c->cal_decel_max || (!first && u->quiet_s < c->cal_quiet_s)) {
        return;
    }
    for (uint32_t a = 1; a < n; a++) { /* insertion sort of at most four */
        float x = s[a];
        uint32_t b = a;
        for (; b > 0 && s[b - 1] > x; b--) s[b] = s[b - 1];
        s[b] = x;
    }
    const float med = n % 2u ? s[n / 2u] : 0.5f * (s[n / 2u - 1u] + s[n / 2u]);
    if (med <= 0.0f) return;
    const float g = c->cycle_s / (first ? c->cal_tau_first_s : c->cal_tau_s);
    for (uint32_t i = 0; i < VASCU_AXLES; i++) {
        if (u->failed[i]) continue;
        float ratio = u->v_ok[i] / med;
        if (ratio > 1.0f + c->cal_max) {
            /* faster than any wheel diameter explains: a sensor fault (a wheel reading low
             * may be sliding: left to the control, which releases it) */
            u->cal_out_s[i] += c->cycle_s;
            if (u->cal_out_s[i] >= c->cal_fail_s) fail_sensor(u, i, 2u);
            continue;
        }
        if (ratio < 1.0f - c->cal_max) continue;
        u->cal_out_s[i] = 0.0f;
        u->cal[i] += g * (ratio - u->cal[i]);
    }
    u->cal_s += c->cycle_s;
    if (first && u->cal_s >= c->cal_first_s) u->retake = 1; /* the reference from the
                                                                  calibrated wheels */
}

/* The reference is confirmed by a braked wheel rolling with it: every valve in fill, or a
 * valve in fill for hold_wait whose wheels are all within the fill threshold of v_ref. A
 * released wheel that comes back to the reference confirms nothing: it may meet a reference
 * that has itself fallen below the train. */
static int confirmed(const struct vascu *u)
{
    const struct vascu_config *c = &u->cfg;
    if (u->quiet_s > 0.0f) return 1;
    const uint32_t per = VASCU_AXLES / c->valves;
    const float th = c->dv_fill0 + c->k_fill * u->v_ref;
    for (uint32_t k = 0; k < c->valves; k++) {
        if (u->state[k] != VASCU_FILL || u->in_state_s[k] < c->hold_wait) continue;
        uint32_t seen = 0, near = 0;
        for (uint32_t i = k * per; i < (k + 1u) * per; i++) {
            if (u->failed[i]) continue;
            seen++;
            near += u->v_ref - u->v[i] < th;
        }
        if (seen > 0u && near == seen) return 1;
    }
    return 0;
}

/* Reference speed (vascu.h, 4). */
static void reference(struct vascu *u)
{
    const struct vascu_config *c = &u->cfg;
    float vmax = 0.0f;
    int near = 1;
    for (uint32_t i = 0; i < VASCU_AXLES; i++) {
        if (!u->failed[i] && u->v[i] > vmax) vmax = u->v[i];
    }
    const float a_train = u->a_meas >= 0.0f ? u->a_meas : u->a_learn;
    u->a_bound = c->a_gain * a_train + c->a_margin;
    if (u->a_bound < c->a_ref_min) u->a_bound = c->a_ref_min;
    if (u->a_bound > c->a_ref_max) u->a_bound = c->a_ref_max;
    const float was = u->v_ref;
    const float floor_ref = was - u->a_bound * c->cycle_s;
    if (u->retake) {
        u->v_ref = vmax;
        u->retake = 0;
    } else if (vmax > was) {
        const float up = was + c->a_up * c->cycle_s;
        u->v_ref = c->variant == VASCU_NO_PLAUSIBILITY || vmax < up ? vmax : up;
    } else {
        u->v_ref = vmax > floor_ref ? vmax : floor_ref;
    }
    if (u->v_ref < 0.0f) u->v_ref = 0.0f;
    /* the reference on its bound, below every wheel, while WSP acts: all of them slide;
     * at low speed (below sensor_v_min) until a braked wheel confirms it */
    const int all_slide = vmax < floor_ref && u->quiet_s <= 0.0f &&
                          vmax < u->v_ref - 0.5f * (c->dv_fill0 + c->k_fill * u->v_ref);
    if (u->v_ref < c->sensor_v_min) {
        u->bound_s = confirmed(u) ? 0.0f : u->bound_s + c->cycle_s;
    } else {
        u->bound_s = all_slide ? u->bound_s + c->cycle_s : 0.0f;
    }
    /* Learn the train's deceleration while the wheels roll alike (speeds within the fill
     * threshold, decelerations within cal_decel_spread) and every valve fills: their mean
     * deceleration is then the train's. At most what a_ref_max allows. */
    float dsum = 0.0f, dmin = 1e9f, dmax = -1e9f;
    uint32_t n = 0;
    for (uint32_t i = 0; i < VASCU_AXLES; i++) {
        if (u->failed[i]) continue;
        if (vmax - u->v[i] > c->dv_fill0 + c->k_fill * vmax) near = 0;
        dsum += u->decel[i];
        dmin = u->decel[i] < dmin ? u->decel[i] : dmin;
        dmax = u->decel[i] > dmax ? u->decel[i] : dmax;
        n++;
    }
    if (near && n > 0u && dmax - dmin < c->cal_decel_spread && u->quiet_s > 0.0f &&
        !u->remeasure && vmax > c->sensor_v_min) {
        u->a_learn += (c->cycle_s / c->a_learn_tau_s) * (dsum / (float)n - u->a_learn);
        const float top = (c->a_ref_max - c->a_margin) / (c->a_gain > 0.0f ? c->a_gain : 1.0f);
        u->a_learn = u->a_learn < 0.0f ? 0.0f : (u->a_learn > top ? top : u->a_learn);
        u->t_true = u->t_s;
        u->v_true = vmax;
        u->alike_s += c->cycle_s;
        if (u->alike_s >= c->t_slope_min_s) u->a_meas = -1.0f;
    } else {
        u->alike_s = 0.0f;
    }
}

/* The fastest plausible axle of valve k (-1: none), and whether its valve is re-measuring. */
static int fastest_axle(const struct vascu *u, uint32_t k, uint32_t per)
{
    int best = -1;
    for (uint32_t i = k * per; i < (k + 1u) * per; i++) {
        if (!u->failed[i] && (best < 0 || u->v[i] > u->v[best])) best = (int)i;
    }
    return best;
}

/* A true speed point v now: the slope from the last one is the train's mean deceleration
 * (vascu.h, 4). */
static void true_point(struct vascu *u, float v)
{
    const struct vascu_config *c = &u->cfg;
    const float dt = u->t_s - u->t_true;
    if (u->t_true >= 0.0f && dt >= c->t_slope_min_s) {
        float a = (u->v_true - v) / dt;
        a = a < 0.0f ? 0.0f : a;
        u->a_meas = u->a_meas < 0.0f ? a : 0.5f * (u->a_meas + a);
    }
    u->t_true = u->t_s;
    u->v_true = v;
}

/* Re-measurement when every axle slides (vascu.h, 4). */
static void remeasure(struct vascu *u, uint32_t per)
{
    const struct vascu_config *c = &u->cfg;
    if (c->variant == VASCU_FIXED_SLOPE) return;
    if (!u->remeasure) {
        if (u->bound_s < c->t_remeasure_s || u->v_ref < c->v_min) return;
        /* the valve with the fastest wheel; one whose safety timer would trip during the
         * re-measurement only if no other has the time */
        int best = -1, room = 0;
        uint32_t bk = 0;
        for (uint32_t k = 0; k < c->valves; k++) {
            const int a = fastest_axle(u, k, per);
            const int r = u->out_s[k] + c->t_remeasure_max_s <= c->t_release_max;
            if (a >= 0 && (best < 0 || r > room || (r == room && u->v[a] > u->v[best]))) {
                best = a;
                bk = k;
                room = r;
            }
        }
        if (best < 0) return;
        u->remeasure = (int32_t)bk + 1;
        u->remeasure_s = 0.0f;
        u->remeasure_acc = 0.0f;
        u->remeasures++;
        return;
    }
    const uint32_t k = (uint32_t)u->remeasure - 1u;
    const int a = fastest_axle(u, k, per);
    u->remeasure_s += c->cycle_s;
    if (a < 0) {
        u->remeasure = 0;
        return;
    }
    const float acc = -u->decel[a];
    if (acc > u->remeasure_acc) u->remeasure_acc = acc;
    /* re-accelerated and levelled off: rolling free, at the train's speed */
    if (u->remeasure_acc > c->accel_hold && acc < c->accel_min &&
        u->remeasure_s >= c->tau_vent_s) {
        if (u->v[a] < u->v_ref) u->v_ref = u->v[a];
        true_point(u, u->v[a]);
        u->remeasure = 0;
        u->bound_s = 0.0f;
    } else if (u->remeasure_s >= c->t_remeasure_max_s) {
        u->remeasure = 0;
        u->bound_s = 0.0f;
    }
}

static void set_lines(struct vascu *u, uint32_t k)
{
    const enum vascu_valve st = u->state[k];
    /* REAPPLY: its first fill and its pulses fill, its pauses hold */
    const int pulse = st == VASCU_REAPPLY &&
                      (u->stage[k] == 0u || u->in_state_s[k] < u->cfg.reapply_pulse_s);
    u->hold_line[k] = st == VASCU_HOLD || st == VASCU_VENT || st == VASCU_LAP ||
                      (st == VASCU_REAPPLY && !pulse);
    u->vent_line[k] = st == VASCU_VENT;
}

static float pause_s(const struct vascu *u, uint32_t k)
{
    return u->fast[k] ? u->cfg.reapply_pause_fast_s : u->cfg.reapply_pause_s;
}

/* What one valve's axles show this cycle. */
struct look {
    float dv, decel, decel_max;            /* slip speed and decel of the most slipping axle */
    float th_vent, th_lap, th_fill;        /* slip speed thresholds at this speed */
    float d_lap;                           /* deceleration that stops filling */
    int blind;                             /* an axle of the valve is not seen */
};

static int vents(const struct vascu_config *c, const struct look *l)
{
    return l->dv > l->th_vent || l->decel_max > c->decel_vent;
}

static int laps(const struct look *l) { return l->dv > l->th_lap || l->decel_max > l->d_lap; }

/* A release without a re-application for t_probe_s, the wheel not decelerating: re-apply
 * (at least t_fill_reset_s of fill) to look for adhesion come back. */
static int probe(const struct vascu *u, uint32_t k, const struct look *l)
{
    return u->cfg.variant != VASCU_DUMP_ONLY && u->since_reapply_s[k] >= u->cfg.t_probe_s &&
           l->decel_max < l->d_lap;
}

/* The next state of valve k (vascu.h, 5). */
static enum vascu_valve next_state(struct vascu *u, uint32_t k, const struct look *l)
{
    const struct vascu_config *c = &u->cfg;
    const int dump_only = c->variant == VASCU_DUMP_ONLY;
    const float t = u->in_state_s[k];
    switch (u->state[k]) {
    case VASCU_FILL:
        if (vents(c, l)) return VASCU_VENT;
        return !dump_only && laps(l) ? VASCU_LAP : VASCU_FILL;
    case VASCU_LAP:
        if (vents(c, l)) return VASCU_VENT;
        if (probe(u, k, l)) return VASCU_REAPPLY;
        if (l->dv < l->th_fill && l->decel_max < l->d_lap) return VASCU_FILL;
        /* held above the fill threshold and not coming back: vent a little */
        if (l->dv > l->th_fill && l->decel > -c->accel_min && t >= c->hold_wait) return VASCU_VENT;
        return VASCU_LAP;
    case VASCU_VENT:
        return l->decel < -c->accel_hold || (l->dv < l->th_lap && l->decel < u->a_learn)
                   ? VASCU_HOLD
                   : VASCU_VENT;
    case VASCU_HOLD:
        if (l->dv < l->th_fill && l->decel_max < l->d_lap) {
            return dump_only ? VASCU_FILL : VASCU_REAPPLY;
        }
        if (l->decel_max > c->decel_vent) return VASCU_VENT;
        if (probe(u, k, l)) return VASCU_REAPPLY;
        if (l->dv > l->th_fill && l->decel > -c->accel_min && t >= c->hold_wait) return VASCU_VENT;
        /* deep in the slide and coming back slowly: the brake is still too high */
        if (l->dv > l->th_vent && l->decel > -c->accel_hold && t >= c->hold_wait) return VASCU_VENT;
        return VASCU_HOLD;
    case VASCU_REAPPLY:
        if (vents(c, l)) return VASCU_VENT;
        /* a probe's first fill runs until it has reset the safety timer, unless the wheel
         * slides (vents): the lap criteria do not cut it short */
        if (laps(l) && !(u->probing[k] && u->stage[k] == 0u && u->fill_s[k] < c->t_fill_reset_s)) {
            return VASCU_HOLD;
        }
        if (u->stage[k] == 0u) return VASCU_REAPPLY; /* the first fill: ended in control() */
        if (t >= c->reapply_pulse_s + pause_s(u, k) && u->stage[k] >= c->reapply_stages) {
            return VASCU_FILL;
        }
        return VASCU_REAPPLY;
    case VASCU_RESTORE:
    default:
        return t >= c->t_restore_s ? VASCU_FILL : VASCU_RESTORE;
    }
}

/* Valve k's axles: its own, or with per-axle valves the bogie's other axle where its sensor
 * failed. Fills *l; returns the number of axles seen. */
static uint32_t look_at(const struct vascu *u, uint32_t k, uint32_t per, struct look *l)
{
    const struct vascu_config *c = &u->cfg;
    uint32_t lo = k * per, hi = (k + 1u) * per;
    if (per == 1u && u->failed[k]) {
        lo = k ^ 1u;
        hi = lo + 1u;
    }
    l->dv = -1e9f;
    l->decel = 0.0f;
    l->decel_max = -1e9f;
    uint32_t seen = 0;
    for (uint32_t i = lo; i < hi; i++) {
        if (u->failed[i]) continue; /* a failed sensor says nothing about its wheel */
        seen++;
        float dv = u->v_ref - u->v[i];
        if (dv > l->dv) {
            l->dv = dv;
            l->decel = u->decel[i];
        }
        if (u->decel[i] > l->decel_max) l->decel_max = u->decel[i];
    }
    /* A valve with an axle it cannot see acts on half the slip of the one it sees (README:
     * the unseen wheel may slide more). */
    l->blind = seen < hi - lo || (per == 1u && u->failed[k]);
    const float g = l->blind ? c->blind_gain : 1.0f;
    l->th_vent = g * (c->dv_vent0 + c->k_vent * u->v_ref);
    l->th_lap = g * (c->dv_lap0 + c->k_lap * u->v_ref);
    l->th_fill = g * (c->dv_fill0 + c->k_fill * u->v_ref);
    l->d_lap = u->a_learn + g * c->decel_lap;
    return seen;
}

/* The estimated cylinder pressure of valve k (share of the demand) after this cycle. */
static void estimate(struct vascu *u, uint32_t k)
{
    const struct vascu_config *c = &u->cfg;
    float p = u->p_est[k];
    if (!u->hold_line[k]) {
        p += (1.0f - p) * (c->cycle_s / c->tau_fill_s);
    } else if (u->vent_line[k]) {
        p -= p * (c->cycle_s / c->tau_vent_s);
    }
    u->p_est[k] = p;
}

/* Degraded mode of a valve blind to a trailing axle of its bogie (axles 2 and 4: the car
 * runs towards wheelset 1): braking pitches the bogie onto its leading axle, so the unseen
 * trailing wheel is the lighter one and slides before the seen one (README). The valve's
 * pressure is kept at most blind_cap of its pressure memory (the estimate when its seen axle
 * last began to slide), vented down to it from blind_band above; when the axle goes unseen
 * (it may be sliding already) first vented to blind_free of that limit. A probe's
 * timer-resetting fill is let through. An unseen leading wheel is the heavier one: the seen
 * axle slides first and protects it, no limit. Returns 1 when it changed the state. */
static int blind_limit(struct vascu *u, uint32_t k, const struct look *l, enum vascu_valve *st)
{
    const struct vascu_config *c = &u->cfg;
    if (!l->blind) return 0; /* capping[k] is only ever set on a blind valve, which stays so */
    const uint32_t per = VASCU_AXLES / c->valves;
    int trailing = 0;
    for (uint32_t i = k * per; i < (k + 1u) * per; i++) trailing |= u->failed[i] && (i & 1u);
    if (!trailing || u->p_mem[k] <= 0.0f || *st == VASCU_RESTORE) {
        u->capping[k] = 0;
        return 0;
    }
    const float cap = c->blind_cap * u->p_mem[k];
    if (!u->blind_seen[k]) {
        u->blind_seen[k] = 1;
        u->capping[k] = 2;
    }
    /* the probe's fill (vascu.h, 6): from its start until it has reset the timer */
    if (*st == VASCU_REAPPLY && u->since_reapply_s[k] >= c->t_probe_s) return 0;
    if (u->capping[k] == 2 && u->p_est[k] <= c->blind_free * cap) u->capping[k] = 0;
    if (u->capping[k] == 0 && u->p_est[k] > cap + c->blind_band) u->capping[k] = 1;
    if (u->capping[k] == 1 && u->p_est[k] <= cap) u->capping[k] = 0;
    if (u->capping[k]) {
        if (*st == VASCU_VENT) return 0;
        *st = VASCU_VENT;
        return 1;
    }
    if ((*st == VASCU_FILL || *st == VASCU_REAPPLY) && u->p_est[k] >= cap) {
        *st = VASCU_LAP;
        return 1;
    }
    return 0;
}

static void control(struct vascu *u)
{
    const struct vascu_config *c = &u->cfg;
    const uint32_t per = VASCU_AXLES / c->valves;
    reference(u);
    remeasure(u, per);
    int all_fill = 1;
    for (uint32_t k = 0; k < c->valves; k++) {
        struct look l;
        const uint32_t seen = look_at(u, k, per, &l);
        const enum vascu_valve was = u->state[k];
        enum vascu_valve st = VASCU_FILL;
        u->in_state_s[k] += c->cycle_s;
        /* WSP control from the first calibration on (or cal_wait_s: none possible) */
        const int active = u->v_ref >= c->v_min && seen > 0 &&
                           (u->cal_s >= c->cal_first_s || u->t_s > c->cal_wait_s);
        int capped = 0;
        if (active) {
            st = next_state(u, k, &l);
            if (u->remeasure == (int32_t)k + 1 && st != VASCU_RESTORE) st = VASCU_VENT;
            capped = blind_limit(u, k, &l, &st);
        }
        /* The pressure memory: the estimate when the brake stopped rising for a slide. */
        if (!capped && (st == VASCU_VENT || st == VASCU_LAP) &&
            (was == VASCU_FILL || was == VASCU_REAPPLY) &&
            (!u->restored[k] || u->p_est[k] < u->p_mem[k] || u->p_mem[k] <= 0.0f)) {
            u->p_mem[k] = u->p_est[k]; /* after a trip's latched fill: only lowered */
        }
        if (st != VASCU_FILL && st != VASCU_RESTORE) u->restored[k] = 0;
        /* The release's strongest re-acceleration, from the vent that began it. */
        if (st == VASCU_VENT && was != VASCU_VENT && was != VASCU_HOLD) u->reaccel[k] = 0.0f;
        if ((st == VASCU_VENT || st == VASCU_HOLD) && -l.decel > u->reaccel[k]) {
            u->reaccel[k] = -l.decel;
        }
        if (st == VASCU_REAPPLY && was != VASCU_REAPPLY) {
            u->fast[k] = was == VASCU_HOLD && u->reaccel[k] > c->accel_fast;
            u->probing[k] = u->since_reapply_s[k] >= c->t_probe_s;
        }
        int restart = st != was;
        if (st == VASCU_REAPPLY && was == VASCU_REAPPLY) {
            /* the first fill ends at mem_first of the memory; each stage after its pause */
            if (u->stage[k] == 0u ? u->p_est[k] >= c->mem_first * u->p_mem[k] &&
                                        (!u->probing[k] || u->in_state_s[k] >= c->t_fill_reset_s)
                                  : u->in_state_s[k] >= c->reapply_pulse_s + pause_s(u, k)) {
                restart = 1;
            }
        }
        if (restart) {
            u->stage[k] = st == VASCU_REAPPLY && was == VASCU_REAPPLY ? u->stage[k] + 1u : 0u;
            u->in_state_s[k] = 0.0f;
        }
        /* Safety timer (vascu.h, 6): time out of fill; reset by a long fill only. */
        u->state[k] = st;
        set_lines(u, k);
        if (!active) {
            u->out_s[k] = 0.0f;
            u->fill_s[k] = 0.0f;
            u->since_reapply_s[k] = 0.0f;
        } else if (!u->hold_line[k]) {
            u->fill_s[k] += c->cycle_s;
            if (u->fill_s[k] >= c->t_fill_reset_s) u->since_reapply_s[k] = 0.0f;
            if (u->fill_s[k] >= c->t_fill_reset_s || c->variant == VASCU_TIMER_RESET) {
                u->out_s[k] = 0.0f;
            }
        } else {
            u->fill_s[k] = 0.0f;
            u->since_reapply_s[k] += c->cycle_s;
            u->out_s[k] += c->cycle_s;
            if (u->out_s[k] > c->t_release_max) {
                u->state[k] = VASCU_RESTORE;
                u->in_state_s[k] = 0.0f;
                u->stage[k] = 0u;
                u->out_s[k] = 0.0f;
                u->watchdog_trips++;
                u->restored[k] = 1;
                if (u->remeasure == (int32_t)k + 1) u->remeasure = 0;
                set_lines(u, k);
            }
        }
        if (u->state[k] == VASCU_VENT && was != VASCU_VENT) u->vent_cycles[k]++;
        if (u->state[k] != VASCU_FILL) all_fill = 0;
        estimate(u, k);
    }
    u->quiet_s = all_fill ? u->quiet_s + c->cycle_s : 0.0f;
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
        u->t_s += u->cfg.cycle_s;
        measure(u, u->next_cycle);
        calibrate(u);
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
