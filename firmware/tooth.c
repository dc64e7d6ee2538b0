/* Tooth engine; conventions and contract in firmware/tooth.h.
 *
 * Arithmetic. Every output works in "2N-scaled" angle units: angle * 2N (N = its effective
 * tooth count). In those units a half-tooth is exactly 2^32 long and channel B's quarter-tooth
 * lag is exactly 2^31, so all boundary positions and distances are exact integers; no rounding
 * happens anywhere except the final tick. Only the fraction of a revolution matters for the
 * level (2N half-teeth per revolution is even), and a step never exceeds half a revolution, so
 * the scaled quantities stay below 2^43 and the whole-revolution count is never multiplied.
 *
 * Timing. A boundary at scaled distance d from the step-start angle is crossed at
 *     t0 + d * dt / D,   D = 2N * |angle advance|   (linear interpolation in the step).
 * The division is done once per output per step as a fixed-point reciprocal
 * inv = floor(dt * 2^s / D), s = 64 - bitlen(dt), so each edge costs a multiply and shifts:
 * d <= D gives d * inv <= dt * 2^s < 2^64 (no overflow; the rounding is done after a shift by
 * s - 1 so it cannot overflow either), and the truncation of inv costs at most
 * d / 2^s <= D * dt / 2^63 ticks, on top of the 0.5 of rounding to nearest. */
#include "firmware/tooth.h"

#define LOW32 0xFFFFFFFFu
#define HALF_TOOTH ((uint64_t)1 << 32) /* one half-tooth, scaled units */
#define PHASE_B ((uint64_t)1 << 31)    /* channel B lag: a quarter tooth, scaled units */
#define SEED_FOR_ZERO 0x9E3779B9u      /* xorshift32 must never hold 0 */

/* One output's progress through the boundaries of the current step. */
struct sweep {
    uint64_t d;        /* scaled distance from the step-start angle to the next boundary */
    uint64_t span;     /* D, the scaled angle advance of the step */
    uint64_t inv;      /* ticks per scaled unit, fixed point (0: not computed) */
    uint64_t next_tick;
    uint32_t left;     /* boundaries not yet visited this step */
    uint32_t kl;       /* half-tooth the output is in, 0..2N-1 */
    uint32_t teeth;    /* effective N */
    int8_t dir;        /* +1 forwards, -1 backwards */
    uint8_t level;     /* level of half-tooth kl under the output's settings */
    uint8_t next_level;
    bool transition;   /* a fault change is due at the step start */
    bool has_next;
    bool next_is_transition;
    bool planned;      /* outside its window: located this step (its window is renewed) */
};

static bool active(const struct tooth_config *c, uint32_t o)
{
    return o < 2u * c->axles && ((o & 1u) == 0u || c->channel_b);
}

static uint32_t effective_teeth(const struct tooth_engine *e, uint32_t o)
{
    uint32_t n = e->out[o].fault.teeth;
    return n != 0u ? n : e->cfg.teeth[o >> 1];
}

/* Half-tooth (mod 2N) containing `angle`, and the scaled distance from its start. */
static void locate(int64_t angle, uint32_t teeth, uint64_t phase, uint32_t *kl, uint32_t *frac)
{
    uint32_t f = (uint32_t)((uint64_t)angle & LOW32); /* fraction of a revolution */
    /* +1 half-tooth keeps the sum non-negative under B's phase; q = half-tooth index + 1 */
    uint64_t u = (uint64_t)(2u * teeth) * f + HALF_TOOTH - phase;
    uint32_t q = (uint32_t)(u >> 32);
    *kl = (q == 0u) ? 2u * teeth - 1u : q - 1u; /* q = 0: B's last half-tooth of the rev */
    *frac = (uint32_t)(u & LOW32);
}

/* The angles around `angle` that stay inside its half-tooth of output o, conservatively:
 * R = floor((2^32 - 1) / 2N) under-estimates the raw units per scaled unit, so both ends lie
 * inside the half-tooth [b_k, b_k+1) and a step ending inside crosses no boundary. Costs one
 * 32-bit division, paid only on steps that emit edges. */
static void set_window(struct tooth_engine *e, uint32_t o, int64_t angle);

/* Level of half-tooth kl for an output driven from the angle. */
static uint8_t angle_level(const struct tooth_fault *f, uint32_t kl, uint32_t teeth)
{
    if ((kl & 1u) != 0u) {
        return 0u;
    }
    if (f->missing_count != 0u) {
        uint32_t t = kl >> 1;
        uint32_t rel = t >= f->missing_first ? t - f->missing_first : t + teeth - f->missing_first;
        if (rel < f->missing_count) {
            return 0u;
        }
    }
    return 1u;
}

static uint8_t target_level(const struct tooth_fault *f, uint32_t kl, uint32_t teeth)
{
    switch (f->drive) {
    case TOOTH_DRIVE_STUCK_HIGH:
        return 1u;
    case TOOTH_DRIVE_OPEN:
    case TOOTH_DRIVE_STUCK_LOW:
        return 0u;
    case TOOTH_DRIVE_NORMAL:
    default:
        return angle_level(f, kl, teeth);
    }
}

static uint32_t xorshift32(uint32_t *s)
{
    uint32_t x = *s;
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    *s = x;
    return x;
}

/* Final tick of an angle-driven edge: jitter, then never before the step start nor on/before
 * the output's previous edge. */
static uint64_t place(struct tooth_output *out, uint64_t nominal, uint64_t t0)
{
    uint64_t lo = out->next_min > t0 ? out->next_min : t0;
    uint64_t t = nominal;
    uint32_t j = out->fault.jitter_ticks;
    if (j != 0u) {
        /* multiply-high maps the 32-bit draw onto 0..2J without a division */
        uint32_t u = (uint32_t)(((uint64_t)xorshift32(&out->rng) * (2u * (uint64_t)j + 1u)) >> 32);
        if (u >= j) {
            t += (uint64_t)(u - j);
        } else {
            uint64_t back = (uint64_t)(j - u);
            t = t > back ? t - back : 0u;
        }
    }
    return t < lo ? lo : t;
}

/* Visit boundaries until the next one that changes the level (missing teeth swallow some). */
static void advance(struct tooth_output *out, struct sweep *s, uint64_t t0, uint32_t shift)
{
    s->has_next = false;
    while (s->left != 0u) {
        uint64_t d = s->d;
        s->d += HALF_TOOTH;
        s->left--;
        if (s->dir > 0) {
            s->kl = (s->kl + 1u == 2u * s->teeth) ? 0u : s->kl + 1u;
        } else {
            s->kl = (s->kl == 0u) ? 2u * s->teeth - 1u : s->kl - 1u;
        }
        uint8_t lv = angle_level(&out->fault, s->kl, s->teeth);
        if (lv == s->level) {
            continue;
        }
        s->level = lv;
        /* round to nearest: floor(x / 2^(s-1)) then halve with carry == floor(x/2^s + 1/2) */
        uint64_t nominal = t0 + ((((d * s->inv) >> (shift - 1u)) + 1u) >> 1);
        s->next_tick = place(out, nominal, t0);
        s->next_level = lv;
        s->next_is_transition = false;
        s->has_next = true;
        return;
    }
}

/* Per-output plan of a step from e->angle to angle[]; returns the edge bound or an error.
 * Reads the engine only. */
/* A sweep with nothing to emit: the fields the step reads before anything else sets them
 * (field by field: a whole-struct clear is a library memset, costly in the M4's step). */
static void idle_sweep(struct sweep *w)
{
    w->left = 0u;
    w->span = 0u;
    w->inv = 0u;
    w->transition = false;
    w->has_next = false;
    w->planned = false;
}

static int plan(const struct tooth_engine *e, const int64_t *angle, struct sweep *s)
{
    int need = 0;
    for (uint32_t o = 2u * e->cfg.axles; o < TOOTH_MAX_OUTPUTS; o++) {
        idle_sweep(&s[o]); /* outputs of absent axles; the others are set below */
    }
    for (uint32_t a = 0; a < e->cfg.axles; a++) {
        /* two's-complement difference: right for any |advance| <= 2^31, even across an
         * int64 wrap, which the level (periodic in 2^32) does not notice */
        uint64_t adv = (uint64_t)angle[a] - (uint64_t)e->angle[a];
        bool back = adv > ((uint64_t)1 << 63);
        uint64_t mag = back ? (uint64_t)0 - adv : adv;
        if (mag > TOOTH_MAX_STEP_ANGLE) {
            return TOOTH_ERR_RANGE;
        }
        for (uint32_t o = 2u * a; o < 2u * a + 2u; o++) {
            struct sweep *w = &s[o];
            idle_sweep(w);
            if (!active(&e->cfg, o)) {
                continue;
            }
            const struct tooth_output *cur = &e->out[o];
            if (cur->win_ok && angle[a] >= cur->win_lo && angle[a] <= cur->win_hi) {
                continue; /* inside its window: no boundary, no transition (see set_window) */
            }
            w->planned = true;
            const struct tooth_fault *f = &e->out[o].fault;
            uint32_t frac;
            w->teeth = effective_teeth(e, o);
            locate(e->angle[a], w->teeth, (o & 1u) ? PHASE_B : 0u, &w->kl, &frac);
            w->level = target_level(f, w->kl, w->teeth);
            w->transition = w->level != e->out[o].level;
            w->inv = 0u;
            w->span = (uint64_t)(2u * w->teeth) * mag;
            if (f->drive == TOOTH_DRIVE_NORMAL && mag != 0u) {
                if (!back) {
                    /* boundaries (scaled multiples of 2^32) in (x0, x0 + D] */
                    w->left = (uint32_t)(((uint64_t)frac + w->span) >> 32);
                    w->d = HALF_TOOTH - frac;
                    w->dir = 1;
                } else {
                    /* boundaries in (x0 - D, x0]: the first is the start of our half-tooth */
                    w->left = w->span > frac ? (uint32_t)((w->span - frac + LOW32) >> 32) : 0u;
                    w->d = frac;
                    w->dir = -1;
                }
            }
            need += (int)w->left + (w->transition ? 1 : 0);
        }
    }
    return need;
}

static void set_window(struct tooth_engine *e, uint32_t o, int64_t angle)
{
    uint32_t teeth = effective_teeth(e, o);
    uint32_t kl, frac;
    locate(angle, teeth, (o & 1u) ? PHASE_B : 0u, &kl, &frac);
    uint32_t r = 0xFFFFFFFFu / (2u * teeth);
    uint64_t down = ((uint64_t)frac * r) >> 32;
    uint64_t up = ((uint64_t)(uint32_t)(0xFFFFFFFFu - frac) * r) >> 32; /* HALF - 1 - frac */
    struct tooth_output *out = &e->out[o];
    out->win_lo = angle - (int64_t)down;
    out->win_hi = angle + (int64_t)up;
    out->win_ok = true;
}

static uint32_t bit_length32(uint32_t x)
{
    uint32_t n = 0u;
    for (uint32_t step = 16u; step != 0u; step >>= 1) {
        if ((x >> step) != 0u) {
            x >>= step;
            n += step;
        }
    }
    return n + x; /* x is now 0 or 1 */
}

int tooth_init(struct tooth_engine *e, const struct tooth_config *cfg, const int64_t *angle,
               uint64_t tick)
{
    if (e == NULL || cfg == NULL || angle == NULL || cfg->axles < 1u ||
        cfg->axles > TOOTH_MAX_AXLES) {
        return TOOTH_ERR_ARG;
    }
    for (uint32_t a = 0; a < cfg->axles; a++) {
        if (cfg->teeth[a] < TOOTH_TEETH_MIN || cfg->teeth[a] > TOOTH_TEETH_MAX) {
            return TOOTH_ERR_ARG;
        }
    }
    *e = (struct tooth_engine){0};
    e->cfg = *cfg;
    e->tick = tick;
    for (uint32_t a = 0; a < cfg->axles; a++) {
        e->angle[a] = angle[a];
    }
    for (uint32_t o = 0; o < TOOTH_MAX_OUTPUTS; o++) {
        struct tooth_output *out = &e->out[o];
        out->rng = SEED_FOR_ZERO;
        out->next_min = tick;
        if (active(cfg, o)) {
            uint32_t kl, frac;
            locate(angle[o >> 1], cfg->teeth[o >> 1], (o & 1u) ? PHASE_B : 0u, &kl, &frac);
            out->level = angle_level(&out->fault, kl, cfg->teeth[o >> 1]);
            set_window(e, o, angle[o >> 1]);
        }
    }
    return 0;
}

int tooth_set_fault(struct tooth_engine *e, uint32_t output, const struct tooth_fault *f)
{
    if (e == NULL || f == NULL || !active(&e->cfg, output) ||
        (uint32_t)f->drive > (uint32_t)TOOTH_DRIVE_STUCK_LOW ||
        (f->teeth != 0u && (f->teeth < TOOTH_TEETH_MIN || f->teeth > TOOTH_TEETH_MAX)) ||
        f->jitter_ticks > TOOTH_JITTER_MAX) {
        return TOOTH_ERR_ARG;
    }
    uint32_t n = f->teeth != 0u ? f->teeth : e->cfg.teeth[output >> 1];
    if (f->missing_count > n || (f->missing_count != 0u && f->missing_first >= n)) {
        return TOOTH_ERR_ARG;
    }
    struct tooth_output *out = &e->out[output];
    const struct tooth_fault *cur = &out->fault;
    const bool same = f->drive == cur->drive && f->teeth == cur->teeth &&
                      f->missing_first == cur->missing_first &&
                      f->missing_count == cur->missing_count && f->jitter_ticks == cur->jitter_ticks;
    out->fault = *f;
    out->rng = f->jitter_seed != 0u ? f->jitter_seed : SEED_FOR_ZERO;
    if (!same) {
        out->win_ok = false; /* the next step plans in full (transition, new N) */
    }
    return 0;
}

int tooth_step_need(const struct tooth_engine *e, const int64_t *angle)
{
    struct sweep s[TOOTH_MAX_OUTPUTS];
    if (e == NULL || angle == NULL) {
        return TOOTH_ERR_ARG;
    }
    return plan(e, angle, s);
}

int tooth_step(struct tooth_engine *e, const int64_t *angle, uint64_t tick,
               struct tooth_edge *edges, size_t capacity)
{
    struct sweep s[TOOTH_MAX_OUTPUTS];
    if (e == NULL || angle == NULL || (edges == NULL && capacity != 0u)) {
        return TOOTH_ERR_ARG;
    }
    if (tick <= e->tick || tick - e->tick > TOOTH_MAX_STEP_TICKS) {
        return TOOTH_ERR_TIME;
    }
    /* Fast path, most steps at 10 kHz: every output's new angle inside its window, so no
     * boundary is crossed and (windows are dropped on fault changes) no transition is due. */
    bool quiet = true;
    for (uint32_t o = 0; o < 2u * e->cfg.axles && quiet; o++) {
        const struct tooth_output *out = &e->out[o];
        int64_t a = angle[o >> 1];
        if (active(&e->cfg, o) && (!out->win_ok || a < out->win_lo || a > out->win_hi)) {
            quiet = false;
        }
    }
    if (quiet) {
        for (uint32_t o = 0; o < TOOTH_MAX_OUTPUTS; o++) {
            e->out[o].open = active(&e->cfg, o) && e->out[o].fault.drive == TOOTH_DRIVE_OPEN;
        }
        for (uint32_t a = 0; a < e->cfg.axles; a++) {
            e->angle[a] = angle[a];
        }
        e->tick = tick;
        return 0;
    }
    int need = plan(e, angle, s);
    if (need < 0) {
        return need;
    }
    if ((size_t)need > capacity) {
        return TOOTH_ERR_CAPACITY;
    }
    /* From here on the step cannot fail. */
    if (need == 0) {
        /* No boundary crossed and no fault transition (the window was stale or just short):
         * only the open-circuit flags, the windows and the step's end move. */
        for (uint32_t o = 0; o < TOOTH_MAX_OUTPUTS; o++) {
            e->out[o].open = active(&e->cfg, o) && e->out[o].fault.drive == TOOTH_DRIVE_OPEN;
            if (s[o].planned) {
                set_window(e, o, angle[o >> 1]);
            }
        }
        for (uint32_t a = 0; a < e->cfg.axles; a++) {
            e->angle[a] = angle[a];
        }
        e->tick = tick;
        return 0;
    }
    const uint64_t t0 = e->tick;
    const uint64_t dt = tick - t0;
    const uint32_t shift = 64u - bit_length32((uint32_t)dt); /* 32..63 */

    for (uint32_t o = 0; o < TOOTH_MAX_OUTPUTS; o++) {
        struct sweep *w = &s[o];
        if (!active(&e->cfg, o)) {
            continue;
        }
        e->out[o].open = e->out[o].fault.drive == TOOTH_DRIVE_OPEN;
        if (w->left != 0u) {
            /* B shares A's advance; same N means the same reciprocal, saving the division */
            bool reuse = (o & 1u) && s[o - 1u].inv != 0u && s[o - 1u].span == w->span;
            w->inv = reuse ? s[o - 1u].inv : (dt << shift) / w->span;
        }
        if (w->transition) {
            w->has_next = true;
            w->next_is_transition = true;
            w->next_level = w->level;
            w->next_tick = e->out[o].next_min > t0 ? e->out[o].next_min : t0;
        } else {
            advance(&e->out[o], w, t0, shift);
        }
    }

    /* Merge the per-output sequences (each already in tick order) into one. */
    int n = 0;
    for (;;) {
        uint32_t best = TOOTH_MAX_OUTPUTS;
        for (uint32_t o = 0; o < TOOTH_MAX_OUTPUTS; o++) {
            if (s[o].has_next && (best == TOOTH_MAX_OUTPUTS || s[o].next_tick < s[best].next_tick)) {
                best = o;
            }
        }
        if (best == TOOTH_MAX_OUTPUTS) {
            break;
        }
        struct sweep *w = &s[best];
        struct tooth_output *out = &e->out[best];
        edges[n].tick = w->next_tick;
        edges[n].output = (uint8_t)best;
        edges[n].level = w->next_level;
        n++;
        out->level = w->next_level;
        out->edges++;
        if (!w->next_is_transition) {
            out->net += w->dir;
        }
        out->next_min = w->next_tick + 1u;
        advance(out, w, t0, shift);
    }

    for (uint32_t a = 0; a < e->cfg.axles; a++) {
        e->angle[a] = angle[a];
    }
    for (uint32_t o = 0; o < 2u * e->cfg.axles; o++) {
        if (s[o].planned) {
            set_window(e, o, angle[o >> 1]);
        }
    }
    e->tick = tick;
    return n;
}

uint32_t tooth_edges_bound(uint32_t teeth, uint32_t outputs, uint64_t max_step_angle)
{
    if (teeth > TOOTH_TEETH_MAX) {
        teeth = TOOTH_TEETH_MAX;
    }
    if (max_step_angle > TOOTH_MAX_STEP_ANGLE) {
        max_step_angle = TOOTH_MAX_STEP_ANGLE; /* tooth_step rejects larger advances anyway */
    }
    uint32_t per_output = (uint32_t)(((uint64_t)(2u * teeth) * max_step_angle) >> 32) + 2u;
    return per_output * outputs;
}

uint8_t tooth_level(const struct tooth_engine *e, uint32_t output)
{
    return (e != NULL && output < TOOTH_MAX_OUTPUTS) ? e->out[output].level : 0u;
}

bool tooth_is_open(const struct tooth_engine *e, uint32_t output)
{
    return e != NULL && output < TOOTH_MAX_OUTPUTS && e->out[output].open;
}

uint64_t tooth_edge_count(const struct tooth_engine *e, uint32_t output)
{
    return (e != NULL && output < TOOTH_MAX_OUTPUTS) ? e->out[output].edges : 0u;
}

int64_t tooth_net_count(const struct tooth_engine *e, uint32_t output)
{
    return (e != NULL && output < TOOTH_MAX_OUTPUTS) ? e->out[output].net : 0;
}

bool tooth_output_active(const struct tooth_engine *e, uint32_t output)
{
    return e != NULL && active(&e->cfg, output);
}
