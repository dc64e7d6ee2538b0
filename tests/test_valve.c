/* Valve drive-line decoder tests: latencies to the tick, contact bounce, chopped (PWM) holding
 * drives, the vent-without-hold FAULT, state sequences, valve independence, long silences, and
 * random edge trains against a reference filter written from the contract.
 * Drive waveforms are generated here as capture edges and fed per 100 us model step unless a
 * test says otherwise. Every test runs at the boards' timer clocks, 84, 90 and 100 MHz (main). */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "firmware/signal/valve.h"
#include "model/brake.h"
#include "tests/check.h"

/* The glue casts the decoder's legal states to the plant's enum: keep the values equal. */
_Static_assert((int)VDEC_FILL == (int)VALVE_FILL && (int)VDEC_HOLD == (int)VALVE_HOLD &&
                   (int)VDEC_VENT == (int)VALVE_VENT,
               "vdec_state and valve_state disagree");

static uint32_t HZ; /* the timer clock of the current pass */
#define US(x) ((uint64_t)(x) * (HZ / 1000000u)) /* microseconds -> ticks */
#define MS(x) (US(x) * 1000u)
#define T_ON US(100)
#define T_OFF MS(2)
#define STEP US(100)
#define T0 ((uint64_t)5000000000000ULL) /* ~16 h after power-up */
#define MAX_EDGES 4096 /* 16 bytes each: 64 KB, fits the QEMU board's RAM */
#define MAX_CHANGES 64

/* ---------------------------------------------------------------- waveforms */

struct wave {
    struct vdec_edge e[MAX_EDGES];
    size_t n;
    uint8_t level[VDEC_MAX_LINES]; /* level after the last edge added, per line */
    uint64_t last_fall[VDEC_MAX_LINES];
};

static struct wave g_w; /* static: large for a small MCU stack */
static bool g_wave_overflow;

static void w_clear(struct wave *w)
{
    w->n = 0;
    memset(w->level, 0, sizeof w->level);
    memset(w->last_fall, 0, sizeof w->last_fall);
}

static void w_edge(struct wave *w, uint32_t line, uint64_t tick, uint8_t level)
{
    if (w->n < MAX_EDGES) {
        w->e[w->n].tick = tick;
        w->e[w->n].line = (uint8_t)line;
        w->e[w->n].level = level;
        w->n++;
    } else {
        g_wave_overflow = true;
    }
    w->level[line] = level;
    if (level == 0) {
        w->last_fall[line] = tick;
    }
}

static uint32_t g_seed = 2024u;
static uint32_t rnd(uint32_t lo, uint32_t hi) /* uniform-ish in [lo, hi] */
{
    g_seed = g_seed * 1664525u + 1013904223u;
    return lo + (g_seed >> 8) % (hi - lo + 1u);
}

/* Contact bounce: the contact's transition to `final` at t, then it bounces back and forth
 * in segments of 2..400 us (every gap shorter than t_off) for about len ticks, ending at the
 * final level. Returns the tick of that last edge. */
static uint64_t w_bounce(struct wave *w, uint32_t line, uint64_t t, uint64_t len, uint8_t final)
{
    uint64_t end = t + len, last = t;
    uint8_t lv = final;
    w_edge(w, line, t, lv);
    for (;;) {
        t += US(rnd(2, 400));
        if (t >= end && lv == final) {
            return last;
        }
        lv = (uint8_t)!lv;
        w_edge(w, line, t, lv);
        last = t;
    }
}

/* Chopped drive at freq_hz with duty_pct: whole periods from t within len ticks, each starting
 * with its high phase; duty 100 is one steady pulse. Returns the tick of the last (falling)
 * edge. */
static uint64_t w_pwm(struct wave *w, uint32_t line, uint64_t t, uint64_t len, uint32_t freq_hz,
                      uint32_t duty_pct)
{
    uint64_t period = HZ / freq_hz;
    uint64_t high = period * duty_pct / 100u;
    uint64_t end = t + len;
    if (duty_pct >= 100u) {
        w_edge(w, line, t, 1);
        w_edge(w, line, end, 0);
        return end;
    }
    for (; t + period <= end; t += period) {
        w_edge(w, line, t, 1);
        w_edge(w, line, t + high, 0);
    }
    return w->last_fall[line];
}

static int cmp_edge(const void *a, const void *b)
{
    const struct vdec_edge *x = a, *y = b;
    if (x->tick != y->tick) {
        return x->tick < y->tick ? -1 : 1;
    }
    return (int)x->line - (int)y->line;
}

static void w_sort(struct wave *w)
{
    qsort(w->e, w->n, sizeof w->e[0], cmp_edge);
}

/* ---------------------------------------------------------------- runner */

struct change {
    uint64_t seen; /* update tick at which the state was first reported */
    uint64_t at;   /* vdec_changed_at */
    enum vdec_state s;
};

struct log {
    struct change c[VDEC_MAX_VALVES][MAX_CHANGES];
    int n[VDEC_MAX_VALVES];
};

static struct log g_log, g_log2;
static bool g_force_eval; /* run(): make every vdec_update evaluate (no quiet skip) */

static void force_eval(struct vdec *d)
{
    d->next_due = 0u; /* as if a line could change: every line is looked at, valves recombined */
}

static void init(struct vdec *d, uint32_t valves)
{
    struct vdec_config cfg;
    vdec_default_config(&cfg, valves, HZ);
    CHECK(vdec_init(d, &cfg, T0) == 0);
}

/* Feed the waveform per model step of `step` ticks from T0 to `end`, logging state changes;
 * `batch` feeds each step's edges with vdec_edges_in instead of one by one. */
static void run(struct vdec *d, const struct wave *w, uint64_t end, uint64_t step, bool batch,
                struct log *log)
{
    size_t i = 0;
    memset(log, 0, sizeof *log);
    for (uint64_t now = T0 + step; now <= end; now += step) {
        size_t first = i;
        while (i < w->n && w->e[i].tick <= now) {
            if (!batch) {
                vdec_edge_in(d, w->e[i].line, w->e[i].tick, w->e[i].level);
            }
            i++;
        }
        if (batch) {
            vdec_edges_in(d, &w->e[first], i - first);
        }
        if (g_force_eval) {
            force_eval(d);
        }
        vdec_update(d, now);
        for (uint32_t v = 0; v < d->cfg.valves; v++) {
            int k = log->n[v];
            enum vdec_state prev = k ? log->c[v][k - 1].s : VDEC_FILL;
            if (vdec_state_of(d, v) != prev && k < MAX_CHANGES) {
                log->c[v][k].seen = now;
                log->c[v][k].at = vdec_changed_at(d, v);
                log->c[v][k].s = vdec_state_of(d, v);
                log->n[v]++;
            }
        }
    }
}

/* ---------------------------------------------------------------- reference filter */

/* The filter of valve.h evaluated tick by tick, written straight from the contract: the level
 * between ticks r and r + 1 is the one set by the last edge at or before r; high ticks count
 * towards t_on while de-energised, low ticks count the continuous low time (any high level,
 * even one undone at the same tick, breaks it). `r` is the tick whose transitions have been
 * applied; edges at r may still come. */
struct ref_line {
    uint64_t r, acc, low_run, changed_at, since;
    uint32_t edges, late;
    uint8_t level;
    bool on;
};

struct ref {
    uint64_t t_on, t_off, updated;
    uint32_t valves;
    struct ref_line line[VDEC_MAX_LINES];
    struct vdec_valve valve[VDEC_MAX_VALVES];
};

static void ref_init(struct ref *f, uint32_t valves, uint64_t t_on, uint64_t t_off, uint64_t t0)
{
    memset(f, 0, sizeof *f);
    f->t_on = t_on;
    f->t_off = t_off;
    f->updated = t0;
    f->valves = valves;
    for (uint32_t i = 0; i < VDEC_MAX_LINES; i++) {
        f->line[i].r = t0;
        f->line[i].changed_at = t0;
        f->line[i].since = t0;
    }
    for (uint32_t v = 0; v < VDEC_MAX_VALVES; v++) {
        f->valve[v].changed_at = t0;
    }
}

/* Apply the transitions due at tick l->r. */
static void ref_transitions(const struct ref *f, struct ref_line *l)
{
    if (l->on && l->low_run >= f->t_off) {
        l->on = false;
        l->changed_at = l->r;
    }
    if (!l->on && l->acc >= f->t_on) {
        l->on = true;
        l->changed_at = l->r;
        l->acc = 0;
    }
    if (l->low_run >= f->t_off) {
        l->acc = 0; /* inactive: a partial accumulation is forgotten */
    }
}

static void ref_goto(const struct ref *f, struct ref_line *l, uint64_t t)
{
    while (l->r < t) {
        /* spend the ticks up to t, or up to the first at which a counter reaches its filter
         * time (the same as tick by tick, as nothing else can happen in between) */
        uint64_t span = t - l->r;
        if (l->level) {
            if (!l->on) {
                span = span < f->t_on - l->acc ? span : f->t_on - l->acc;
                l->acc += span;
            }
            l->low_run = 0;
        } else {
            if (l->on || l->acc != 0u) {
                span = span < f->t_off - l->low_run ? span : f->t_off - l->low_run;
            }
            l->low_run += span;
        }
        l->r += span;
        ref_transitions(f, l);
    }
}

static void ref_edge(struct ref *f, uint32_t line, uint64_t tick, uint8_t level)
{
    struct ref_line *l = &f->line[line];
    uint64_t done = l->since > f->updated ? l->since : f->updated;
    if (tick < done) {
        tick = done;
        l->late++;
    }
    l->since = tick;
    l->edges++;
    ref_goto(f, l, tick);
    l->level = level != 0u;
    if (l->level) {
        l->low_run = 0;
    }
}

/* The valves from the lines' filters as far as they are known (now, or a later edge). */
static void ref_update(struct ref *f, uint64_t now)
{
    f->updated = now > f->updated ? now : f->updated;
    for (uint32_t i = 0; i < 2u * f->valves; i++) {
        ref_goto(f, &f->line[i], now);
    }
    for (uint32_t v = 0; v < f->valves; v++) {
        const struct ref_line *hold = &f->line[VDEC_LINE_HOLD(v)];
        const struct ref_line *vent = &f->line[VDEC_LINE_VENT(v)];
        enum vdec_state s = vent->on ? (hold->on ? VDEC_VENT : VDEC_FAULT)
                                     : (hold->on ? VDEC_HOLD : VDEC_FILL);
        struct vdec_valve *out = &f->valve[v];
        if (s != out->state) {
            out->state = s;
            out->changed_at = hold->changed_at > vent->changed_at ? hold->changed_at
                                                                  : vent->changed_at;
            out->changes++;
            out->faults += s == VDEC_FAULT;
        }
    }
}

static bool same_as_ref(const struct vdec *d, const struct ref *f)
{
    bool same = true;
    for (uint32_t i = 0; i < VDEC_MAX_LINES; i++) {
        same = same && vdec_line_energised(d, i) == f->line[i].on &&
               d->line[i].late == f->line[i].late && d->line[i].edges == f->line[i].edges;
    }
    for (uint32_t v = 0; v < VDEC_MAX_VALVES; v++) {
        same = same && vdec_state_of(d, v) == f->valve[v].state &&
               vdec_changed_at(d, v) == f->valve[v].changed_at &&
               vdec_change_count(d, v) == f->valve[v].changes &&
               vdec_fault_count(d, v) == f->valve[v].faults;
    }
    return same;
}

/* Random edge trains on every line (bursts, glitches, repeated levels, edges delivered late,
 * several per step, long silences), random filter times and update spacing, some updates going
 * back in time: the decoder agrees with the reference after every edge and every update. */
static void test_reference(void)
{
    static struct vdec d;
    static struct ref f;
    int runs = 0, bad = 0, edges = 0, late = 0, changes = 0;
    for (int run_no = 0; run_no < 120; run_no++) {
        uint32_t valves = rnd(1, VDEC_MAX_VALVES);
        struct vdec_config cfg = {valves, rnd(1, 12), rnd(1, 30)};
        if (run_no % 8 == 0) {
            cfg.t_on_ticks = VDEC_MAX_FILTER_TICKS; /* the bounds of the filter times */
            cfg.t_off_ticks = run_no % 16 == 0 ? 1u : VDEC_MAX_FILTER_TICKS;
        }
        CHECK(vdec_init(&d, &cfg, T0) == 0);
        ref_init(&f, valves, cfg.t_on_ticks, cfg.t_off_ticks, T0);
        uint64_t now = T0;
        bool ok = true;
        for (int step = 0; step < 400 && ok; step++) {
            uint64_t prev = now;
            uint32_t gap = rnd(0, 99);
            now += gap < 2 ? (uint64_t)rnd(1, 1000000) << rnd(0, 16) : rnd(1, 12);
            uint32_t activity = rnd(0, 3); /* quiet spells between busy ones */
            for (uint32_t k = 0; activity != 0u && k < 2u * valves; k++) {
                uint32_t i = (k + (uint32_t)step) % (2u * valves); /* lines interleave */
                uint64_t t = now - rnd(0, (uint32_t)(now - prev < 6u ? now - prev : 6u));
                for (uint32_t n = rnd(0, 3); n > 0; n--) {
                    if (rnd(0, 9) == 0) {
                        t -= rnd(0, 3); /* late: older than the last update or edge */
                    }
                    uint8_t lv = rnd(0, 4) == 0 ? f.line[i].level : (uint8_t)!f.line[i].level;
                    ok = ok && vdec_edge_in(&d, i, t, lv) == 0;
                    ref_edge(&f, i, t, lv);
                    ok = ok && vdec_line_energised(&d, i) == f.line[i].on;
                    edges++;
                    t += rnd(0, 2);
                    t = t > now ? now : t;
                }
            }
            if (rnd(0, 29) == 0) {
                uint64_t back = now - rnd(0, 20);
                if (g_force_eval) {
                    force_eval(&d);
                }
                vdec_update(&d, back); /* earlier than the last update: changes nothing */
                ref_update(&f, back);
                ok = ok && same_as_ref(&d, &f);
            }
            if (g_force_eval) {
                force_eval(&d);
            }
            vdec_update(&d, now);
            ref_update(&f, now);
            ok = ok && same_as_ref(&d, &f);
        }
        for (uint32_t i = 0; i < VDEC_MAX_LINES; i++) {
            late += (int)f.line[i].late;
        }
        for (uint32_t v = 0; v < VDEC_MAX_VALVES; v++) {
            changes += (int)f.valve[v].changes;
        }
        runs++;
        bad += !ok;
    }
    printf("reference%s: %d random runs, %d edges (%d late), %d valve changes, %d disagreeing\n",
           g_force_eval ? " (forced evaluation)" : "", runs, edges, late, changes, bad);
    CHECK(runs == 120 && bad == 0 && late > 0 && changes > 1000);
}

/* ---------------------------------------------------------------- tests */

static void test_defaults(void)
{
    struct vdec_config cfg;
    vdec_default_config(&cfg, 2, HZ);
    /* 100 us and 2 ms: 8400 and 168000 ticks at 84 MHz, 9000 and 180000 at 90 MHz, 10000
     * and 200000 at 100 MHz */
    const uint64_t on = HZ == 84000000u ? 8400u : HZ == 90000000u ? 9000u : 10000u;
    CHECK(cfg.valves == 2 && cfg.t_on_ticks == on && cfg.t_off_ticks == 20u * on);
    struct vdec d;
    cfg.valves = 5;
    CHECK(vdec_init(&d, &cfg, 0) == VDEC_ERR_ARG);
    cfg.valves = 2;
    cfg.t_on_ticks = 0;
    CHECK(vdec_init(&d, &cfg, 0) == VDEC_ERR_ARG);
    cfg.t_on_ticks = on;
    cfg.t_off_ticks = VDEC_MAX_FILTER_TICKS + 1;
    CHECK(vdec_init(&d, &cfg, 0) == VDEC_ERR_ARG);
    init(&d, 2);
    /* lines 0..3 exist with 2 valves, line 4 does not */
    CHECK(vdec_edge_in(&d, 4, T0 + 1, 1) == VDEC_ERR_ARG);
    CHECK(vdec_edge_in(&d, 3, T0 + 1, 1) == 0);
    /* a batch reports how many edges it had to refuse, and takes the rest */
    const struct vdec_edge batch[3] = {{T0 + 2, 0, 1}, {T0 + 3, 9, 1}, {T0 + 4, 2, 1}};
    CHECK(vdec_edges_in(&d, batch, 3) == 1);
    CHECK(d.raw == 0xdu); /* lines 0, 2 and 3 high */
}

static void test_clean_latency(void)
{
    struct vdec d;
    init(&d, 2);
    const uint64_t rise = T0 + 123457; /* not on a step boundary */
    vdec_edge_in(&d, VDEC_LINE_HOLD(0), rise, 1);
    /* energised exactly t_on after the edge: one tick before it is still FILL */
    vdec_update(&d, rise + T_ON - 1);
    CHECK(vdec_state_of(&d, 0) == VDEC_FILL);
    vdec_update(&d, rise + T_ON);
    CHECK(vdec_state_of(&d, 0) == VDEC_HOLD && vdec_changed_at(&d, 0) == rise + T_ON);
    const uint64_t fall = rise + MS(50) + 77;
    vdec_edge_in(&d, VDEC_LINE_HOLD(0), fall, 0);
    /* de-energised exactly t_off after the falling edge */
    vdec_update(&d, fall + T_OFF - 1);
    CHECK(vdec_state_of(&d, 0) == VDEC_HOLD);
    vdec_update(&d, fall + T_OFF);
    CHECK(vdec_state_of(&d, 0) == VDEC_FILL && vdec_changed_at(&d, 0) == fall + T_OFF);
    /* the other valve never moved */
    CHECK(vdec_state_of(&d, 1) == VDEC_FILL && vdec_change_count(&d, 1) == 0);

    /* per model step: the state is reported in the first step at or after the change, so the
     * delay from the ASCU edge is the filter time plus less than one step */
    struct wave *w = &g_w;
    w_clear(w);
    w_edge(w, VDEC_LINE_HOLD(1), T0 + 55555, 1);
    w_edge(w, VDEC_LINE_HOLD(1), T0 + MS(20) + 999, 0);
    init(&d, 2);
    run(&d, w, T0 + MS(40), STEP, false, &g_log);
    CHECK(g_log.n[1] == 2);
    CHECK(g_log.c[1][0].s == VDEC_HOLD && g_log.c[1][0].at == T0 + 55555 + T_ON);
    CHECK(g_log.c[1][0].seen >= g_log.c[1][0].at && g_log.c[1][0].seen - g_log.c[1][0].at < STEP);
    CHECK(g_log.c[1][1].s == VDEC_FILL && g_log.c[1][1].at == T0 + MS(20) + 999 + T_OFF);
    CHECK(g_log.c[1][1].seen >= g_log.c[1][1].at && g_log.c[1][1].seen - g_log.c[1][1].at < STEP);
}

static void test_bounce(void)
{
    struct vdec d;
    struct wave *w = &g_w;
    static const uint32_t len_us[6] = {200, 500, 1000, 2000, 5000, 10000};
    int extra = 0, late = 0, bad_off = 0, runs = 0;
    for (int k = 0; k < 6; k++) {
        for (int rep = 0; rep < 40; rep++) {
            w_clear(w);
            uint64_t t = T0 + MS(1) + rnd(0, STEP - 1u);
            /* closing: bursts, then steadily high */
            uint64_t on_start = t;
            uint64_t on_end = w_bounce(w, VDEC_LINE_HOLD(0), t, US(len_us[k]), 1);
            /* opening 30 ms later: falls, bounces back up briefly, ends low */
            uint64_t off_end = w_bounce(w, VDEC_LINE_HOLD(0), on_end + MS(30), US(len_us[k]), 0);
            CHECK(w->level[VDEC_LINE_HOLD(0)] == 0 && off_end == w->last_fall[VDEC_LINE_HOLD(0)]);
            init(&d, 1);
            run(&d, w, off_end + MS(10), STEP, false, &g_log);
            runs++;
            /* exactly one energise and one de-energise per switching, whatever the bounce */
            if (g_log.n[0] != 2 || g_log.c[0][0].s != VDEC_HOLD || g_log.c[0][1].s != VDEC_FILL) {
                extra++;
                continue;
            }
            /* energised after t_on of accumulated high time: not before start + t_on, not
             * after the end of the burst + t_on */
            if (g_log.c[0][0].at < on_start + T_ON || g_log.c[0][0].at > on_end + T_ON) {
                late++;
            }
            /* released exactly t_off after the last bounce fell */
            if (g_log.c[0][1].at != w->last_fall[VDEC_LINE_HOLD(0)] + T_OFF) {
                bad_off++;
            }
        }
    }
    printf("bounce: %d bursts pairs (0.2..10 ms), %d with extra changes, %d outside the on "
           "window, %d with wrong release tick\n", runs, extra, late, bad_off);
    CHECK(runs == 240 && extra == 0 && late == 0 && bad_off == 0);

    /* isolated glitches shorter than t_on, each followed by more than t_off of quiet, never
     * add up to an energise */
    w_clear(w);
    for (int i = 0; i < 200; i++) {
        uint64_t t = T0 + MS(1) + (uint64_t)i * (T_ON + T_OFF + US(50));
        w_edge(w, VDEC_LINE_VENT(0), t, 1);
        w_edge(w, VDEC_LINE_VENT(0), t + T_ON - 1, 0);
    }
    init(&d, 1);
    run(&d, w, T0 + MS(600), STEP, false, &g_log);
    CHECK(g_log.n[0] == 0 && w->n == 400);
}

static void test_pwm_hold(void)
{
    struct vdec d;
    struct wave *w = &g_w;
    static const uint32_t freq[6] = {1000, 2000, 5000, 10000, 15000, 20000};
    static const uint32_t duty[6] = {20, 25, 35, 50, 80, 100};
    int bad = 0, cases = 0;
    uint64_t worst_start = 0;
    for (int f = 0; f < 6; f++) {
        for (int u = 0; u < 6; u++) {
            for (int chop_from_start = 0; chop_from_start < 2; chop_from_start++) {
                w_clear(w);
                uint64_t start = T0 + MS(1) + 4321;
                uint64_t t = start;
                if (!chop_from_start && duty[u] < 100u) {
                    /* full voltage to pull in, then chop to hold */
                    w_edge(w, VDEC_LINE_HOLD(0), t, 1);
                    t += MS(5);
                    w_edge(w, VDEC_LINE_HOLD(0), t, 0);
                    t += HZ / freq[f] - HZ / freq[f] * duty[u] / 100u; /* one chop low phase */
                }
                uint64_t last_fall = w_pwm(w, VDEC_LINE_HOLD(0), t, MS(50), freq[f], duty[u]);
                init(&d, 1);
                run(&d, w, last_fall + MS(10), STEP, false, &g_log);
                cases++;
                /* one energise, held through every chop, one release t_off after the end */
                bool ok = g_log.n[0] == 2 && g_log.c[0][0].s == VDEC_HOLD &&
                          g_log.c[0][1].s == VDEC_FILL && g_log.c[0][1].at == last_fall + T_OFF;
                if (ok && !chop_from_start) {
                    ok = g_log.c[0][0].at == start + T_ON; /* the pull-in pulse is clean */
                }
                if (ok && chop_from_start) {
                    /* t_on of high time is gathered within t_on / duty + one period */
                    uint64_t lat = g_log.c[0][0].at - start;
                    uint64_t period = HZ / freq[f];
                    ok = lat <= T_ON * 100u / duty[u] + period;
                    worst_start = lat > worst_start ? lat : worst_start;
                }
                bad += !ok;
            }
        }
    }
    printf("pwm hold: %d cases (1..20 kHz, duty 20..100 %%, with/without pull-in), %d bad, "
           "worst energise latency when chopped from the start %.1f us\n", cases, bad,
           (double)worst_start / (double)US(1));
    CHECK(cases == 72 && bad == 0);
}

static void test_fault(void)
{
    struct vdec d;
    init(&d, 2);
    /* vent energised without hold: FAULT, not guessed as VENT or FILL */
    uint64_t t = T0 + MS(1);
    vdec_edge_in(&d, VDEC_LINE_VENT(0), t, 1);
    vdec_update(&d, t + T_ON);
    CHECK(vdec_state_of(&d, 0) == VDEC_FAULT && vdec_changed_at(&d, 0) == t + T_ON);
    CHECK(vdec_fault_count(&d, 0) == 1);
    CHECK(vdec_line_energised(&d, VDEC_LINE_VENT(0)) && !vdec_line_energised(&d, VDEC_LINE_HOLD(0)));
    /* recovery by the hold line coming on: VENT, t_on after its edge */
    t += MS(10);
    vdec_edge_in(&d, VDEC_LINE_HOLD(0), t, 1);
    vdec_update(&d, t + T_ON);
    CHECK(vdec_state_of(&d, 0) == VDEC_VENT && vdec_changed_at(&d, 0) == t + T_ON);
    /* hold drops out while vent stays: FAULT again, t_off after the hold edge */
    t += MS(10);
    vdec_edge_in(&d, VDEC_LINE_HOLD(0), t, 0);
    vdec_update(&d, t + T_OFF);
    CHECK(vdec_state_of(&d, 0) == VDEC_FAULT && vdec_fault_count(&d, 0) == 2);
    /* recovery by the vent line dropping: FILL, t_off after its edge */
    t += MS(10);
    vdec_edge_in(&d, VDEC_LINE_VENT(0), t, 0);
    vdec_update(&d, t + T_OFF - 1);
    CHECK(vdec_state_of(&d, 0) == VDEC_FAULT);
    vdec_update(&d, t + T_OFF);
    CHECK(vdec_state_of(&d, 0) == VDEC_FILL && vdec_changed_at(&d, 0) == t + T_OFF);
    CHECK(vdec_change_count(&d, 0) == 4 && vdec_state_of(&d, 1) == VDEC_FILL);
}

static void test_sequence(void)
{
    struct vdec d;
    struct wave *w = &g_w;
    w_clear(w);
    /* fill -> hold -> vent -> hold -> fill, every switching with 1.5 ms of bounce; the vent
     * coil chopped at 10 kHz 30 % after a 5 ms pull-in, the hold coil at 2 kHz 50 % from 40 ms
     * after its pull-in until its release */
    uint64_t hold_on = T0 + MS(2);
    uint64_t hold_on_end = w_bounce(w, VDEC_LINE_HOLD(0), hold_on, US(1500), 1);
    uint64_t vent_on = hold_on_end + MS(20);
    uint64_t vent_on_end = w_bounce(w, VDEC_LINE_VENT(0), vent_on, US(1500), 1);
    uint64_t vent_fall = w_pwm(w, VDEC_LINE_VENT(0), vent_on_end + MS(5), MS(40), 10000, 30);
    uint64_t vent_off = w_bounce(w, VDEC_LINE_VENT(0), vent_fall + US(50), US(1500), 0);
    uint64_t hold_fall = w_pwm(w, VDEC_LINE_HOLD(0), hold_on + MS(40), vent_off - hold_on, 2000, 50);
    uint64_t hold_off = w_bounce(w, VDEC_LINE_HOLD(0), hold_fall + US(100), US(1500), 0);
    w_sort(w);
    init(&d, 1);
    run(&d, w, hold_off + MS(10), STEP, false, &g_log);
    /* four changes in order, never FAULT; energising within [first edge, last bounce] + t_on,
     * releasing exactly t_off after the last bounce */
    CHECK(g_log.n[0] == 4);
    CHECK(g_log.c[0][0].s == VDEC_HOLD && g_log.c[0][0].at >= hold_on + T_ON &&
          g_log.c[0][0].at <= hold_on_end + T_ON);
    CHECK(g_log.c[0][1].s == VDEC_VENT && g_log.c[0][1].at >= vent_on + T_ON &&
          g_log.c[0][1].at <= vent_on_end + T_ON);
    CHECK(g_log.c[0][2].s == VDEC_HOLD && g_log.c[0][2].at == vent_off + T_OFF);
    CHECK(g_log.c[0][3].s == VDEC_FILL && g_log.c[0][3].at == hold_off + T_OFF);
    CHECK(vdec_fault_count(&d, 0) == 0);

    /* the result does not depend on how often the decoder is updated or how edges are fed:
     * 10 us, 1 ms and 5 ms updates, batched, give the same change ticks */
    const uint64_t steps[3] = {US(10), MS(1), MS(5)};
    for (int k = 0; k < 3; k++) {
        init(&d, 1);
        run(&d, w, hold_off + MS(10), steps[k], true, &g_log2);
        bool same = g_log2.n[0] == g_log.n[0];
        for (int i = 0; same && i < g_log.n[0]; i++) {
            same = g_log2.c[0][i].at == g_log.c[0][i].at && g_log2.c[0][i].s == g_log.c[0][i].s;
        }
        CHECK(same);
    }

    /* vdec_update evaluates only lines with an edge or a change due, and skips the update when
     * there are none: evaluating every line in every step gives the same changes, at the same
     * ticks, seen in the same steps */
    init(&d, 1);
    g_force_eval = true;
    run(&d, w, hold_off + MS(10), STEP, false, &g_log2);
    g_force_eval = false;
    CHECK(memcmp(&g_log, &g_log2, sizeof g_log) == 0);
}

static void test_four_valves(void)
{
    struct vdec d;
    struct wave *w = &g_w;
    w_clear(w);
    /* valve 0: hold; valve 1: hold then vent (chopped); valve 2: vent alone (FAULT);
     * valve 3: nothing at all. Interleaved edges on all lines. */
    const uint64_t a = T0 + MS(3) + 11, b = T0 + MS(4) + 22, c = T0 + MS(5) + 33;
    w_edge(w, VDEC_LINE_HOLD(0), a, 1);
    w_edge(w, VDEC_LINE_HOLD(0), a + MS(30), 0);
    w_edge(w, VDEC_LINE_HOLD(1), b, 1);
    w_edge(w, VDEC_LINE_HOLD(1), b + MS(60), 0);
    w_edge(w, VDEC_LINE_VENT(1), b + MS(10), 1);
    uint64_t v1_fall = w_pwm(w, VDEC_LINE_VENT(1), b + MS(15), MS(20), 20000, 20);
    w_edge(w, VDEC_LINE_VENT(2), c, 1);
    w_edge(w, VDEC_LINE_VENT(2), c + MS(7), 0);
    w_sort(w);
    init(&d, 4);
    run(&d, w, T0 + MS(100), STEP, false, &g_log);
    CHECK(g_log.n[0] == 2 && g_log.c[0][0].s == VDEC_HOLD && g_log.c[0][0].at == a + T_ON &&
          g_log.c[0][1].s == VDEC_FILL && g_log.c[0][1].at == a + MS(30) + T_OFF);
    CHECK(g_log.n[1] == 4 && g_log.c[1][0].s == VDEC_HOLD && g_log.c[1][0].at == b + T_ON &&
          g_log.c[1][1].s == VDEC_VENT && g_log.c[1][1].at == b + MS(10) + T_ON &&
          g_log.c[1][2].s == VDEC_HOLD && g_log.c[1][2].at == v1_fall + T_OFF &&
          g_log.c[1][3].s == VDEC_FILL && g_log.c[1][3].at == b + MS(60) + T_OFF);
    CHECK(g_log.n[2] == 2 && g_log.c[2][0].s == VDEC_FAULT && g_log.c[2][0].at == c + T_ON &&
          g_log.c[2][1].s == VDEC_FILL && g_log.c[2][1].at == c + MS(7) + T_OFF);
    CHECK(g_log.n[3] == 0 && vdec_state_of(&d, 3) == VDEC_FILL);
    /* evaluating every line in every step changes nothing (lines are evaluated selectively) */
    init(&d, 4);
    g_force_eval = true;
    run(&d, w, T0 + MS(100), STEP, false, &g_log2);
    g_force_eval = false;
    CHECK(memcmp(&g_log, &g_log2, sizeof g_log) == 0);
    /* the 2-valve default decoder has no lines 4..7 */
    init(&d, 2);
    CHECK(vdec_edge_in(&d, VDEC_LINE_HOLD(2), T0 + 1, 1) == VDEC_ERR_ARG);
}

static void test_long_silence_and_late_edges(void)
{
    struct vdec d;
    init(&d, 2);
    const uint64_t hour = (uint64_t)HZ * 3600u;
    /* lines never seen are low: FILL after any time */
    vdec_update(&d, T0 + hour);
    CHECK(vdec_state_of(&d, 0) == VDEC_FILL && !vdec_line_energised(&d, 0));
    /* a rising edge after an hour of silence: energised exactly t_on later */
    uint64_t t = T0 + hour + 5;
    vdec_edge_in(&d, VDEC_LINE_HOLD(0), t, 1);
    vdec_update(&d, t + T_ON);
    CHECK(vdec_state_of(&d, 0) == VDEC_HOLD && vdec_changed_at(&d, 0) == t + T_ON);
    /* held for ten hours without a single edge: still HOLD */
    vdec_update(&d, t + 10 * hour);
    CHECK(vdec_state_of(&d, 0) == VDEC_HOLD && vdec_change_count(&d, 0) == 1);
    /* an edge older than the last update (late delivery) is taken at the update's tick */
    uint64_t now = t + 10 * hour;
    CHECK(vdec_edge_in(&d, VDEC_LINE_HOLD(0), now - 1000, 0) == 0);
    CHECK(d.line[VDEC_LINE_HOLD(0)].late == 1);
    vdec_update(&d, now + T_OFF - 1);
    CHECK(vdec_state_of(&d, 0) == VDEC_HOLD);
    vdec_update(&d, now + T_OFF);
    CHECK(vdec_state_of(&d, 0) == VDEC_FILL && vdec_changed_at(&d, 0) == now + T_OFF);
    /* an update earlier than the last one changes nothing */
    vdec_update(&d, T0);
    CHECK(vdec_state_of(&d, 0) == VDEC_FILL && vdec_change_count(&d, 0) == 2);
}

/* The two decoders in the same state, field by field. */
static bool same_decoder(const struct vdec *a, const struct vdec *b)
{
    bool same = a->raw == b->raw && a->energised == b->energised &&
                a->reported == b->reported && a->updated == b->updated &&
                a->next_due == b->next_due;
    for (uint32_t i = 0; i < VDEC_MAX_LINES; i++) {
        const struct vdec_line *x = &a->line[i], *y = &b->line[i];
        same = same && x->since == y->since && x->at == y->at && x->need == y->need &&
               x->edges == y->edges && x->late == y->late &&
               a->changed_at[i] == b->changed_at[i];
    }
    for (uint32_t v = 0; v < VDEC_MAX_VALVES; v++) {
        const struct vdec_valve *x = &a->valve[v], *y = &b->valve[v];
        same = same && x->state == y->state && x->changed_at == y->changed_at &&
               x->changes == y->changes && x->faults == y->faults;
    }
    return same;
}

/* vdec_edge_current() against vdec_edge_in() on edges at or after the last update, as the
 * step hands them in (pins.c: stamped up to two steps ahead), in random order within a step
 * (so some are older than their line's last edge: `late`), on random lines including ones
 * beyond the valves (ignored by both). */
static void test_current(void)
{
    const uint64_t step = HZ / 10000u;
    struct vdec a, b;
    init(&a, 2u);
    init(&b, 2u);
    int differ = 0, late = 0;
    for (uint64_t now = T0; now < T0 + 20000u * step; now += step) {
        uint32_t n = rnd(0u, 3u);
        for (uint32_t k = 0; k < n; k++) {
            uint32_t line = rnd(0u, 5u);
            uint64_t tick = now + rnd(0u, (uint32_t)(2u * step));
            uint8_t level = (uint8_t)rnd(0u, 1u);
            late += line < 4u && tick < a.line[line].since;
            bool in = vdec_edge_in(&a, line, tick, level) == 0;
            CHECK(vdec_edge_current(&b, line, tick, level != 0u) == in);
        }
        vdec_update(&a, now + step);
        vdec_update(&b, now + step);
        differ += !same_decoder(&a, &b);
    }
    CHECK(differ == 0 && late > 0);
    CHECK(a.valve[0].changes > 0u && a.valve[1].changes > 0u);
}

/* Every test at one timer clock. */
static void run_at(uint32_t hz)
{
    HZ = hz;
    test_defaults();
    test_clean_latency();
    test_bounce();
    test_pwm_hold();
    test_fault();
    test_sequence();
    test_four_valves();
    test_long_silence_and_late_edges();
    test_current();
    test_reference();
    g_force_eval = true;
    test_reference();
    g_force_eval = false;
}

int main(void)
{
    static const uint32_t clocks[3] = {84000000u, 90000000u, 100000000u}; /* F405/7, F446, F411 */
    for (int k = 0; k < 3; k++) run_at(clocks[k]);
    /* every generated waveform fitted its buffer (none was silently cut short) */
    CHECK(!g_wave_overflow);
    return check_report("test_valve");
}
