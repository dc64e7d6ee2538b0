/* Tooth engine tests: every emitted edge is checked against an independent reference written
 * from the definition in firmware/signal/tooth.h (k = floor((2N angle - phase) / 2^32), level = k
 * even), with the exact crossing time from the linear interpolation in double precision.
 * Trajectories are generated here (no plant model): constant-deceleration stops from 400, 200,
 * 100 and 5 km/h with a hold at standstill, the same with sudden wheel locks and spin-ups,
 * random forward/backward motion with random step lengths, and exact-boundary landings. */
#include <stdint.h>
#include <string.h>

#include "firmware/signal/tooth.h"
#include "tests/check.h"

/* The timer clock the engine's ticks count: every test runs at the boards' 84, 90 and 100 MHz
 * (main); STEP is the 100 us step in ticks at that clock. */
static double TIMER_HZ;
static uint32_t STEP;
#define PI 3.14159265358979323846
#define EDGE_BUF 1024 /* edges per step the harness can take (at most 8 x 84 here) */
/* Cross-built for QEMU (doubles in software on an emulated M4) the full runs would take
 * minutes: there the stops use TEST_SCALE times the deceleration (same speed range, fewer
 * steps) and the random test TEST_SCALE times fewer steps. Natively the full set runs. */
#if defined(__arm__)
#define TEST_SCALE 10
#else
#define TEST_SCALE 1
#endif
/* Per-edge bound documented in tooth.h: 0.5 for rounding to the nearest tick, plus dt/2^21
 * for the single-precision interpolation; the double-precision reference itself is good to
 * ~1e-9 tick (53-bit quotient times dt <= 2^24), allowed as 1e-8. */
static double tick_tol(double dt)
{
    return 0.5 + dt / 2097152.0 + 1e-8;
}

/* ---------------------------------------------------------------- reference model */

static int64_t floor_div(int64_t a, int64_t b) /* b > 0 */
{
    int64_t q = a / b;
    return (a % b != 0 && a < 0) ? q - 1 : q;
}

static int64_t mod_pos(int64_t a, int64_t b)
{
    int64_t m = a % b;
    return m < 0 ? m + b : m;
}

struct ref_out {
    bool active;
    struct tooth_fault f; /* as set; applies from the next step, like the engine */
    uint32_t teeth_cfg;
    int64_t phase; /* 0 for A, 2^31 for B, in 2N-scaled units */
    int level;
    uint64_t last_tick;
    bool has_last;
    uint64_t edges;
    int64_t net;
    int64_t k_init; /* half-tooth index at init (healthy-output net invariant) */
    bool ever_faulted;
};

static uint32_t ref_teeth(const struct ref_out *r)
{
    return r->f.teeth ? r->f.teeth : r->teeth_cfg;
}

/* Half-tooth index straight from the definition; |angle| < 2^51 in every test here. */
static int64_t ref_k(const struct ref_out *r, int64_t angle)
{
    int64_t two_n = 2 * (int64_t)ref_teeth(r);
    return floor_div(two_n * angle - r->phase, (int64_t)1 << 32);
}

static int ref_level_k(const struct ref_out *r, int64_t k)
{
    int64_t n = ref_teeth(r);
    int64_t kl = mod_pos(k, 2 * n);
    if (kl % 2 != 0) {
        return 0;
    }
    if (r->f.missing_count && mod_pos(kl / 2 - (int64_t)r->f.missing_first, n) < (int64_t)r->f.missing_count) {
        return 0;
    }
    return 1;
}

static int ref_target(const struct ref_out *r, int64_t angle)
{
    switch (r->f.drive) {
    case TOOTH_DRIVE_STUCK_HIGH:
        return 1;
    case TOOTH_DRIVE_OPEN:
    case TOOTH_DRIVE_STUCK_LOW:
        return 0;
    default:
        return ref_level_k(r, ref_k(r, angle));
    }
}

/* ---------------------------------------------------------------- statistics */

struct err_stats {
    uint64_t n;
    double sum_abs, max_abs, sum;
    double max_round; /* largest |err| - dt/2^21: the rounding part of the documented bound */
    uint64_t hist[6]; /* |err| in [0,0.1) ... [0.5,0.6) ticks */
};

static struct err_stats g_err;      /* exact edges, whole test */
static uint64_t g_clamped;          /* the same, summed over the whole test */
static uint64_t g_stops_edges;      /* edges checked in the stop trajectories */
static double g_stops_max;          /* and their largest |tick error| */

struct jit_stats {
    uint64_t n;
    double sum;
    int64_t min, max;
};

/* ---------------------------------------------------------------- harness */

struct harness {
    struct tooth_engine e;
    struct ref_out r[TOOTH_MAX_OUTPUTS];
    uint32_t axles;
    int64_t angle[TOOTH_MAX_AXLES];
    uint64_t tick;
    uint64_t mismatches;
    uint64_t steps;
    uint64_t edges_checked;
    uint64_t clamped; /* exact edges moved by the strictly-increasing rule */
    double max_err;   /* largest |tick error| of an exact edge */
    double dt;        /* length of the step being checked, ticks */
    struct jit_stats jit;
    struct tooth_edge buf[EDGE_BUF];
    int last_n;
};

static struct harness g_h, g_h2; /* static: too big for a small MCU stack under QEMU */

static void mismatch(struct harness *h, const char *what, uint32_t o, double a, double b)
{
    if (h->mismatches < 8) {
        printf("  mismatch step %llu output %u: %s (%.6f vs %.6f)\n", (unsigned long long)h->steps,
               (unsigned)o, what, a, b);
    }
    h->mismatches++;
}

static int h_init(struct harness *h, uint32_t axles, const uint32_t *teeth, bool channel_b,
                  const int64_t *angle, uint64_t tick)
{
    struct tooth_config cfg = {0};
    cfg.axles = axles;
    cfg.channel_b = channel_b;
    for (uint32_t a = 0; a < axles; a++) {
        cfg.teeth[a] = teeth[a];
    }
    memset(h, 0, sizeof *h);
    int rc = tooth_init(&h->e, &cfg, angle, tick);
    h->axles = axles;
    h->tick = tick;
    h->jit.min = INT64_MAX;
    h->jit.max = INT64_MIN;
    for (uint32_t a = 0; a < axles; a++) {
        h->angle[a] = angle[a];
    }
    for (uint32_t o = 0; o < TOOTH_MAX_OUTPUTS; o++) {
        struct ref_out *r = &h->r[o];
        r->active = o < 2 * axles && (o % 2 == 0 || channel_b);
        if (!r->active) {
            continue;
        }
        r->teeth_cfg = teeth[o / 2];
        r->phase = (o % 2) ? ((int64_t)1 << 31) : 0;
        r->level = ref_target(r, angle[o / 2]);
        r->k_init = ref_k(r, angle[o / 2]);
    }
    return rc;
}

static int h_fault(struct harness *h, uint32_t o, const struct tooth_fault *f)
{
    int rc = tooth_set_fault(&h->e, o, f);
    if (rc == 0) {
        h->r[o].f = *f;
        if (f->drive != TOOTH_DRIVE_NORMAL || f->teeth || f->missing_count || f->jitter_ticks) {
            h->r[o].ever_faulted = true;
        }
    }
    return rc;
}

/* Index of the next edge of output o in buf[from..n), or n. */
static int next_of(const struct harness *h, int n, int from, uint32_t o)
{
    while (from < n && h->buf[from].output != o) {
        from++;
    }
    return from;
}

/* Check one engine edge of output o against the reference expectation. */
static void check_edge(struct harness *h, uint32_t o, const struct tooth_edge *ed, int level,
                       bool transition, double exact, uint64_t t0, double tol)
{
    struct ref_out *r = &h->r[o];
    uint64_t lo = (r->has_last && r->last_tick + 1 > t0) ? r->last_tick + 1 : t0;
    if (ed->level != level) {
        mismatch(h, "level", o, ed->level, level);
    }
    if (r->has_last && ed->tick <= r->last_tick) {
        mismatch(h, "tick not after previous edge of output", o, (double)ed->tick, (double)r->last_tick);
    }
    if (ed->tick < t0) {
        mismatch(h, "tick before step start", o, (double)ed->tick, (double)t0);
    }
    if (transition) {
        if (ed->tick != lo) {
            mismatch(h, "transition tick", o, (double)ed->tick, (double)lo);
        }
    } else if (r->f.jitter_ticks == 0) {
        double err = (double)(int64_t)(ed->tick - t0) - exact;
        double a = fabs(err);
        if (ed->tick == lo && a > tol) {
            h->clamped++; /* moved to previous + 1 by the documented rule */
            g_clamped++;
        } else {
            if (a > tol) {
                mismatch(h, "tick error vs exact crossing (ticks from step start)", o,
                         (double)(int64_t)(ed->tick - t0), exact);
            }
            g_err.n++;
            g_err.sum += err;
            g_err.sum_abs += a;
            if (a > g_err.max_abs) {
                g_err.max_abs = a;
            }
            if (a - h->dt / 2097152.0 > g_err.max_round) {
                g_err.max_round = a - h->dt / 2097152.0;
            }
            if (a > h->max_err) {
                h->max_err = a;
            }
            int bin = (int)(a * 10.0);
            g_err.hist[bin > 5 ? 5 : bin]++;
        }
    } else {
        double j = r->f.jitter_ticks;
        double rel = (double)(int64_t)(ed->tick - t0);
        if (rel > exact + j + tol || (rel < exact - j - tol && ed->tick != lo)) {
            mismatch(h, "jittered tick outside +/-J", o, rel - exact, j);
        }
        if (ed->tick != lo) {
            int64_t off = (int64_t)floor(rel - exact + 0.5);
            h->jit.n++;
            h->jit.sum += (double)off;
            h->jit.min = off < h->jit.min ? off : h->jit.min;
            h->jit.max = off > h->jit.max ? off : h->jit.max;
        }
    }
    r->last_tick = ed->tick;
    r->has_last = true;
    r->edges++;
    h->edges_checked++;
}

/* One step through engine and reference; returns the engine's result. */
static int h_step(struct harness *h, const int64_t *angle, uint64_t tick, size_t cap)
{
    uint64_t t0 = h->tick;
    double dt = (double)(tick - t0);
    h->dt = dt;
    int n = tooth_step(&h->e, angle, tick, h->buf, cap);
    h->last_n = n;
    h->steps++;
    if (n < 0) {
        mismatch(h, "tooth_step error", 0, n, 0);
        return n;
    }
    for (int i = 1; i < n; i++) {
        const struct tooth_edge *p = &h->buf[i - 1], *q = &h->buf[i];
        if (q->tick < p->tick || (q->tick == p->tick && q->output <= p->output)) {
            mismatch(h, "edges not in time order", q->output, (double)q->tick, (double)p->tick);
        }
    }
    for (uint32_t o = 0; o < TOOTH_MAX_OUTPUTS; o++) {
        struct ref_out *r = &h->r[o];
        int idx = next_of(h, n, 0, o);
        if (!r->active) {
            if (idx < n) {
                mismatch(h, "edge on inactive output", o, 0, 0);
            }
            continue;
        }
        int64_t a0 = h->angle[o / 2], a1 = angle[o / 2];
        int target = ref_target(r, a0);
        if (target != r->level) {
            if (idx >= n) {
                mismatch(h, "missing transition edge", o, target, r->level);
            } else {
                check_edge(h, o, &h->buf[idx], target, true, 0.0, t0, 0.0);
                idx = next_of(h, n, idx + 1, o);
            }
            r->level = target;
        }
        if (r->f.drive == TOOTH_DRIVE_NORMAL) {
            int64_t k0 = ref_k(r, a0), k1 = ref_k(r, a1);
            int64_t two_n = 2 * (int64_t)ref_teeth(r);
            double den = (double)(two_n * (a1 - a0));
            double tol = tick_tol(dt);
            int64_t dir = k1 > k0 ? 1 : -1;
            for (int64_t j = (dir > 0 ? k0 + 1 : k0); j != (dir > 0 ? k1 + 1 : k1); j += dir) {
                /* boundary j = start of half-tooth j; arriving in j forwards or j-1 backwards */
                int lv = ref_level_k(r, dir > 0 ? j : j - 1);
                if (lv == r->level) {
                    continue; /* missing tooth */
                }
                double num = (double)(j * ((int64_t)1 << 32) + r->phase - two_n * a0);
                double exact = num / den * dt;
                if (idx >= n) {
                    mismatch(h, "missing edge", o, exact, (double)j);
                } else {
                    check_edge(h, o, &h->buf[idx], lv, false, exact, t0, tol);
                    idx = next_of(h, n, idx + 1, o);
                }
                r->level = lv;
                r->net += dir;
            }
        }
        if (idx < n) {
            mismatch(h, "extra edge", o, (double)h->buf[idx].tick, 0);
        }
        if (tooth_level(&h->e, o) != r->level) {
            mismatch(h, "level after step", o, tooth_level(&h->e, o), r->level);
        }
        if (tooth_is_open(&h->e, o) != (r->f.drive == TOOTH_DRIVE_OPEN) ||
            ((tooth_open_mask(&h->e) >> o) & 1u) != (r->f.drive == TOOTH_DRIVE_OPEN)) {
            mismatch(h, "open flag", o, tooth_is_open(&h->e, o), 0);
        }
        if (tooth_edge_count(&h->e, o) != r->edges || tooth_net_count(&h->e, o) != r->net) {
            mismatch(h, "edge counters", o, (double)tooth_edge_count(&h->e, o), (double)r->edges);
        }
        if (!r->ever_faulted && r->net != ref_k(r, a1) - r->k_init) {
            mismatch(h, "net count vs half-teeth turned", o, (double)r->net,
                     (double)(ref_k(r, a1) - r->k_init));
        }
    }
    for (uint32_t a = 0; a < h->axles; a++) {
        h->angle[a] = angle[a];
    }
    h->tick = tick;
    return n;
}

/* ---------------------------------------------------------------- trajectories */

static const double WHEEL_R[4] = {0.43, 0.43, 0.425, 0.43}; /* axle 2: worn wheel */
static const int64_t ANGLE0[4] = {0, -5000000001LL, 1000000012345LL, ((int64_t)1 << 40) + 777};
#define TICK0 1000000000000ULL /* 3.3 h into a run: exercises the upper tick bits */

/* Car distance (m) at time t of a stop from v0 at deceleration a, then standstill. */
static double stop_distance(double v0, double a, double t)
{
    double ts = v0 / a;
    if (t > ts) {
        t = ts;
    }
    return v0 * t - 0.5 * a * t * t;
}

/* Full stop then a hold at standstill; with `lock`, axle 0 locks at 40 % of the stop for 20 %
 * of it and axle 2 at 60 % for 10 %, each re-spinning to rolling speed in one step. */
static void run_stop(double v0_kmh, uint32_t dt_ticks, uint32_t teeth, bool channel_b, bool lock)
{
    /* The engine only sees per-step angle advances: a deceleration that scales with the step
     * keeps the number of steps per run (and the test time) bounded while every speed from v0
     * to 0 is still passed at every step size: 1.5 m/s^2 (a service brake) at 1 ms. */
    double h_s = dt_ticks / TIMER_HZ;
    double a = 1.5 * (1e-3 / h_s) * TEST_SCALE;
    double v0 = v0_kmh / 3.6;
    double ts = v0 / a;
    const double hold = 0.25 / TEST_SCALE; /* s at standstill after the stop */
    uint64_t steps = (uint64_t)((ts + hold) / h_s) + 1;
    uint32_t teeth4[4] = {teeth, teeth, teeth, teeth};
    struct harness *h = &g_h;
    h_init(h, 4, teeth4, channel_b, ANGLE0, TICK0);
    double max_rev_step = v0 / (2 * PI * 0.425) * h_s;
    size_t cap = tooth_edges_bound(teeth, 8, (uint64_t)(max_rev_step * 4294967296.0) + 1);
    double lock_on[4] = {0.4 * ts, -1, 0.6 * ts, -1}, lock_len[4] = {0.2 * ts, 0, 0.1 * ts, 0};
    uint64_t errors = 0, hold_edges = 0;
    for (uint64_t i = 1; i <= steps; i++) {
        double t = (double)i * h_s;
        int64_t ang[4];
        for (int ax = 0; ax < 4; ax++) {
            double s = stop_distance(v0, a, t);
            if (lock && lock_on[ax] >= 0 && t > lock_on[ax]) {
                /* skid: the wheel stays put while the car slides on */
                double t_end = lock_on[ax] + lock_len[ax];
                s -= stop_distance(v0, a, t < t_end ? t : t_end) - stop_distance(v0, a, lock_on[ax]);
            }
            ang[ax] = ANGLE0[ax] + (int64_t)floor(s / (2 * PI * WHEEL_R[ax]) * 4294967296.0 + 0.5);
        }
        int n = h_step(h, ang, TICK0 + i * dt_ticks, cap);
        if (n < 0) {
            errors++;
        } else if (t > ts + h_s) {
            hold_edges += (uint64_t)n;
        }
    }
    printf("stop %3.0f km/h step %4.0f us N %3u %s%s: %7llu steps, %8llu edges, max |err| %.4f\n",
           v0_kmh, h_s * 1e6, (unsigned)teeth, channel_b ? "A+B" : "A  ",
           lock ? " lock+spin-up" : "             ", (unsigned long long)h->steps,
           (unsigned long long)h->edges_checked, h->max_err);
    g_stops_edges += h->edges_checked;
    g_stops_max = h->max_err > g_stops_max ? h->max_err : g_stops_max;
    /* exact: counts, levels and ticks of every edge match the reference */
    CHECK(h->mismatches == 0 && errors == 0);
    /* at standstill every output holds its level: no edge in the hold (0.25 s natively) */
    CHECK(hold_edges == 0);
    /* physical rates never put two edges of one output within a tick: the +1 rule is idle */
    CHECK(h->clamped == 0);
}

/* ---------------------------------------------------------------- specific tests */

static void test_exact_boundaries(void)
{
    /* N = 128: a half-tooth is exactly 2^24 angle units, so samples can sit on boundaries */
    struct harness *h = &g_h;
    const uint32_t teeth[1] = {128};
    const int64_t a0[1] = {0};
    const int64_t half = (int64_t)1 << 24;
    h_init(h, 1, teeth, true, a0, 1000);
    CHECK(tooth_level(&h->e, 0) == 1); /* angle 0 is the start of half-tooth 0 (high) */
    CHECK(tooth_level(&h->e, 1) == 0); /* B lags: still in its last (low) half-tooth */
    int64_t ang[1] = {half};
    /* 0 -> half: B's boundary half-way (tick 1500), then A lands exactly on its boundary 1:
     * A's edge is at the step end, the exact crossing */
    CHECK(h_step(h, ang, 2000, EDGE_BUF) == 2);
    CHECK(h->buf[0].output == 1 && h->buf[0].tick == 1500);
    CHECK(h->buf[1].output == 0 && h->buf[1].tick == 2000 && h->buf[1].level == 0);
    /* holding on the boundary counts nothing more, at any step length */
    CHECK(h_step(h, ang, 3000, EDGE_BUF) == 0);
    CHECK(h_step(h, ang, 900000, EDGE_BUF) == 0);
    /* leaving it forwards does not count boundary 1 again: A only crosses boundary 2, which
     * it lands on at the step end; B's boundary lies half-way */
    ang[0] = 2 * half;
    CHECK(h_step(h, ang, 901000, EDGE_BUF) == 2);
    CHECK(h->buf[0].output == 1 && h->buf[0].tick == 900500);
    CHECK(h->buf[1].output == 0 && h->buf[1].tick == 901000 && h->buf[1].level == 1);
    /* reversing exactly at a boundary: A crosses boundary 2 again at the step start, moved one
     * tick after its arrival edge by the strictly-increasing rule (a one-tick pulse) */
    ang[0] = half;
    CHECK(h_step(h, ang, 902000, EDGE_BUF) == 2);
    CHECK(h->buf[0].output == 0 && h->buf[0].tick == 901001 && h->buf[0].level == 0);
    CHECK(h->buf[1].output == 1 && h->buf[1].tick == 901500);
    CHECK(h->clamped == 1);
    /* a fault set right after an edge at the step end: its transition goes one tick later
     * (the step start holds the previous edge already) */
    ang[0] = 2 * half; /* A lands on boundary 2 at tick 903000 */
    CHECK(h_step(h, ang, 903000, EDGE_BUF) == 2 && h->buf[1].output == 0 && h->buf[1].tick == 903000);
    struct tooth_fault f = {0};
    f.drive = TOOTH_DRIVE_STUCK_LOW;
    CHECK(h_fault(h, 0, &f) == 0);
    CHECK(h_step(h, ang, 904000, EDGE_BUF) == 1 && h->buf[0].tick == 903001 && h->buf[0].level == 0);
    CHECK(h->mismatches == 0);
}

static uint32_t lcg(uint32_t *s)
{
    *s = *s * 1664525u + 1013904223u;
    return *s >> 8;
}

/* Random forward and backward motion (rolling back, oscillation about a rest point, reversals
 * inside a step's neighbourhood), random step lengths 10 us..1 ms, random tooth counts. */
static void test_random_motion(void)
{
    struct harness *h = &g_h;
    uint32_t seed = 12345u;
    for (int run = 0; run < 12; run++) {
        uint32_t teeth[4];
        for (int a = 0; a < 4; a++) {
            teeth[a] = run < 4 ? (run % 2 ? 120u : 80u) : 1u + lcg(&seed) % 1000u;
        }
        h_init(h, 4, teeth, run % 3 != 2, ANGLE0, TICK0);
        int64_t ang[4];
        double rate[4] = {0, 0, 0, 0}; /* rev/s */
        memcpy(ang, ANGLE0, sizeof ang);
        uint64_t tick = TICK0;
        for (int i = 0; i < 20000 / TEST_SCALE; i++) {
            uint32_t dt = STEP / 10u + lcg(&seed) % (10u * STEP - STEP / 10u + 1u);
            for (int a = 0; a < 4; a++) {
                uint32_t r = lcg(&seed) % 100u;
                if (r < 3) {
                    rate[a] = 0; /* sudden lock */
                } else if (r < 6) {
                    rate[a] = ((double)(lcg(&seed) % 8200u) - 4100.0) / 100.0; /* jump, +/-41 rev/s */
                } else {
                    rate[a] += ((double)(lcg(&seed) % 2001u) - 1000.0) / 1000.0;
                }
                if (rate[a] > 41.0 || rate[a] < -41.0) {
                    rate[a] *= 0.5;
                }
                ang[a] += (int64_t)(rate[a] * (dt / TIMER_HZ) * 4294967296.0);
            }
            tick += dt;
            h_step(h, ang, tick, EDGE_BUF);
        }
    }
    /* every edge of 240000 random steps (including backwards) matches the reference */
    CHECK(h->mismatches == 0);
}

/* Channel A for every axle count: tooth_step's scan and its kept angles go by the count, and a
 * step whose outputs are all healthy takes the near way unrolled over the axles. 1 to 4 axles
 * of N = 128, where a half-tooth is exactly 2^24 angle units: from angles on boundaries, each
 * axle in turn and then all at once step forwards exactly a half-tooth (the boundary crossed
 * is 2^32 scaled units from the start, a whole half-tooth, and reached at the step end), and
 * back (crossed at the step start, one tick after the arrival edge), and the last axle with a
 * fault set between steps (the general way, then the faulted near way); then random motion. Every
 * edge against the reference. */
static void test_axle_counts(void)
{
    struct harness *h = &g_h;
    const uint32_t teeth[4] = {128, 128, 128, 128};
    const int64_t half = (int64_t)1 << 24;
    uint32_t seed = 777u;
    uint32_t wrong = 0u, edges = 0u;
    for (uint32_t axles = 1u; axles <= 4u; axles++) {
        int64_t ang[4] = {0, 8 * half, -4 * half, 1000 * half};
        h_init(h, axles, teeth, false, ang, 1000u);
        uint64_t tick = 1000u;
        for (uint32_t dir = 0u; dir < 2u; dir++) {
            for (uint32_t a = 0u; a <= axles; a++) { /* a == axles: all of them */
                for (uint32_t i = 0u; i < axles; i++) {
                    ang[i] += (a == axles || a == i) ? (dir == 0u ? half : -half) : 0;
                }
                tick += 1000u;
                const int n = h_step(h, ang, tick, EDGE_BUF);
                wrong += n != (int)(a == axles ? axles : 1u);
                for (int j = 0; j < n; j++) { /* forwards at the end, back at the start */
                    const uint64_t t = h->buf[j].tick;
                    wrong += dir == 0u ? t != tick : t < tick - 1000u || t > tick - 999u;
                }
                edges += n > 0 ? (uint32_t)n : 0u;
            }
        }
        struct tooth_fault f = {0};
        f.jitter_ticks = 3u;
        CHECK(h_fault(h, 2u * (axles - 1u), &f) == 0);
        double rate[4] = {0, 0, 0, 0}; /* rev/s */
        for (int i = 0; i < 4000 / TEST_SCALE; i++) {
            const uint32_t dt = STEP / 10u + lcg(&seed) % (STEP - STEP / 10u + 1u);
            for (uint32_t a = 0u; a < axles; a++) {
                rate[a] += ((double)(lcg(&seed) % 2001u) - 1000.0) / 200.0;
                if (rate[a] > 41.0 || rate[a] < -41.0) {
                    rate[a] *= 0.5;
                }
                ang[a] += (int64_t)(rate[a] * (dt / TIMER_HZ) * 4294967296.0);
            }
            tick += dt;
            const int n = h_step(h, ang, tick, EDGE_BUF);
            edges += n > 0 ? (uint32_t)n : 0u;
        }
        wrong += (uint32_t)h->mismatches; /* h_init() clears them */
    }
    printf("axle counts 1-4, channel A: %u edges, %u wrong\n", (unsigned)edges, (unsigned)wrong);
    CHECK(wrong == 0u && edges > 1000u / TEST_SCALE);
}

/* The near way's order, channel A: four healthy axles each crossing one boundary in a step,
 * at crossing offsets chosen from four values for every axle (4^4 assignments: every
 * permutation of four distinct ticks and every pattern of ties). The step's edges must be one
 * per output, sorted by tick, the lower output first on a tie, with each axle's tick set by
 * its value alone (equal values, equal ticks; a larger value, a later tick). */
static void test_near_order(void)
{
    const struct tooth_config cfg = {4, {100, 100, 100, 100}, false};
    const int64_t half = TOOTH_ONE_REV / 200; /* floor: a boundary is just above it */
    const uint32_t dt = 8400u, move = 1000000u; /* within reach: r is about 2.1e7 */
    uint32_t steps = 0, ties = 0, bad = 0;
    for (uint32_t code = 0; code < 256u; code++) {
        uint32_t c[4];
        int64_t a0[4], a1[4];
        for (uint32_t a = 0; a < 4u; a++) {
            c[a] = 1u + ((code >> (2u * a)) & 3u);
            a0[a] = (int64_t)(ANGLE0[a] & ~(TOOTH_ONE_REV - 1)) + half - 1000 * (int64_t)c[a];
            a1[a] = a0[a] + move;
        }
        struct tooth_engine e;
        struct tooth_edge ed[8];
        CHECK(tooth_init(&e, &cfg, a0, TICK0) == 0);
        const int n = tooth_step(&e, a1, TICK0 + dt, ed, 8u);
        steps++;
        if (n != 4) {
            bad++;
            continue;
        }
        uint64_t tick_of[5] = {0};
        uint32_t seen = 0u;
        for (int i = 0; i < n; i++) {
            const uint32_t o = ed[i].output, a = o >> 1;
            seen |= 1u << o;
            if (i > 0 && (ed[i].tick < ed[i - 1].tick ||
                          (ed[i].tick == ed[i - 1].tick && o <= ed[i - 1].output))) {
                bad++;
            }
            if (tick_of[c[a]] != 0u && tick_of[c[a]] != ed[i].tick) {
                bad++;
            }
            tick_of[c[a]] = ed[i].tick;
            ties += i > 0 && ed[i].tick == ed[i - 1].tick;
        }
        for (uint32_t v = 1u; v < 4u; v++) {
            if (tick_of[v] != 0u && tick_of[v + 1u] != 0u && tick_of[v] >= tick_of[v + 1u]) {
                bad++;
            }
        }
        bad += seen != 0x55u;
    }
    printf("near order: %u steps of four edges, %u ties, %u wrong\n", (unsigned)steps,
           (unsigned)ties, (unsigned)bad);
    CHECK(steps == 256u && ties > 0u && bad == 0u);
}

/* The near way's reach at its limit (firmware/signal/tooth.c, set_plain()): from the angle a window
 * was made for, a step that ends at most 2r - 2 above the window's start crosses one boundary
 * at most and may take the near way; one ending 2r - 1 or more above it may cross two and must
 * not. Starting just below a boundary (the window's start then r - 1 below the angle) and
 * stepping to each angle from 2r - 5 to 2r + 3 above the window's start, and to r - 3 .. r + 3
 * below it, every edge is checked against the reference; some of the steps cross two
 * boundaries, which the near way cannot emit. Tooth counts 3 .. 1000, both channels. */
static void test_reach_limit(void)
{
    struct harness *h = &g_h;
    static const uint32_t teeth[6] = {3, 7, 80, 100, 997, 1000};
    uint64_t two_crossings = 0, trials = 0, init_failed = 0;
    for (int t = 0; t < 6; t++) {
        const int64_t two_n = 2 * (int64_t)teeth[t];
        for (uint32_t o = 0; o < 2; o++) {
            for (int64_t k = two_n - 3; k < two_n + 2; k++) {
                /* b: the first angle of half-tooth k + 1 of output o */
                const int64_t scaled = (k + 1) * ((int64_t)1 << 32) + (o ? ((int64_t)1 << 31) : 0);
                const int64_t b = (scaled + two_n - 1) / two_n;
                for (int64_t j = 1; j <= 3; j++) {
                    for (int64_t d = -3; d <= 3; d++) {
                        for (int dir = 0; dir < 2; dir++) {
                            int64_t a0 = b - j;
                            init_failed += h_init(h, 1, &teeth[t], true, &a0, 0) != 0;
                            const struct tooth_output *out = &h->e.out[o];
                            const int64_t r = out->r;
                            const int64_t lo = (int64_t)out->win_lo;
                            int64_t a1 = dir ? lo - r + d : lo + 2 * r - 1 + d;
                            int64_t k0 = ref_k(&h->r[o], a0), k1 = ref_k(&h->r[o], a1);
                            two_crossings += (k1 - k0 >= 2 || k0 - k1 >= 2);
                            trials++;
                            h_step(h, &a1, 8400, EDGE_BUF);
                            if (h->mismatches != 0) {
                                printf("  reach limit: N %u output %u a0 %lld a1 %lld (r %lld, "
                                       "window start %lld)\n", (unsigned)teeth[t], (unsigned)o,
                                       (long long)a0, (long long)a1, (long long)r, (long long)lo);
                                CHECK(h->mismatches == 0);
                                return;
                            }
                        }
                    }
                }
            }
        }
    }
    printf("reach limit: %llu steps, %llu crossing two boundaries, all edges as the reference\n",
           (unsigned long long)trials, (unsigned long long)two_crossings);
    CHECK(init_failed == 0);
    CHECK(two_crossings > 0);
    CHECK(h->mismatches == 0);
}

/* The ways through a step (near, direct, merged: see firmware/signal/tooth.c) give the same edges
 * and output states. Two engines take the same random motion: one with room for every edge,
 * which takes the near way whenever every output leaving its window ends within its reach,
 * the other with exactly the room each step needs (tooth_step_need()), below 8 never the near
 * way. Tooth counts 1 (no reach: never near), 2 and 3 (the smallest reaches) up to 1000,
 * steps of 10 us to 1 ms, sudden jumps; both engines are checked against the reference too.
 * Faults (missing teeth, jitter, open, stuck, a wrong tooth count with a missing tooth) are
 * set on both and cleared at random mid-run, so a faulted output crosses its one boundary on
 * the near way of the first engine and on the direct way of the second, jitter drawn alike. */
static void test_ways_agree(void)
{
    struct harness *h = &g_h, *h2 = &g_h2;
    static const uint32_t teeth[4][4] = {{1, 2, 3, 120}, {2, 3, 1000, 80}, {3, 1, 120, 2},
                                         {1000, 80, 2, 1}};
    uint32_t seed = 4242u;
    bool same = true;
    int few_edges = 0, faulted_few = 0;
    for (int run = 0; run < 8; run++) {
        h_init(h, 4, teeth[run % 4], run >= 4, ANGLE0, TICK0);
        h_init(h2, 4, teeth[run % 4], run >= 4, ANGLE0, TICK0);
        int64_t ang[4];
        double rate[4] = {0, 0, 0, 0}; /* rev/s */
        memcpy(ang, ANGLE0, sizeof ang);
        uint64_t tick = TICK0;
        for (int i = 0; i < 20000 / TEST_SCALE; i++) {
            if (i % 250 == 125) { /* a fault on an active output, or that output cleared */
                const uint32_t o = run >= 4 ? lcg(&seed) % 8u : 2u * (lcg(&seed) % 4u);
                struct tooth_fault f = {0};
                switch (lcg(&seed) % 7u) {
                case 0: f.missing_count = 1; break;
                case 1: f.jitter_ticks = 1u + lcg(&seed) % 40u; f.jitter_seed = lcg(&seed); break;
                case 2: f.drive = TOOTH_DRIVE_OPEN; break;
                case 3: f.drive = TOOTH_DRIVE_STUCK_HIGH; break;
                case 4: f.teeth = 97; f.missing_first = 5; f.missing_count = 2; break;
                case 5: f.missing_count = 1; f.jitter_ticks = 7; f.jitter_seed = 99; break;
                default: break; /* clear */
                }
                same = same && h_fault(h, o, &f) == 0 && h_fault(h2, o, &f) == 0;
            }
            /* 10 to 100 us, a quarter of the steps up to 1 ms */
            const uint32_t longest = lcg(&seed) % 4u == 0u ? 10u * STEP : STEP;
            const uint32_t dt = STEP / 10u + lcg(&seed) % (longest - STEP / 10u + 1u);
            for (int a = 0; a < 4; a++) {
                uint32_t r = lcg(&seed) % 100u;
                if (r < 2) { /* jump, +/-41 rev/s */
                    rate[a] = ((double)(lcg(&seed) % 8200u) - 4100.0) / 100.0;
                } else {
                    rate[a] += ((double)(lcg(&seed) % 2001u) - 1000.0) / 500.0;
                }
                if (rate[a] > 41.0 || rate[a] < -41.0) {
                    rate[a] *= 0.5;
                }
                ang[a] += (int64_t)(rate[a] * (dt / TIMER_HZ) * 4294967296.0);
            }
            tick += dt;
            int need = tooth_step_need(&h2->e, ang);
            int n = h_step(h, ang, tick, EDGE_BUF);
            int n2 = h_step(h2, ang, tick, need > 0 ? (size_t)need : 0u);
            same = same && n == n2 &&
                   memcmp(h->buf, h2->buf, (size_t)(n > 0 ? n : 0) * sizeof h->buf[0]) == 0;
            few_edges += need > 0 && need < 8;
            for (int j = 0; j < n && n < 8; j++) {
                faulted_few += tooth_faulted(&h->e, h->buf[j].output);
            }
        }
        for (uint32_t o = 0; o < TOOTH_MAX_OUTPUTS; o++) {
            same = same && tooth_level(&h->e, o) == tooth_level(&h2->e, o) &&
                   tooth_edge_count(&h->e, o) == tooth_edge_count(&h2->e, o) &&
                   tooth_net_count(&h->e, o) == tooth_net_count(&h2->e, o);
        }
    }
    /* exact both (every edge against the reference), and the same edges, tick for tick */
    CHECK(h->mismatches == 0 && h2->mismatches == 0);
    CHECK(same);
    /* and the steps with 1 to 7 edges, which the second engine never takes the near way,
     * were many */
    CHECK(few_edges > 1000 / TEST_SCALE);
    /* and of them many edges of faulted outputs, in steps with room for the near way */
    printf("ways agree: %d steps with 1 to 7 edges, %d edges of faulted outputs in such steps\n",
           few_edges, faulted_few);
    CHECK(faulted_few > 1000 / TEST_SCALE);
}

/* A step in which a faulted output leaves its window while healthy ones cross boundaries takes
 * the direct way with its faults in force (firmware/signal/tooth.c, run_direct()) and the
 * merged way when one is being applied. Either way its edges must be those of each axle alone,
 * in one order: by tick, the lower output on a tie. A 4-axle engine (checked against the
 * reference) runs beside four 1-axle engines with the same motion and faults; the latter's
 * edges, renumbered and sorted here by (tick, output), must equal the former's exactly, with
 * the same levels and counters. Axles 0 and 1 turn together with the same tooth count, so
 * their edges fall on the same ticks: ties between a faulted and a healthy output, the faulted
 * one the lower or the higher output. Faults (missing teeth, small jitter, open, stuck, wrong
 * tooth count with a missing tooth) move at random over outputs 0..3, set and cleared mid-run. */
static struct tooth_engine g_axle[TOOTH_MAX_AXLES];
static struct tooth_edge g_axle_buf[EDGE_BUF], g_axle_all[EDGE_BUF];

static void test_fault_order(void)
{
    struct harness *h = &g_h;
    static const uint32_t teeth[4] = {100, 100, 80, 120};
    uint32_t seed = 777u;
    bool same = true;
    uint64_t mixed = 0, faulted_first = 0, healthy_first = 0, ties_fh = 0, ties_hf = 0;
    uint64_t mismatches = 0; /* of both runs against the reference */
    for (int run = 0; run < 2; run++) {
        const bool both = run == 1;
        int64_t ang[4] = {ANGLE0[0], ANGLE0[0], ANGLE0[2], ANGLE0[3]};
        h_init(h, 4, teeth, both, ang, TICK0);
        for (uint32_t a = 0; a < 4; a++) {
            struct tooth_config c = {.axles = 1, .teeth = {teeth[a]}, .channel_b = both};
            CHECK(tooth_init(&g_axle[a], &c, &ang[a], TICK0) == 0);
        }
        double rate[4] = {20.0, 20.0, -15.0, 30.0}; /* rev/s */
        uint64_t tick = TICK0;
        for (int i = 0; i < 40000 / TEST_SCALE; i++) {
            if (i % 200 == 0) { /* a new fault on one of outputs 0..3, or all cleared */
                uint32_t o = lcg(&seed) % 4u;
                if (!both) {
                    o &= ~1u;
                }
                struct tooth_fault f = {0};
                switch (lcg(&seed) % 6u) {
                case 0: f.missing_first = 3; f.missing_count = 2; break;
                case 1: f.jitter_ticks = 3; f.jitter_seed = lcg(&seed); break;
                case 2: f.drive = TOOTH_DRIVE_OPEN; break;
                case 3: f.drive = TOOTH_DRIVE_STUCK_HIGH; break;
                case 4: f.teeth = 97; f.missing_first = 1; f.missing_count = 1; break;
                default: break; /* clear */
                }
                for (uint32_t q = 0; q < 4; q++) { /* one faulted output at a time */
                    const struct tooth_fault none = {0};
                    const struct tooth_fault *g = q == o ? &f : &none;
                    if (both || (q & 1u) == 0u) {
                        same = same && h_fault(h, q, g) == 0 &&
                               tooth_set_fault(&g_axle[q >> 1], q & 1u, g) == 0;
                    }
                }
            }
            const uint32_t dt = STEP / 2u + lcg(&seed) % (2u * STEP);
            for (int a = 0; a < 4; a++) {
                if (a != 1) {
                    rate[a] += ((double)(lcg(&seed) % 2001u) - 1000.0) / 200.0;
                    rate[a] = rate[a] > 40.0 ? 40.0 : rate[a] < -40.0 ? -40.0 : rate[a];
                    ang[a] += (int64_t)(rate[a] * (dt / TIMER_HZ) * 4294967296.0);
                }
            }
            ang[1] = ang[0];
            tick += dt;
            const int n = h_step(h, ang, tick, EDGE_BUF);
            /* each axle alone, renumbered, sorted by (tick, output) by insertion */
            int m = 0;
            for (uint32_t a = 0; a < 4; a++) {
                int k = tooth_step(&g_axle[a], &ang[a], tick, g_axle_buf, EDGE_BUF);
                same = same && k >= 0;
                for (int j = 0; j < k; j++) {
                    struct tooth_edge ed = g_axle_buf[j];
                    ed.output = (uint8_t)(2u * a + ed.output);
                    int p = m++;
                    for (; p > 0 && (g_axle_all[p - 1].tick > ed.tick ||
                                     (g_axle_all[p - 1].tick == ed.tick &&
                                      g_axle_all[p - 1].output > ed.output));
                         p--) {
                        g_axle_all[p] = g_axle_all[p - 1];
                    }
                    g_axle_all[p] = ed;
                }
            }
            same = same && n == m;
            for (int j = 0; same && j < n; j++) {
                same = h->buf[j].tick == g_axle_all[j].tick &&
                       h->buf[j].output == g_axle_all[j].output &&
                       h->buf[j].level == g_axle_all[j].level;
            }
            for (uint32_t o = 0; o < TOOTH_MAX_OUTPUTS; o++) {
                const struct tooth_engine *s1 = &g_axle[o >> 1];
                same = same && tooth_level(&h->e, o) == tooth_level(s1, o & 1u) &&
                       tooth_is_open(&h->e, o) == tooth_is_open(s1, o & 1u) &&
                       tooth_edge_count(&h->e, o) == tooth_edge_count(s1, o & 1u) &&
                       tooth_net_count(&h->e, o) == tooth_net_count(s1, o & 1u);
            }
            /* steps where the order between faulted and healthy edges matters */
            int first_f = -1, first_h = -1, last_f = -1, last_h = -1;
            for (int j = 0; j < n; j++) {
                const bool fo = tooth_faulted(&h->e, h->buf[j].output);
                int *first = fo ? &first_f : &first_h, *last = fo ? &last_f : &last_h;
                *first = *first < 0 ? j : *first;
                *last = j;
                if (j > 0 && h->buf[j - 1].tick == h->buf[j].tick) {
                    const bool fp = tooth_faulted(&h->e, h->buf[j - 1].output);
                    ties_fh += fp && !fo;
                    ties_hf += !fp && fo;
                }
            }
            if (first_f >= 0 && first_h >= 0) {
                mixed++;
                faulted_first += first_f < first_h && last_f > first_h;
                healthy_first += first_h < first_f && last_h > first_f;
            }
        }
        mismatches += h->mismatches;
    }
    printf("fault order: %llu steps with faulted and healthy edges (interleaved: %llu faulted "
           "first, %llu healthy first; ties %llu faulted-healthy, %llu healthy-faulted)\n",
           (unsigned long long)mixed, (unsigned long long)faulted_first,
           (unsigned long long)healthy_first, (unsigned long long)ties_fh,
           (unsigned long long)ties_hf);
    CHECK(mismatches == 0);
    CHECK(same);
    CHECK(mixed > 1000 / TEST_SCALE);
    CHECK(faulted_first > 0 && healthy_first > 0 && ties_fh > 0 && ties_hf > 0);
}

/* Constant-speed drive of one axle for `steps` steps of 100 us. */
static void drive(struct harness *h, double rev_s, int steps)
{
    int64_t ang[TOOTH_MAX_AXLES];
    for (int i = 0; i < steps; i++) {
        for (uint32_t a = 0; a < h->axles; a++) {
            ang[a] = h->angle[a] + (int64_t)(rev_s * 1e-4 * 4294967296.0);
        }
        h_step(h, ang, h->tick + STEP, EDGE_BUF);
    }
}

static void test_channel_b_direction(void)
{
    struct harness *h = &g_h;
    const uint32_t teeth[1] = {100};
    const int64_t a0[1] = {123456789};
    h_init(h, 1, teeth, true, a0, TICK0);
    int fwd_ok = 0, fwd_n = 0, back_ok = 0, back_n = 0;
    for (int dir = 0; dir < 2; dir++) {
        for (int i = 0; i < 2000; i++) {
            int64_t ang[1] = {h->angle[0] + (dir ? -1 : 1) * (int64_t)(10.0 * 1e-4 * 4294967296.0)};
            int n = h_step(h, ang, h->tick + STEP, EDGE_BUF);
            /* B's level when A rises tells the direction: low forwards, high backwards. B's own
             * edges are a quarter tooth away, so the level before/after A's edge is the same. */
            uint8_t b = tooth_level(&h->e, 1);
            for (int k = n - 1; k >= 0; k--) {
                if (h->buf[k].output == 1) {
                    b = (uint8_t)!h->buf[k].level; /* B's level before that later B edge */
                } else if (h->buf[k].level == 1) {
                    if (dir == 0) {
                        fwd_n++;
                        fwd_ok += b == 0;
                    } else {
                        back_n++;
                        back_ok += b == 1;
                    }
                }
            }
        }
    }
    /* quadrature: each of the 200 A rising edges (2 revolutions of 100 teeth) per direction
     * sees the B level of that direction */
    CHECK(fwd_n == 200 && fwd_ok == fwd_n);
    CHECK(back_n == 200 && back_ok == back_n);
    CHECK(h->mismatches == 0);
}

static void test_channel_b_off(void)
{
    struct harness *h = &g_h;
    const uint32_t teeth[2] = {80, 80};
    h_init(h, 2, teeth, false, ANGLE0, TICK0);
    drive(h, 30.0, 1000);
    struct tooth_fault f = {0};
    /* odd outputs are not driven: never an edge (checked per step), not settable */
    CHECK(!tooth_output_active(&h->e, 1) && tooth_output_active(&h->e, 2));
    CHECK(tooth_set_fault(&h->e, 1, &f) == TOOTH_ERR_ARG);
    CHECK(tooth_edge_count(&h->e, 1) == 0 && tooth_edge_count(&h->e, 0) > 0);
    CHECK(h->mismatches == 0);
}

/* tooth_faulted: each kind of fault on its own marks only its output, from the set on (before
 * a step applies it); missing_first alone, an all-zero fault and an output out of range do not. */
static void test_faulted(void)
{
    struct harness *h = &g_h;
    const uint32_t teeth[2] = {80, 120};
    h_init(h, 2, teeth, true, ANGLE0, TICK0);
    struct tooth_fault kinds[4] = {{0}, {0}, {0}, {0}};
    kinds[0].drive = TOOTH_DRIVE_STUCK_LOW;
    kinds[1].teeth = 60;
    kinds[2].missing_count = 2;
    kinds[3].jitter_ticks = 5;
    for (int k = 0; k < 4; k++) {
        CHECK(tooth_set_fault(&h->e, 3, &kinds[k]) == 0);
        CHECK(tooth_faulted(&h->e, 3));
        for (uint32_t o = 0; o < TOOTH_MAX_OUTPUTS; o++) {
            if (o != 3) CHECK(!tooth_faulted(&h->e, o));
        }
        struct tooth_fault none = {0};
        CHECK(tooth_set_fault(&h->e, 3, &none) == 0 && !tooth_faulted(&h->e, 3));
    }
    struct tooth_fault first_only = {0};
    first_only.missing_first = 7;
    CHECK(tooth_set_fault(&h->e, 0, &first_only) == 0 && !tooth_faulted(&h->e, 0));
    CHECK(!tooth_faulted(&h->e, TOOTH_MAX_OUTPUTS) && !tooth_faulted(NULL, 0));
}

static void fault_setup(struct harness *h)
{
    const uint32_t teeth[2] = {80, 120};
    h_init(h, 2, teeth, true, ANGLE0, TICK0);
    drive(h, 20.0, 100);
}

/* tooth_level_due / tooth_open_due of output o against what a step without motion (a copy
 * of the engine, the harness untouched) actually gives once it applies the change. */
static void check_due(struct harness *h, uint32_t o)
{
    struct tooth_engine copy = h->e;
    struct tooth_edge ed[TOOTH_MAX_OUTPUTS];
    CHECK(tooth_step(&copy, h->e.angle, h->e.tick + 1u, ed, TOOTH_MAX_OUTPUTS) >= 0);
    CHECK(tooth_level(&copy, o) == tooth_level_due(&h->e, o));
    CHECK(tooth_is_open(&copy, o) == tooth_open_due(&h->e, o));
}

/* Each drive override: transition edge at the step start, no edges while set, open flag; then
 * clearing gives one transition back to the angle's level and exact edges again. */
static void test_drive_faults(void)
{
    struct harness *h = &g_h;
    const enum tooth_drive modes[3] = {TOOTH_DRIVE_OPEN, TOOTH_DRIVE_STUCK_HIGH, TOOTH_DRIVE_STUCK_LOW};
    for (int m = 0; m < 3; m++) {
        for (uint32_t o = 0; o < 4; o++) {
            fault_setup(h);
            struct tooth_fault f = {0};
            f.drive = modes[m];
            uint8_t was = tooth_level(&h->e, o);
            CHECK(tooth_level_due(&h->e, o) == was && !tooth_open_due(&h->e, o));
            CHECK(h_fault(h, o, &f) == 0);
            /* set, not applied yet: tooth_level() still the old level, the _due ones what the
             * next step's transition gives (a priming at run start sets the pin to these) */
            CHECK(tooth_level(&h->e, o) == was);
            CHECK(tooth_level_due(&h->e, o) == (modes[m] == TOOTH_DRIVE_STUCK_HIGH ? 1 : 0));
            CHECK(tooth_open_due(&h->e, o) == (modes[m] == TOOTH_DRIVE_OPEN));
            check_due(h, o);
            uint64_t before = tooth_edge_count(&h->e, o);
            drive(h, 20.0, 500);
            /* at most the one transition edge while the fault holds, 0.05 s at 20 rev/s */
            CHECK(tooth_edge_count(&h->e, o) - before <= 1);
            CHECK(tooth_level(&h->e, o) == (modes[m] == TOOTH_DRIVE_STUCK_HIGH ? 1 : 0));
            CHECK(tooth_is_open(&h->e, o) == (modes[m] == TOOTH_DRIVE_OPEN));
            /* the other outputs are unaffected: their edge counts match the reference */
            f.drive = TOOTH_DRIVE_NORMAL;
            CHECK(h_fault(h, o, &f) == 0);
            CHECK(!tooth_open_due(&h->e, o));
            check_due(h, o);
            drive(h, 20.0, 500);
            CHECK(!tooth_is_open(&h->e, o));
            CHECK(h->mismatches == 0);
        }
    }
}

static void test_missing_teeth(void)
{
    struct harness *h = &g_h;
    /* a run inside the revolution and one wrapping over tooth 0 */
    const uint32_t first[2] = {10, 78}, count[2] = {3, 4};
    for (int c = 0; c < 2; c++) {
        const uint32_t teeth[1] = {80};
        const int64_t a0[1] = {0};
        h_init(h, 1, teeth, false, a0, TICK0);
        struct tooth_fault f = {0};
        f.missing_first = first[c];
        f.missing_count = count[c];
        CHECK(h_fault(h, 0, &f) == 0);
        int64_t ang[1] = {0};
        h_step(h, ang, h->tick + STEP, EDGE_BUF); /* applies the fault (maybe a transition) */
        uint64_t before = tooth_edge_count(&h->e, 0);
        /* exactly 10 revolutions in 1000 steps */
        for (int i = 1; i <= 1000; i++) {
            ang[0] = i == 1000 ? 10 * TOOTH_ONE_REV : (int64_t)i * (TOOTH_ONE_REV / 100);
            h_step(h, ang, h->tick + STEP, EDGE_BUF);
        }
        /* per revolution 2 edges per present tooth: the count missing teeth give no pulse */
        CHECK(tooth_edge_count(&h->e, 0) - before == 10u * 2u * (80u - count[c]));
        /* in the middle of a missing tooth's high half the output is low */
        int64_t target = ang[0] + (int64_t)((first[c] + 1) % 80) * (TOOTH_ONE_REV / 80) + TOOTH_ONE_REV / 320;
        while (ang[0] < target) {
            ang[0] = target - ang[0] > TOOTH_ONE_REV / 8 ? ang[0] + TOOTH_ONE_REV / 8 : target;
            h_step(h, ang, h->tick + STEP, EDGE_BUF);
        }
        CHECK(tooth_level(&h->e, 0) == 0);
        /* clearing: the tooth reappears at once (transition to high) */
        f.missing_count = 0;
        CHECK(h_fault(h, 0, &f) == 0);
        h_step(h, ang, h->tick + STEP, EDGE_BUF);
        CHECK(tooth_level(&h->e, 0) == 1 && h->last_n == 1);
        CHECK(h->mismatches == 0);
    }
    /* missing teeth on a B output at speed, against the reference, and cleared again */
    fault_setup(h);
    struct tooth_fault f = {0};
    f.missing_first = 100;
    f.missing_count = 30;
    CHECK(h_fault(h, 3, &f) == 0);
    drive(h, 35.0, 3000);
    f.missing_count = 0;
    CHECK(h_fault(h, 3, &f) == 0);
    drive(h, 35.0, 300);
    CHECK(h->mismatches == 0);
}

static void test_wrong_teeth(void)
{
    struct harness *h = &g_h;
    const uint32_t wrong[3] = {79, 81, 120};
    for (int c = 0; c < 3; c++) {
        fault_setup(h); /* axle 0 has N = 80 */
        struct tooth_fault f = {0};
        f.teeth = wrong[c];
        CHECK(h_fault(h, c == 2 ? 1 : 0, &f) == 0);
        uint64_t before = tooth_edge_count(&h->e, 0);
        const int64_t start = h->angle[0];
        drive(h, 25.0, 4000); /* 10 revolutions */
        /* every edge matches a wheel of N' teeth (reference), so 2N' edges per revolution;
         * tolerance 2: one partial half-tooth at each end, or one plus the transition edge */
        if (c < 2) {
            double revs = (double)(h->angle[0] - start) / 4294967296.0;
            CHECK_NEAR((double)(tooth_edge_count(&h->e, 0) - before), revs * 2 * wrong[c], 2.0);
        }
        f.teeth = 0;
        CHECK(h_fault(h, c == 2 ? 1 : 0, &f) == 0);
        drive(h, 25.0, 400);
        CHECK(h->mismatches == 0);
    }
}

static void test_jitter(void)
{
    struct harness *h = &g_h, *h2 = &g_h2;
    const uint32_t jit[2] = {40, 30000}; /* small, and larger than the edge spacing */
    for (int c = 0; c < 2; c++) {
        fault_setup(h);
        fault_setup(h2);
        struct tooth_fault f = {0};
        f.jitter_ticks = jit[c];
        f.jitter_seed = 777;
        CHECK(h_fault(h, 0, &f) == 0 && h_fault(h2, 0, &f) == 0);
        f.jitter_seed = 778;
        CHECK(h_fault(h, 3, &f) == 0);
        CHECK(h_fault(h2, 3, &f) == 0);
        bool same = true;
        uint64_t before = tooth_edge_count(&h->e, 0);
        int64_t k_before = h->r[0].net;
        for (int i = 0; i < 10000; i++) {
            int64_t ang[2] = {h->angle[0] + (int64_t)(40.0 * 1e-4 * 4294967296.0),
                              h->angle[1] + (int64_t)(40.0 * 1e-4 * 4294967296.0)};
            int n = h_step(h, ang, h->tick + STEP, EDGE_BUF);
            int n2 = h_step(h2, ang, h2->tick + STEP, EDGE_BUF);
            same = same && n == n2 && memcmp(h->buf, h2->buf, (size_t)(n > 0 ? n : 0) * sizeof h->buf[0]) == 0;
        }
        /* reproducible: the same seeds give the same edges, tick for tick */
        CHECK(same);
        /* jitter moves edges, never adds or drops one (reference counts, per step) */
        CHECK(tooth_edge_count(&h->e, 0) - before == (uint64_t)(h->r[0].net - k_before));
        CHECK(h->mismatches == 0 && h2->mismatches == 0);
        if (c == 0) {
            double mean = h->jit.sum / (double)h->jit.n;
            printf("jitter J=%u: %llu edges, offset min %lld max %lld mean %.3f ticks\n", (unsigned)jit[c],
                   (unsigned long long)h->jit.n, (long long)h->jit.min, (long long)h->jit.max, mean);
            /* uniform on [-J, J] (+/-1 for the nominal's own rounding): extremes reached (each
             * value has p = 1/81 per edge, ~16000 edges) and mean ~0 (sigma = J/sqrt(3n)
             * ~ 0.18 tick; 1 tick is > 5 sigma) */
            CHECK(h->jit.min <= -(int64_t)jit[c] + 1 && h->jit.max >= (int64_t)jit[c] - 1);
            CHECK(h->jit.min >= -(int64_t)jit[c] - 1 && h->jit.max <= (int64_t)jit[c] + 1);
            CHECK(fabs(mean) < 1.0);
        }
        /* clearing jitter: exact edges again, no transition needed (level already right) */
        f.jitter_ticks = 0;
        CHECK(h_fault(h, 0, &f) == 0 && h_fault(h, 3, &f) == 0);
        drive(h, 40.0, 300);
        CHECK(h->mismatches == 0);
    }
    /* a different seed gives a different sequence */
    fault_setup(h);
    fault_setup(h2);
    struct tooth_fault f = {0};
    f.jitter_ticks = 40;
    f.jitter_seed = 1;
    h_fault(h, 0, &f);
    f.jitter_seed = 2;
    h_fault(h2, 0, &f);
    bool differ = false;
    for (int i = 0; i < 100; i++) {
        drive(h, 40.0, 1);
        drive(h2, 40.0, 1);
        differ = differ || memcmp(h->buf, h2->buf, (size_t)h->last_n * sizeof h->buf[0]) != 0;
    }
    CHECK(differ);
}

/* Edges placed exactly mid-step (N = 128, advance half a half-tooth per step, boundaries at
 * the step middle) so the jitter offset of every edge is tick - (t0 + STEP / 2) exactly. */
static void test_jitter_sequence(void)
{
    struct harness *h = &g_h, *h2 = &g_h2;
    const uint32_t teeth[1] = {128};
    const int64_t a0[1] = {(int64_t)1 << 22};
    const uint32_t J = 40;
    static int16_t off1[100], off2[100];
    int hist[81] = {0};
    double sum = 0;
    bool in_range = true;
    struct tooth_fault f = {0};
    f.jitter_ticks = J;
    f.jitter_seed = 99;
    h_init(h, 1, teeth, false, a0, TICK0);
    h_init(h2, 1, teeth, false, a0, TICK0);
    CHECK(h_fault(h, 0, &f) == 0);
    int n1 = 0, n2 = 0;
    int64_t ang[1];
    /* engine 2 drives 37 steps before the same seed is set: history must not matter */
    for (int i = 0; i < 37; i++) {
        ang[0] = h2->angle[0] + ((int64_t)1 << 23);
        h_step(h2, ang, h2->tick + STEP, EDGE_BUF);
    }
    CHECK(h_fault(h2, 0, &f) == 0);
    for (int i = 0; i < 40000; i++) {
        ang[0] = h->angle[0] + ((int64_t)1 << 23);
        if (h_step(h, ang, h->tick + STEP, EDGE_BUF) == 1) {
            int off = (int)((int64_t)(h->buf[0].tick - (h->tick - STEP)) - (int64_t)STEP / 2);
            in_range = in_range && off >= -(int)J && off <= (int)J;
            if (in_range) {
                hist[off + (int)J]++;
            }
            sum += off;
            if (n1 < 100) {
                off1[n1] = (int16_t)off;
            }
            n1++;
        }
        ang[0] = h2->angle[0] + ((int64_t)1 << 23);
        if (n2 < 100 && h_step(h2, ang, h2->tick + STEP, EDGE_BUF) == 1) {
            off2[n2++] = (int16_t)((int64_t)(h2->buf[0].tick - (h2->tick - STEP)) - (int64_t)STEP / 2);
        }
    }
    /* one edge every second step: 20000 edges, every one moved by an integer in [-J, J] */
    CHECK(n1 == 20000 && n2 == 100);
    CHECK(in_range);
    /* the same seed gives the same offsets whenever it is set */
    CHECK(memcmp(off1, off2, sizeof off2) == 0);
    /* uniform: each of the 81 values expects 247 hits (sd 15.6); all within 247 +/- 100 (6 sd),
     * mean 0 within 0.5 (sd of the mean J / sqrt(3 n) = 0.16) */
    int lo = n1, hi = 0;
    for (int v = 0; v < 81; v++) {
        lo = hist[v] < lo ? hist[v] : lo;
        hi = hist[v] > hi ? hist[v] : hi;
    }
    printf("jitter J=%u mid-step edges: %d edges, hits per offset value min %d max %d "
           "(expect 247), mean offset %.3f ticks\n", (unsigned)J, n1, lo, hi, sum / n1);
    CHECK(lo >= 147 && hi <= 347);
    CHECK_NEAR(sum / n1, 0.0, 0.5);
    CHECK(h->mismatches == 0 && h2->mismatches == 0);
}

/* An output driven from the angle alone whose next edge may not come before the step after
 * next (its previous edge lies past the step's end: jitter just cleared, or boundaries less
 * than a tick apart) takes the faulted near way until it may again (firmware/signal/tooth.c,
 * set_plain()): the healthy way moves only an edge at the step start to the previous edge + 1.
 * First, jitter of three steps on output 0 (channel A alone, then A and B: the near way's
 * three shapes) cleared while its last edge lies more than two steps ahead, the next edges
 * moved after it; second, N = 1000 stepped four half-teeth in 2 ticks (the direct way, its
 * last edge past the step end), then across one boundary within reach, again 2 ticks. Every
 * edge against the reference, the edges moved by the +1 rule counted, and the output back on
 * the healthy way afterwards (its `near` that of a never faulted output). */
static void test_late_edges(void)
{
    struct harness *h = &g_h;
    const uint32_t teeth[2] = {100, 100};
    const int64_t adv = (int64_t)(0.9 * 4294967296.0 / 200.0); /* 0.9 half-tooth a step */
    for (int chb = 0; chb < 2; chb++) {
        for (int one = 0; one < 2; one++) { /* output 0 alone leaving its window, or both axles */
            h_init(h, 2, teeth, chb != 0, ANGLE0, TICK0);
            struct tooth_fault f = {0};
            f.jitter_ticks = 3u * STEP;
            f.jitter_seed = 31u + (uint32_t)one;
            CHECK(h_fault(h, 0, &f) == 0);
            int64_t ang[2] = {h->angle[0], h->angle[1]};
            int i = 0;
            for (; i < 20000 && h->e.out[0].next_min <= h->tick + 2u * STEP + 1u; i++) {
                ang[0] += adv;
                ang[1] += one ? 0 : adv;
                h_step(h, ang, h->tick + STEP, EDGE_BUF);
            }
            CHECK(i < 20000); /* its last edge more than two steps past the step's end */
            f.jitter_ticks = 0u;
            CHECK(h_fault(h, 0, &f) == 0);
            const uint64_t clamped = h->clamped;
            for (int j = 0; j < 400; j++) {
                ang[0] += adv;
                ang[1] += one ? 0 : adv;
                h_step(h, ang, h->tick + STEP, EDGE_BUF);
            }
            CHECK(h->mismatches == 0);
            CHECK(h->clamped > clamped); /* edges moved after the last jittered one */
            CHECK(h->e.out[0].near == h->e.out[2].near);
        }
    }
    /* the healthy near way's own move: N = 128 (a half-tooth exactly 2^24), landing exactly
     * on boundary 1 (its edge at the step end), then back across it (at the step start) */
    const uint32_t teeth128[1] = {128};
    const int64_t near_b1[1] = {((int64_t)1 << 24) - 1000};
    for (int chb = 0; chb < 2; chb++) {
        h_init(h, 1, teeth128, chb != 0, near_b1, TICK0);
        int64_t a[1] = {(int64_t)1 << 24};
        CHECK(h_step(h, a, TICK0 + STEP, EDGE_BUF) == 1 && h->buf[0].tick == TICK0 + STEP);
        a[0] -= 1000;
        CHECK(h_step(h, a, TICK0 + 2u * STEP, EDGE_BUF) == 1);
        CHECK(h->buf[0].tick == TICK0 + STEP + 1u && h->mismatches == 0);
    }
    const uint32_t teeth1[1] = {1000};
    const int64_t zero[1] = {0};
    h_init(h, 1, teeth1, false, zero, TICK0);
    const uint8_t healthy_way = h->e.out[0].near;
    const int64_t b5 = (5 * ((int64_t)1 << 32) + 1999) / 2000; /* boundary 5: ceil(5 2^32 / 2N) */
    int64_t ang[1] = {b5 - 1000};
    CHECK(h_step(h, ang, h->tick + 2u, EDGE_BUF) == 4); /* boundaries 1..4 in 2 ticks */
    CHECK(h->e.out[0].next_min > h->tick + 1u);
    const uint64_t clamped = h->clamped;
    ang[0] = b5 + 1000;
    CHECK(h_step(h, ang, h->tick + 2u, EDGE_BUF) == 1); /* boundary 5, within reach */
    CHECK(h->clamped > clamped);
    ang[0] += 1000;
    CHECK(h_step(h, ang, h->tick + 2u, EDGE_BUF) == 0);
    CHECK(h->mismatches == 0);
    CHECK(h->e.out[0].near == healthy_way);
    printf("late edges: after jitter and after boundaries under a tick apart, as the reference\n");
}

static void test_capacity_and_errors(void)
{
    struct harness *h = &g_h;
    fault_setup(h);
    struct tooth_engine saved;
    memcpy(&saved, &h->e, sizeof saved);
    int64_t ang[2] = {h->angle[0] + TOOTH_ONE_REV / 8, h->angle[1] + TOOTH_ONE_REV / 8};
    int need = tooth_step_need(&h->e, ang);
    /* 1/8 rev: 20 half-teeth on each N=80 output, 30 on each N=120 one (+1 partial) */
    CHECK(need >= 100 && need <= 104);
    struct tooth_edge small[8];
    /* too small: refused, and nothing changed (engine bit-identical) */
    CHECK(tooth_step(&h->e, ang, h->tick + STEP, small, 8) == TOOTH_ERR_CAPACITY);
    CHECK(memcmp(&saved, &h->e, sizeof saved) == 0);
    /* retry with enough room works and is exact */
    CHECK(h_step(h, ang, h->tick + STEP, (size_t)need) >= 100 && h->mismatches == 0);
    /* time must advance; at most TOOTH_MAX_STEP_TICKS (2^24, 0.2 s) per step */
    memcpy(&saved, &h->e, sizeof saved);
    CHECK(tooth_step(&h->e, ang, h->tick, small, 8) == TOOTH_ERR_TIME);
    CHECK(tooth_step(&h->e, ang, h->tick + TOOTH_MAX_STEP_TICKS + 1, small, 8) == TOOTH_ERR_TIME);
    CHECK(memcmp(&saved, &h->e, sizeof saved) == 0);
    /* steps of exactly the limit, crossing a few boundaries and then many: every edge within
     * its bound, 0.5 + 2^24/2^21 = 8.5 ticks here (checked per edge). They stay out of the
     * statistics at the end, which are about steps of at most 1 ms. */
    const struct err_stats keep = g_err;
    ang[0] += TOOTH_ONE_REV / 160; /* one half-tooth of N = 80: one boundary on A and on B */
    ang[1] -= TOOTH_ONE_REV / 160;
    CHECK(h_step(h, ang, h->tick + TOOTH_MAX_STEP_TICKS, EDGE_BUF) >= 4 && h->mismatches == 0);
    ang[0] -= TOOTH_ONE_REV / 8;
    ang[1] += TOOTH_ONE_REV / 3;
    CHECK(h_step(h, ang, h->tick + TOOTH_MAX_STEP_TICKS, EDGE_BUF) >= 100 && h->mismatches == 0);
    g_err = keep;
    memcpy(&saved, &h->e, sizeof saved);
    /* more than half a revolution per step is refused (either direction) */
    int64_t far[2] = {ang[0] + TOOTH_ONE_REV / 2 + 1, ang[1]};
    CHECK(tooth_step(&h->e, far, h->tick + STEP, h->buf, EDGE_BUF) == TOOTH_ERR_RANGE);
    far[0] = ang[0] - TOOTH_ONE_REV / 2 - 1;
    CHECK(tooth_step(&h->e, far, h->tick + STEP, h->buf, EDGE_BUF) == TOOTH_ERR_RANGE);
    CHECK(memcmp(&saved, &h->e, sizeof saved) == 0);
    /* exactly half a revolution is accepted: N+1 at most per output */
    far[0] = ang[0] + TOOTH_ONE_REV / 2;
    CHECK(h_step(h, far, h->tick + STEP, EDGE_BUF) > 0 && h->mismatches == 0);
    /* the sizing helper: 400 km/h, r = 0.43 m, 1 ms steps, N = 120: 11 per output */
    uint64_t max_step = (uint64_t)(400.0 / 3.6 / (2 * PI * 0.43) * 1e-3 * 4294967296.0);
    CHECK(tooth_edges_bound(120, 8, max_step) == 88);
    /* bad config and fault values are refused */
    struct tooth_config cfg = {0};
    struct tooth_engine e;
    cfg.axles = 1;
    cfg.teeth[0] = 0;
    CHECK(tooth_init(&e, &cfg, ANGLE0, 0) == TOOTH_ERR_ARG);
    cfg.teeth[0] = 1001;
    CHECK(tooth_init(&e, &cfg, ANGLE0, 0) == TOOTH_ERR_ARG);
    cfg.teeth[0] = 1;
    cfg.axles = 5;
    CHECK(tooth_init(&e, &cfg, ANGLE0, 0) == TOOTH_ERR_ARG);
    struct tooth_fault f = {0};
    const struct tooth_engine before_refusals = h->e; /* a refused fault changes nothing */
    f.missing_count = 81;
    CHECK(tooth_set_fault(&h->e, 0, &f) == TOOTH_ERR_ARG);
    f.missing_count = 1;
    f.missing_first = 80;
    CHECK(tooth_set_fault(&h->e, 0, &f) == TOOTH_ERR_ARG);
    f.missing_first = 0;
    f.teeth = 1001;
    CHECK(tooth_set_fault(&h->e, 0, &f) == TOOTH_ERR_ARG);
    f.teeth = 0;
    f.jitter_ticks = TOOTH_JITTER_MAX + 1;
    CHECK(tooth_set_fault(&h->e, 0, &f) == TOOTH_ERR_ARG);
    CHECK(tooth_set_fault(&h->e, 4, &f) == TOOTH_ERR_ARG);
    CHECK(memcmp(&before_refusals, &h->e, sizeof before_refusals) == 0);
}

/* N = 1 (one tooth) and N = 1000 at full speed, the extremes of the allowed range. */
static void test_tooth_count_extremes(void)
{
    struct harness *h = &g_h;
    const uint32_t teeth[2] = {1, 1000};
    h_init(h, 2, teeth, true, ANGLE0, TICK0);
    drive(h, 41.0, 5000);
    drive(h, -41.0, 5000);
    CHECK(h->mismatches == 0);
    /* N = 1: a half-tooth is half a revolution, so a step too long for the range check can
     * end close to its window; from anywhere in the revolution it is refused, either way */
    int refused = 0;
    for (int i = 0; i < 32; i++) {
        const int64_t a0[1] = {(int64_t)i * (TOOTH_ONE_REV / 32) + 12345};
        h_init(h, 1, teeth, true, a0, TICK0);
        for (int dir = -1; dir <= 1; dir += 2) {
            int64_t far[1] = {a0[0] + dir * (TOOTH_ONE_REV / 2 + 1)};
            refused += tooth_step(&h->e, far, TICK0 + STEP, h->buf, EDGE_BUF) == TOOTH_ERR_RANGE;
        }
    }
    CHECK(refused == 64);
}

/* Jumps the angles' and the tick's low words cannot see: whole revolutions (2^32 angle units)
 * give the same low word, so the angle lands in its output's window by its low word alone, yet
 * the step moved more than TOOTH_MAX_STEP_ANGLE and is refused (the scan's window test takes
 * the whole 64-bit angle); a step 2^32 ticks longer or shorter than an accepted one, its low
 * word in range, is refused as too long or not after the last. Nothing changes either way. */
static void test_whole_revolution_jumps(void)
{
    struct harness *h = &g_h;
    static const uint32_t teeth[4] = {80, 120, 1, 1000};
    static const int64_t jumps[5] = {TOOTH_ONE_REV, -TOOTH_ONE_REV, 3 * TOOTH_ONE_REV,
                                     -(TOOTH_ONE_REV << 20), INT64_MIN};
    int tries = 0, in_window = 0, refused = 0;
    for (int b = 0; b < 2; b++) {
        h_init(h, 4, teeth, b != 0, ANGLE0, TICK0);
        drive(h, 20.0, 50);
        CHECK(h->mismatches == 0);
        struct tooth_engine saved;
        memcpy(&saved, &h->e, sizeof saved);
        for (uint32_t a = 0; a < 4u; a++) {
            for (int j = 0; j < 5; j++) {
                for (int64_t small = -2; small <= 2; small++) {
                    int64_t ang[4];
                    memcpy(ang, h->e.angle, sizeof ang);
                    ang[a] = (int64_t)((uint64_t)ang[a] + (uint64_t)jumps[j] + (uint64_t)small);
                    const struct tooth_output *out = &h->e.out[2u * a];
                    in_window += (uint32_t)ang[a] - (uint32_t)out->win_lo < out->win_len;
                    tries++;
                    refused += tooth_step(&h->e, ang, h->tick + STEP, h->buf, EDGE_BUF) ==
                               TOOTH_ERR_RANGE;
                }
            }
        }
        int64_t same[4];
        memcpy(same, h->e.angle, sizeof same);
        const uint64_t rev = (uint64_t)1 << 32;
        CHECK(tooth_step(&h->e, same, h->tick + rev + STEP, h->buf, EDGE_BUF) == TOOTH_ERR_TIME);
        CHECK(tooth_step(&h->e, same, h->tick - rev + STEP, h->buf, EDGE_BUF) == TOOTH_ERR_TIME);
        CHECK(tooth_step(&h->e, same, h->tick + rev, h->buf, EDGE_BUF) == TOOTH_ERR_TIME);
        CHECK(memcmp(&saved, &h->e, sizeof saved) == 0);
        CHECK(h_step(h, same, h->tick + STEP, EDGE_BUF) == 0 && h->mismatches == 0);
    }
    CHECK(refused == tries && in_window > tries / 2);
}

/* Every test at one timer clock: the 100 us step is hz / 1e4 ticks. */
static void run_at(double hz)
{
    TIMER_HZ = hz;
    STEP = (uint32_t)(hz / 1e4);
    static const double speeds[4] = {400, 200, 100, 5};
    const uint32_t dts[3] = {STEP / 10u, STEP, 10u * STEP}; /* 10 us, 100 us, 1 ms */
    static const uint32_t teeth[2] = {80, 120};
    for (int s = 0; s < 4; s++) {
        for (int d = 0; d < 3; d++) {
            for (int n = 0; n < 2; n++) {
                run_stop(speeds[s], dts[d], teeth[n], true, false);
                run_stop(speeds[s], dts[d], teeth[n], true, true);
            }
        }
        run_stop(speeds[s], STEP, 80, false, true);
    }
    test_exact_boundaries();
    test_random_motion();
    test_ways_agree();
    test_fault_order();
    test_near_order();
    test_axle_counts();
    test_reach_limit();
    test_channel_b_direction();
    test_channel_b_off();
    test_faulted();
    test_tooth_count_extremes();
    test_drive_faults();
    test_missing_teeth();
    test_wrong_teeth();
    test_jitter();
    test_jitter_sequence();
    test_late_edges();
    test_capacity_and_errors();
    test_whole_revolution_jumps();
    printf("timer clock %.0f MHz: %llu edges checked so far\n", TIMER_HZ / 1e6,
           (unsigned long long)g_err.n);
}

int main(void)
{
    /* F405/F407, F446, F411; under QEMU (TEST_SCALE) the QEMU image's 84 MHz alone. */
    static const double clocks[3] = {84e6, 90e6, 100e6};
    for (int k = 0; k < (TEST_SCALE == 1 ? 3 : 1); k++) run_at(clocks[k]);

    printf("edge timing error vs exact interpolated crossing: %llu edges checked, max |err| %.4f "
           "tick, mean |err| %.4f tick, mean err %+.4f tick, moved by +1 rule %llu\n",
           (unsigned long long)g_err.n, g_err.max_abs, g_err.sum_abs / (double)g_err.n,
           g_err.sum / (double)g_err.n, (unsigned long long)g_clamped);
    printf("stop trajectories alone: %llu edges, max |err| %.4f tick\n",
           (unsigned long long)g_stops_edges, g_stops_max);
    printf("|err| histogram (0.1 tick bins):");
    for (int b = 0; b < 6; b++) {
        printf(" %.4f", (double)g_err.hist[b] / (double)g_err.n);
    }
    printf("\n");
    /* tooth.h's bound, 0.5 tick for rounding to the nearest tick plus dt/2^21 for the float
     * interpolation: each edge is held to it (mismatch otherwise), and over all edges the
     * rounding part, |err| less each edge's dt/2^21, stays within 0.5 tick (plus the
     * reference's own 1e-8) */
    printf("rounding part of the error (|err| - dt/2^21): max %.4f tick\n", g_err.max_round);
    CHECK(g_err.max_round <= 0.5 + 1e-8);
    /* and uniformly spread: mean |err| of a uniform rounding error is 0.25, each 0.1 bin
     * holds 20 %, with millions of edges both within a percent; unbiased (mean err ~ 0) */
    CHECK_NEAR(g_err.sum_abs / (double)g_err.n, 0.25, 0.01);
    for (int b = 0; b < 5; b++) {
        CHECK_NEAR((double)g_err.hist[b] / (double)g_err.n, 0.2, 0.01);
    }
    CHECK_NEAR(g_err.sum / (double)g_err.n, 0.0, 0.01);
    return check_report("test_tooth");
}
