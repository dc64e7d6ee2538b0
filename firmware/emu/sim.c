#include "firmware/emu/sim.h"

#include <string.h>

#include "hal/hal_time.h"
#include "model/fmath.h"

#if defined(__ARM_FEATURE_SIMD32)
#include <arm_acle.h>
#endif

/* The rail's cells: 20 KB, once per program (sim.h). */
static struct adh_track track_cells;

void sim_init(struct sim *s)
{
    *s = (struct sim){0};
    s->track = &track_cells;
    s->timer_hz = HAL_TICK_HZ;
    config_defaults(&s->cfg);
}

/* An axle with a negative axleN.mu meets the track: the profile's cell under it, or clean
 * rail when the profile is empty. */
static float axle_mu(const struct sim *s, int i)
{
    if (s->cfg.mu[i] >= 0.0f) return s->cfg.mu[i];
    return s->adh_on ? s->adh.mu[i] : s->cfg.adh.mu_clean;
}

static void update_inputs(struct sim *s)
{
    for (int i = 0; i < PLANT_AXLES; i++) {
        s->in.mu[i] = axle_mu(s, i);
    }
    s->in.p_demand = config_brake_demand(&s->cfg, &s->consts);
}

static uint32_t stream_every(float hz, float dt)
{
    if (!(hz > 0.0f)) return 0;
    float n = 1.0f / (hz * dt) + 0.5f;
    return n < 1.0f ? 1u : (uint32_t)n;
}

/* The conditions between parameters that a real car meets (each parameter alone is within
 * its range): 0, or -1 with the condition in *why. */
static int car_check(const struct plant_params *p, const char **why)
{
    float r_min = p->r_wheel[0], r_max = p->r_wheel[0];
    for (int i = 1; i < PLANT_AXLES; i++) {
        r_min = p->r_wheel[i] < r_min ? p->r_wheel[i] : r_min;
        r_max = p->r_wheel[i] > r_max ? p->r_wheel[i] : r_max;
    }
    float d_max = 2.0f * r_max;
    if (!(2.0f * p->l2 > d_max)) {
        *why = "a bogie's wheels overlap: 2 car.l2 (wheelbase) must exceed the wheel diameter";
        return ERR_INVALID;
    }
    if (!(2.0f * (p->l1 - p->l2) > d_max)) {
        *why = "the bogies' inner wheelsets overlap: 2 (car.l1 - car.l2) must exceed the wheel"
               " diameter";
        return ERR_INVALID;
    }
    if (!(p->h_body > p->h_as && p->h_body > p->h_yd && p->h_body > p->h_tl)) {
        *why = "car.h_body must be above susp.h_as, susp.h_yd and susp.h_tl (the carbody rests"
               " on them)";
        return ERR_INVALID;
    }
    if (!(p->kx_as > 0.0f || p->kx_tl > 0.0f)) {
        *why = "nothing holds the carbody on its bogies: susp.kx_as or susp.kx_tl must be above 0";
        return ERR_INVALID;
    }
    if (!(p->brake.r_disk < r_min)) {
        *why = "disk.radius must be below the wheel's rolling radius";
        return ERR_INVALID;
    }
    if (!(p->i_ws <= p->m_ws * r_max * r_max)) {
        *why = "wheelset.inertia exceeds car.m_wheelset x wheel radius^2 (more than all its"
               " mass at the rim)";
        return ERR_INVALID;
    }
    if (!(p->brake.a_piston * p->brake.p_max > p->brake.f_spring)) {
        *why = "brake.f_spring beats the piston: brake.a_piston x brake.p_max must exceed it";
        return ERR_INVALID;
    }
    return 0;
}

static float momentum_speed(const struct sim *s);

int sim_start(struct sim *s, const char **why)
{
    struct plant_params p;
    config_to_plant(&s->cfg, &p);
    if (car_check(&p, why) != 0) {
        return ERR_INVALID;
    }
    struct plant_consts c;
    if (plant_prepare(&p, &c) != 0) {
        *why = "parameters do not make a physical car (check masses, pressures, spring force)";
        return ERR_INVALID;
    }
    int rc = config_check(&s->cfg, why);
    if (rc) return rc;
    rc = config_check_step(&s->cfg, why);
    if (rc) return rc;
    /* The timer tick must divide the step: edges are placed in whole ticks of model time. */
    float ticks_f = p.dt * (float)s->timer_hz;
    uint64_t ticks = (uint64_t)(ticks_f + 0.5f);
    float mismatch = (float)ticks - ticks_f;
    if (ticks == 0 || mismatch > 1e-6f * ticks_f || -mismatch > 1e-6f * ticks_f) {
        *why = "sim.dt must be a whole number of timer ticks (e.g. 1e-4: 8400 at 84 MHz, 10000 at 100 MHz)";
        return ERR_INVALID;
    }
    /* Edge buffer: the worst step is the top speed on the smallest wheel, plus 20 % margin. */
    float r_min = p.r_wheel[0];
    for (int i = 1; i < PLANT_AXLES; i++) r_min = p.r_wheel[i] < r_min ? p.r_wheel[i] : r_min;
    float max_rev = 1.2f * (CONFIG_V_MAX_KMH / 3.6f) / r_min / 6.28318531f * p.dt;
    uint64_t max_angle = (uint64_t)(max_rev * (float)PLANT_ANGLE_ONE_REV);
    uint32_t outputs = s->cfg.channel_b ? TOOTH_MAX_OUTPUTS : TOOTH_MAX_AXLES;
    if (tooth_edges_bound((uint32_t)s->cfg.teeth, outputs, max_angle) > SIM_EDGE_CAP) {
        *why = "tooth.count x sim.dt gives more edges per step than the edge buffer holds";
        return ERR_INVALID;
    }
    struct tooth_config tc = {PLANT_AXLES, {0}, s->cfg.channel_b != 0};
    for (int i = 0; i < PLANT_AXLES; i++) tc.teeth[i] = (uint32_t)s->cfg.teeth;
    struct tooth_engine te;
    struct plant_state ps;
    float v0 = s->cfg.v0_kmh / 3.6f;
    /* Constant-force mode is the seed's validation case: the force acts from t = 0. Every
     * other mode starts with empty cylinders and goes through dead time and lag. */
    float p_start = s->cfg.brake_mode == BRAKE_CONSTANT ? config_brake_demand(&s->cfg, &c) : 0.0f;
    plant_reset(&c, &ps, v0, p_start);
    if (tooth_init(&te, &tc, ps.angle, 0) != 0) {
        *why = "tooth engine refused the configuration";
        return ERR_INVALID;
    }
    struct adh_consts ac;
    if (adhesion_prepare(&s->cfg.adh, &p, &ac, why) != 0) {
        return ERR_INVALID;
    }
    s->consts = c;
    s->guard_mass = c.mass_total;
    s->adh_c = ac;
    s->adh_on = s->cfg.adh.n_stretch > 0;
    if (s->adh_on) {
        adhesion_reset(&s->adh_c, &s->cfg.adh, s->track, &s->adh);
    }
    update_inputs(s);
    for (uint32_t o = 0; o < TOOTH_MAX_OUTPUTS; o++) {
        /* Faults set before the run; refused ones (channel B without tooth.channel_b) stay
         * recorded and are reported by `status`, not applied. */
        (void)tooth_set_fault(&te, o, &s->faults[o]);
    }
    s->state = ps;
    s->v_cm = momentum_speed(s);
    s->tooth = te;
    struct vdec_config dc;
    vdec_default_config(&dc, (uint32_t)c.n_cyl, s->timer_hz);
    vdec_init(&s->dec, &dc, 0);
    s->ticks_per_step = ticks;
    s->tick = 0;
    s->end_tick = sim_steps_of(s->cfg.t_end, p.dt) * ticks;
    s->v_stop = s->cfg.v_stop_kmh / 3.6f;
    s->guard_dv = SIM_GUARD_ACCEL * p.dt;
    s->guard_v_max = SIM_GUARD_V_OVER * v0 + SIM_GUARD_V_NEG;
    s->guard_hi2 = ((fm_float_to_bits(s->guard_v_max) >> 16) - 1u) * 0x10001u;
    s->error_why = NULL;
    s->fault_steps = 0;
    s->valve_fault = 0;
    s->n_edges = 0;
    s->stream_every = stream_every(s->stream_hz, p.dt);
    s->stream_left = 0;
    for (int k = 0; k < BRAKE_MAX_CYL; k++) {
        s->in.valve[k] = VALVE_FILL;
    }
    stats_reset(&s->stats, v0);
    s->running = 1;
    s->finished = 0;
    s->started = 1;
    return 0;
}

void sim_stop(struct sim *s) { s->running = 0; }

void sim_set_param(struct sim *s, const struct param_value *pv)
{
    param_store(&s->cfg, pv);
    if (s->started) {
        update_inputs(s);   /* consts are valid from sim_start on */
    }
}

uint64_t sim_steps_of(float t, float dt)
{
    return dt > 0.0f ? (uint64_t)((double)t / (double)dt + 0.5) : 0u;
}

float sim_time_s(const struct sim *s) { return plant_time_s(&s->consts, &s->state); }

uint64_t sim_steps_done(const struct sim *s)
{
    return s->ticks_per_step ? s->tick / s->ticks_per_step : 0u;
}

int sim_set_fault(struct sim *s, uint32_t output, const struct tooth_fault *f)
{
    if (output >= TOOTH_MAX_OUTPUTS) return ERR_BAD_VALUE;
    if (output % 2u && !s->cfg.channel_b) return ERR_STATE;
    /* tooth_set_fault changes nothing when it refuses (tooth.h): no copy to try it on */
    if (s->started && tooth_set_fault(&s->tooth, output, f) != 0) return ERR_BAD_VALUE;
    s->faults[output] = *f;
    return 0;
}

int sim_set_stream(struct sim *s, float hz)
{
    if (!(hz >= 0.0f) || hz > 1000.0f) return ERR_RANGE;
    s->stream_hz = hz;
    s->stream_every = stream_every(hz, s->started ? s->consts.p.dt : s->cfg.plant.dt);
    /* the one 64-bit modulo: from here on sim_step counts down */
    const uint32_t phase = s->stream_every ? (uint32_t)(s->state.step % s->stream_every) : 0u;
    s->stream_left = phase ? s->stream_every - phase : 0u;
    return 0;
}

int sim_stream_due(const struct sim *s)
{
    return s->stream_every && s->stream_left == 0u;
}

/* The step guard (sim.h): NULL while the state is physics, or what left it. Non-finite
 * values anywhere make the sum non-finite (inf - inf and NaN are not 0); a finite sum that
 * overflows is as meaningless. The car's momentum changes only by the rail's forces (the
 * suspension's are internal and applied in pairs), so its centre of mass cannot decelerate
 * by more than mu g <= 1 g however the suspension rings. */
static float momentum_speed(const struct sim *s)
{
    const struct plant_state *st = &s->state;
    const struct plant_params *p = &s->consts.p;
    float m = p->m_body * st->v_body + p->m_bogie * (st->v_bogie[0] + st->v_bogie[1]) +
              p->m_ws * ((st->v_ws[0] + st->v_ws[1]) + (st->v_ws[2] + st->v_ws[3]));
    return m / s->guard_mass;
}

/* lo <= x <= hi for lo < 0 < hi, from x's bits (lo_bits, hi_bits: the bounds' bits), in
 * integer comparisons (a float comparison is VCMP, VMRS and a branch; these are CMP and a
 * branch). Exact for every x: a float x >= lo (negative) when its bits as unsigned are at most
 * lo's (the positive ones all are: their sign bit is clear; a negative float's magnitude grows
 * with its bits), and x <= hi (positive) when its bits as signed are at most hi's (the negative
 * ones all are). A NaN fails one of the two, as it fails the float comparisons: with its sign
 * bit set it is above lo's bits, without it above hi's. */
static inline int speed_in(uint32_t x_bits, uint32_t lo_bits, int32_t hi_bits)
{
    return x_bits <= lo_bits && (int32_t)x_bits <= hi_bits;
}

/* Every speed in the guard's range (sim.h): the bodies' in [-SIM_GUARD_V_NEG, guard_v_max],
 * the rims' in [-SIM_GUARD_RIM_NEG, guard_v_max]; a NaN or inf fails. */
static inline int speeds_in(const struct sim *s)
{
    const struct plant_state *st = &s->state;
    /* guard_v_max >= SIM_GUARD_V_NEG > 0 (train.v0 >= 0): speed_in's bounds */
    const uint32_t lo = fm_float_to_bits(-SIM_GUARD_V_NEG);
    const uint32_t rim_lo = fm_float_to_bits(-SIM_GUARD_RIM_NEG);
    const int32_t hi = (int32_t)fm_float_to_bits(s->guard_v_max);
    int ok = speed_in(fm_float_to_bits(st->v_body), lo, hi);
    for (int j = 0; j < PLANT_BOGIES; j++) {
        ok = ok && speed_in(fm_float_to_bits(st->v_bogie[j]), lo, hi);
    }
    for (int i = 0; i < PLANT_AXLES; i++) {
        ok = ok && speed_in(fm_float_to_bits(st->v_ws[i]), lo, hi) &&
             speed_in(fm_float_to_bits(st->out[i].v_wheel), rim_lo, hi);
    }
    return ok;
}

/* speeds_in on the Cortex-M4's halfword saturating arithmetic (on other targets speeds_in
 * itself), two speeds a word: their top halves (sign, exponent and the mantissa's first 7 bits)
 * side by side, each compared with the top half of a bound's bits less 1. A speed passes the top
 * speed's test when its half as signed is at most that (QSUB16: the bound less it is not
 * negative; a negative speed's half is below every positive one), and the negative bound's when
 * its half as unsigned is at most that (UQSUB16: it less the bound saturates to 0; a positive
 * speed's half is below every negative one's); its bits are then below the bound's, inside
 * speeds_in's range. A NaN or inf fails (its exponent is all ones), and so does a speed out of
 * range or with a bound's top half (within 1/128 of it), which guard_full decides exactly: a
 * conservative test, never a wrong pass (tests/test_guard.c, under QEMU). */
#if defined(__ARM_FEATURE_SIMD32) && !defined(__ARM_BIG_ENDIAN)
static inline uint32_t top_half(const float *f)
{
    uint16_t h;
    memcpy(&h, (const char *)f + 2, sizeof h);
    return h;
}
#endif

static inline int speeds_in_fast(const struct sim *s)
{
#if defined(__ARM_FEATURE_SIMD32) && !defined(__ARM_BIG_ENDIAN)
    const struct plant_state *st = &s->state;
    const uint32_t hi = s->guard_hi2;
    const uint32_t lo = ((fm_float_to_bits(-SIM_GUARD_V_NEG) >> 16) - 1u) * 0x10001u;
    const uint32_t rim_lo = ((fm_float_to_bits(-SIM_GUARD_RIM_NEG) >> 16) - 1u) * 0x10001u;
    /* the top halves read as they are (LDRH: the M4 is little-endian), two to a word (the
     * eleventh with a 0) */
#define SIM_PAIR(a, b) (top_half(&(a)) | top_half(&(b)) << 16)
    const uint32_t pair[6] = {SIM_PAIR(st->v_body, st->v_bogie[0]),
                              SIM_PAIR(st->v_bogie[1], st->v_ws[0]),
                              SIM_PAIR(st->v_ws[1], st->v_ws[2]),
                              top_half(&st->v_ws[3]), /* with a 0: it passes both */
                              SIM_PAIR(st->out[0].v_wheel, st->out[1].v_wheel),
                              SIM_PAIR(st->out[2].v_wheel, st->out[3].v_wheel)};
#undef SIM_PAIR
    uint32_t over = 0u, under = 0u; /* a half's sign bit set / a half non-zero: it failed */
    for (int k = 0; k < 6; k++) {
        over |= (uint32_t)__qsub16((int16x2_t)hi, (int16x2_t)pair[k]);
        under |= __uqsub16(pair[k], k < 4 ? lo : rim_lo);
    }
    return ((over & 0x80008000u) | under) == 0u;
#else
    return speeds_in(s);
#endif
}

/* The guard as sim.h defines it, every value of the state summed: the step's slow way, taken
 * when the fast way (guard below) finds anything out of the ordinary, so that the verdict and
 * its text are this one's. */
__attribute__((noinline)) static const char *guard_full(struct sim *s, float v_cm_prev)
{
    const struct plant_state *st = &s->state;
    float sum = st->v_body + st->vz_body + st->om_body + st->z_body + st->th_body;
    for (int j = 0; j < PLANT_BOGIES; j++) {
        sum += st->v_bogie[j] + st->vz_bogie[j] + st->om_bogie[j] + st->z_bogie[j] +
               st->th_bogie[j] + st->dx_bogie[j];
    }
    for (int i = 0; i < PLANT_AXLES; i++) sum += st->v_ws[i] + st->w_ws[i] + st->dx_ws[i];
    if (!(sum - sum == 0.0f)) return "the model's state is not finite (NaN or inf)";
    s->v_cm = momentum_speed(s);
    /* |dv| > guard_dv: dv > guard_dv or -dv > guard_dv (the state is finite here) */
    if (fm_absf(s->v_cm - v_cm_prev) > s->guard_dv) {
        return "the car's acceleration beyond 50 m/s^2 (5 g; the rail's friction brakes at most"
               " 1 g)";
    }
    if (!speeds_in(s)) {
        return "a body speed below -0.3 m/s, a rim speed below -2 m/s, or either above 1.05"
               " train.v0 + 0.3 m/s";
    }
    return NULL;
}

/* The guard on a state plant_step left, in the step: the speeds' ranges, then the heave and
 * pitch positions summed and the centre of mass's change in one comparison (a finite sum less
 * itself is +0, and +0 + |dv| is |dv|; a sum that is not finite makes it NaN, which fails it);
 * anything out of the ordinary goes to guard_full for the verdict. plant_step integrates each of those positions from its rate as
 * the step left it (z_body += h vz_body, th_body += h om_body, the bogies' alike; h > 0), so a
 * rate that is not finite makes its position not finite in the same step; the rims are r w_ws,
 * so a spin that is not finite fails their range test. The longitudinal deflections change
 * only by h times a difference of two range-tested speeds (dx_bogie[j] += h (v_bogie[j] -
 * v_body), dx_ws[i] += h (v_ws[i] - v_body)): from their finite start they stay finite while
 * the speeds pass, so they are not summed. A NaN or inf that a step puts anywhere in the state
 * thus reaches guard_full in that step (tests/test_sim.c injects one into each value).
 * v_cm_prev: the centre of mass's speed before the step; s->v_cm after it, once the state is
 * finite. */
static inline const char *guard(struct sim *s, float v_cm_prev)
{
    const struct plant_state *st = &s->state;
    if (speeds_in_fast(s)) {
        const float sum = (st->z_body + st->th_body) + (st->z_bogie[0] + st->th_bogie[0]) +
                          (st->z_bogie[1] + st->th_bogie[1]);
        s->v_cm = momentum_speed(s);
        if ((sum - sum) + fm_absf(s->v_cm - v_cm_prev) <= s->guard_dv) {
            return NULL;
        }
    }
    return guard_full(s, v_cm_prev); /* one call: its arguments are set up there only */
}

const char *sim_guard_of(struct sim *s, float v_cm_prev)
{
    return guard(s, v_cm_prev);
}


/* valves_take with a valve in FAULT: the others take their states, and the statistics
 * their mask. Not inlined: a drive-line fault only. */
__attribute__((noinline)) static void valves_take_fault(struct sim *s)
{
    int fault = 0;
    for (uint32_t v = 0; v < (uint32_t)s->consts.n_cyl; v++) {
        enum vdec_state st = vdec_state_of(&s->dec, v);
        if (st == VDEC_FAULT) {
            /* Vent without hold: reported by the decoder; the pneumatics keep the last
             * legal state rather than guess what the valve does. */
            s->fault_steps++;
            fault = 1;
            continue;
        }
        s->in.valve[v] = (enum valve_state)st;
    }
    s->valve_fault = fault;
    stats_valves(&s->stats, s->in.valve, s->consts.n_cyl);
}

/* The decoder's valve states into the next steps' inputs and the statistics' venting mask,
 * from the line levels the states show (vdec_reported: hold bit 2v, vent bit 2v+1). Without
 * a FAULT (vent without hold) every valve takes its state: the valves past n_cyl have no
 * lines and stay FILL, as their inputs are; the venting ones have both lines. */
static inline void valves_take(struct sim *s)
{
    _Static_assert(BRAKE_MAX_CYL <= VDEC_MAX_VALVES, "a cylinder's valve is a decoder's");
    const uint32_t lines = vdec_reported(&s->dec);
    const uint32_t hold = lines & 0x55u, vent = (lines >> 1) & 0x55u;
    if ((vent & ~hold) != 0u) {
        valves_take_fault(s);
        return;
    }
    for (uint32_t v = 0; v < BRAKE_MAX_CYL; v++) {
        s->in.valve[v] = (enum valve_state)vdec_state_of(&s->dec, v);
    }
    s->valve_fault = 0;
    uint32_t mask = hold & vent;        /* bit 2v: valve v vents */
    mask = (mask | (mask >> 1)) & 0x33u;
    mask = (mask | (mask >> 2)) & 0x0fu; /* bit v */
    stats_vent_mask(&s->stats, mask);
}

int sim_step(struct sim *s)
{
    if (!s->running) {
        s->n_edges = 0;
        return 0;
    }
    if (s->adh_on) {
        /* only an axle entering a cell meets a new mu (update_inputs set the others) */
        int i = adhesion_step(&s->adh_c, s->track, &s->adh, &s->state);
        if (i >= 0 && s->cfg.mu[i] < 0.0f) s->in.mu[i] = s->adh.mu[i];
    }
    /* s->v_cm: the state's momentum speed, as the last step (or sim_start) left both */
    plant_step(&s->consts, &s->state, &s->in);
    const char *bad = guard(s, s->v_cm);
    if (bad) {
        /* ended as an error, never as a stop: the statistics keep the last sane step */
        s->error_why = bad;
        s->n_edges = 0;
        s->running = 0;
        s->finished = 1;
        return SIM_ERR_DIVERGED;
    }
    s->tick += s->ticks_per_step;
    /* 0 when state.step is a multiple of stream_every (with stream_every 0 it wraps, unread) */
    s->stream_left = s->stream_left ? s->stream_left - 1u : s->stream_every - 1u;
    if (stats_update(&s->stats, &s->consts, &s->state, s->v_stop) && s->cfg.stop_at_rest) {
        s->end_tick = s->tick; /* the run ends with this step */
    }
    uint64_t now = sim_tick(s);
    int n = tooth_step(&s->tooth, s->state.angle, now, s->edges, SIM_EDGE_CAP);
    if (n < 0) {
        s->n_edges = 0;
        s->running = 0;
        s->finished = 1;
        return n;
    }
    s->n_edges = n;
    /* The decoder's states change rarely: copied when they did, and while one is FAULT
     * (counted every step). */
    const bool changed = vdec_update_later(&s->dec, now);
    if (__builtin_expect(changed || s->valve_fault, 0)) {
        valves_take(s);
    }
    /* tick is state.step x ticks_per_step */
    if (now >= s->end_tick) {
        s->running = 0;
        s->finished = 1;
    }
    return 0;
}
