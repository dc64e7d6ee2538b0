/* The virtual ASCU (firmware/vascu/vascu.h) against scripted wheels: each axle's peripheral speed
 * is a function of time (and, for the closed-loop scripts, of the unit's own valve lines, as a
 * wheel answers its brake), its tooth edges placed exactly where the wheel has turned a whole
 * tooth pitch (constant speed inside each 50 us slice), and the unit sees only those edges.
 * One block per rule of vascu.h; README.md lists which break of the code each block catches. */
#include <string.h>

#include "firmware/vascu/vascu.h"
#include "tests/check.h"

#define HZ 84000000u
#define TEETH 90u
#define DIAM 0.86f
#define SLICE 4200u /* ticks: 50 us */

enum script {
    ROLL,           /* every wheel with the train */
    SLIDE_FAST,     /* axle 1 slides to 40 % slip, re-adheres at 19 m/s^2 (good rail) */
    SLIDE_SLOW,     /* the same, re-adhering at 3 m/s^2 (mu 0.02 on a released wheelset) */
    NEVER,          /* axle 1 slides (25 m/s^2) to half the train's speed from 1 s, stays */
    SILENT,         /* axle 1's sensor gives no edge from 1 s (open circuit) */
    HIGH,           /* axle 1's sensor reads 25 % high (125 teeth for 100) */
    SMALL,          /* axle 1's wheel 10 % smaller than the unit assumes: reads 11 % high */
    ALL_SLIDE,      /* every axle at 80 % of the train from 1 s, re-adhering only while vented */
    ONSET,          /* every axle 0.65 m/s^2 faster than the train, alike, until 1 s (the common
                       slide onset: 0.9 m/s^2 against 0.25), then as ALL_SLIDE */
    ONSET_ROLL,     /* as ONSET until t2, then every wheel rolls with the train */
    CREEP,          /* from 1 s axle 1's slip speed grows 1 m/s per s while its valve fills,
                       shrinks 2 m/s per s while held (the wheel below its adhesion peak) */
    FLICKER,        /* axle 1 slides at 25 m/s^2, then decelerates 3 m/s^2 more, recovers */
    PULSED,         /* axle 1 slides whenever its valve fills, re-adheres while vented */
    STEP10,         /* axle 1 falls behind the train (1 m/s^2 more) to 10 % slip from 1 s */
    HOVER,          /* from 1 s axle 1's slip speed grows 2 m/s per s while its valve fills
                       (the wheel 2 m/s^2 behind the train: over the lap criteria, under the
                       vent criteria), shrinks 2 m/s per s while vented, holds while held */
    BLIND           /* axle 1 slides and re-adheres as SLIDE_FAST (the pressure memory), every
                       wheel rolls after; axle `silent`'s sensor gives no edge from 3 s */
};

struct wheel {
    double dist;     /* m turned since the last edge */
    uint64_t t;      /* level */
    double v;        /* closed-loop scripts: the wheel's own speed, m/s */
};

struct run {
    struct vascu u;
    struct wheel w[VASCU_AXLES];
    uint64_t now;
    double v0, a;    /* the train: v0 - a t */
    double t2, a2;   /* from t2 the train decelerates at a2 */
    double t0;       /* NEVER: the slide begins */
    uint32_t silent; /* BLIND: the axle whose sensor goes open */
};

static double train_v(const struct run *r, double t)
{
    double v = t < r->t2 ? r->v0 - r->a * t : r->v0 - r->a * r->t2 - r->a2 * (t - r->t2);
    return v > 0.0 ? v : 0.0;
}

/* From 1 s a slide at 30 m/s^2 down to 40 % slip, stalled there until 1.7 s, then the wheel
 * re-adheres, re-accelerating at `reaccel` until back at the train's speed. */
static double slide_recover_v(const struct run *r, double t, double reaccel)
{
    const double vt = train_v(r, t);
    if (t < 1.0) return vt;
    if (t < 1.7) {
        double v = vt - 30.0 * (t - 1.0);
        return v > 0.6 * vt ? v : 0.6 * vt;
    }
    double v = 0.6 * train_v(r, 1.7) + reaccel * (t - 1.7);
    return v < vt ? v : vt;
}

/* A wheel that answers its valve: decelerates at `down` while the valve fills (no coil),
 * keeps its slip while held, re-accelerates at `up` while vented; between floor x vt and vt. */
static double answer(struct run *r, uint32_t i, double t, double dt, double down, double up,
                     double floor)
{
    const double vt = train_v(r, t);
    const uint32_t k = i / (VASCU_AXLES / r->u.cfg.valves);
    struct wheel *w = &r->w[i];
    if (!r->u.hold_line[k]) {
        w->v -= down * dt;
    } else if (r->u.vent_line[k]) {
        w->v += up * dt;
    } else {
        w->v -= (t < r->t2 ? r->a : r->a2) * dt;
    }
    if (w->v > vt) w->v = vt;
    if (w->v < floor * vt) w->v = floor * vt;
    return w->v;
}

/* Axle i's peripheral speed (what its wheel does) and the speed its sensor says (gain). */
static double axle_v(struct run *r, enum script sc, uint32_t i, double t, double dt,
                     double *gain)
{
    const double vt = train_v(r, t);
    *gain = 1.0;
    if (sc == ONSET_ROLL && t >= r->t2) return r->w[i].v = vt;
    if (sc == ALL_SLIDE || sc == ONSET || sc == ONSET_ROLL) {
        if (t < 1.0) return r->w[i].v = vt - (sc == ONSET ? 0.65 * t : 0.0);
        return answer(r, i, t, dt, 20.0, 10.0, 0.8);
    }
    if (i != 0) return vt;
    switch (sc) {
    case SLIDE_FAST:
    case BLIND: return slide_recover_v(r, t, 19.0);
    case SLIDE_SLOW: return slide_recover_v(r, t, 3.0);
    case NEVER: {
        double v = vt - 25.0 * (t > r->t0 ? t - r->t0 : 0.0);
        return v > 0.5 * vt ? v : 0.5 * vt;
    }
    case HIGH: *gain = 1.25; return vt;
    case SMALL: *gain = 1.0 / 0.9; return vt; /* turns 1/0.9 times faster than the unit thinks */
    case CREEP:
    case HOVER: {
        struct wheel *w = &r->w[0]; /* w->v: the slip speed here */
        if (t < 1.0) {
            w->v = 0.0;
        } else if (sc == HOVER) {
            w->v += (!r->u.hold_line[0] ? 2.0 : r->u.vent_line[0] ? -2.0 : 0.0) * dt;
        } else {
            w->v += (!r->u.hold_line[0] ? 1.0 : r->u.vent_line[0] ? -5.0 : -2.0) * dt;
            w->v = w->v > 0.0 ? w->v : 0.0;
        }
        return vt - w->v;
    }
    case FLICKER: {
        if (t < 1.0) return vt;
        double v1 = vt - 25.0 * (t - 1.0) + 1.0 * (t - 1.0); /* wheel decel 25 m/s^2 */
        if (t < 1.15) return v1;
        double v15 = train_v(r, 1.15) - 24.0 * 0.15;
        if (t < 1.5) return v15 - 3.0 * (t - 1.15);    /* still decelerating at 3 m/s^2 */
        double v = v15 - 3.0 * 0.35 + 10.0 * (t - 1.5);
        return v < vt ? v : vt;
    }
    case PULSED:
        if (t < 1.0) return r->w[i].v = vt;
        return answer(r, i, t, dt, 30.0, 15.0, 0.5);
    case STEP10: {
        double v = vt - 1.0 * (t > 1.0 ? t - 1.0 : 0.0);
        return v > 0.9 * vt ? v : 0.9 * vt;
    }
    default: return vt;
    }
}

static void run_init(struct run *r, double v0, double a, uint32_t variant)
{
    struct vascu_config c;
    vascu_default_config(&c, HZ, TEETH, DIAM, 2);
    vascu_variant(&c, variant);
    vascu_init(&r->u, &c, (float)v0);
    memset(r->w, 0, sizeof r->w);
    r->silent = VASCU_AXLES;
    r->now = 0;
    r->v0 = v0;
    r->a = a;
    r->t2 = 1e9;
    r->a2 = a;
    r->t0 = 1.0;
    for (uint32_t i = 0; i < VASCU_AXLES; i++) r->w[i].v = v0;
}

/* One slice: every edge the sensors make in it, then the unit's cycles due. */
static void slice(struct run *r, enum script sc)
{
    const double pitch = 3.14159265358979 * (double)DIAM / (double)TEETH / 2.0; /* a half tooth */
    const double t = (double)r->now / HZ;
    const double dt = (double)SLICE / HZ;
    for (uint32_t i = 0; i < VASCU_AXLES; i++) {
        double gain;
        double v = axle_v(r, sc, i, t, dt, &gain) * gain; /* the speed the sensor's teeth say */
        if ((i == 0 && sc == SILENT && t >= 1.0) || (sc == BLIND && i == r->silent && t >= 3.0)) {
            continue; /* open circuit: no edges */
        }
        struct wheel *w = &r->w[i];
        double left = dt;
        double at = 0.0;
        while (v > 0.0 && w->dist + v * left >= pitch) {
            double d = (pitch - w->dist) / v;
            at += d;
            left -= d;
            w->dist = 0.0;
            w->t ^= 1u; /* alternate levels: every second half tooth is a rising edge */
            if (w->t & 1u) vascu_pulse(&r->u, i, r->now + (uint64_t)(at * HZ));
        }
        w->dist += v * left;
    }
    r->now += SLICE;
    (void)vascu_update(&r->u, r->now);
}

static int lines(const struct vascu *u, uint32_t k) { return u->hold_line[k] + 2 * u->vent_line[k]; }

static double secs(uint64_t ticks) { return (double)ticks / HZ; }

int main(void)
{
    struct run r;

    /* 1. Rolling wheels on a train braking at 1 m/s^2: no coil energised, ever; the reference
     * is the train's speed; the learned deceleration is the train's. */
    run_init(&r, 30.0, 1.0, VASCU_REF);
    int any = 0;
    while (r.now < 5u * HZ) {
        slice(&r, ROLL);
        any |= lines(&r.u, 0) | lines(&r.u, 1);
    }
    printf("rolling: v_ref %.3f m/s (train %.3f), learned deceleration %.3f m/s^2\n",
           (double)r.u.v_ref, train_v(&r, 5.0), (double)r.u.a_learn);
    CHECK(!any && r.u.vent_cycles[0] == 0 && r.u.watchdog_trips == 0 && r.u.sensor_faults == 0);
    CHECK_NEAR(r.u.v_ref, train_v(&r, 5.0), 0.05);
    CHECK_NEAR(r.u.a_learn, 1.0, 0.1);   /* filtered speed differences: 10 % */

    /* 2. Every axle slides (80 % of the train) from 1 s and re-adheres only while vented: the
     * reference falls at the learned bound (1.25 x 1 + 0.2 m/s^2), not at 1.6; after 1 s with
     * no wheel near it a bogie is vented until its wheels roll free, and the reference is
     * re-measured on them; at 6 s it is within 3 % of the train. The old fixed slope loses
     * the train: more than 8 % low. */
    double err[2];
    for (int fixed = 0; fixed < 2; fixed++) {
        run_init(&r, 30.0, 1.0, fixed ? VASCU_FIXED_SLOPE : VASCU_REF);
        while (r.now < 6u * HZ) slice(&r, ALL_SLIDE);
        err[fixed] = ((double)r.u.v_ref - train_v(&r, 6.0)) / train_v(&r, 6.0);
        printf("every axle sliding, %s: v_ref %.2f m/s against the train's %.2f (%+.1f %%), "
               "%u re-measurements\n", fixed ? "fixed 1.6 m/s^2" : "reference",
               (double)r.u.v_ref, train_v(&r, 6.0), 100.0 * err[fixed], (unsigned)r.u.remeasures);
        if (!fixed) CHECK(r.u.remeasures >= 1u && r.u.a_bound < 1.5f);
    }
    CHECK(err[0] > -0.03 && err[0] < 0.03);
    CHECK(err[1] < -0.08);

    /* 2b. The same at the end of a stop, 16 km/h falling at 0.25 m/s^2 (below sensor_v_min):
     * a released wheel coming back to the reference does not confirm it, only a valve in fill
     * for hold_wait with its wheels at it; the re-measurement runs down to v_min and lasts at
     * least the cylinder's vent time constant; from 2 s to 6 s the reference is never more than
     * 12.5 % below the train (between re-measurements it falls on its bound, 0.575 m/s^2 for the
     * train's 0.25), at least three re-measurements, after each within 3 % of the train. */
    run_init(&r, 4.5, 0.25, VASCU_REF);
    {
        double worst = 0.0, after = 0.0;
        int32_t was = 0;
        while (r.now < 6u * HZ) {
            slice(&r, ALL_SLIDE);
            const double t = secs(r.now), e = ((double)r.u.v_ref - train_v(&r, t)) / train_v(&r, t);
            if (t >= 2.0 && e < worst) worst = e;
            if (was && !r.u.remeasure && (e < 0.0 ? -e : e) > after) after = e < 0.0 ? -e : e;
            was = r.u.remeasure;
        }
        printf("every axle sliding at low speed: %u re-measurements, v_ref at most %.1f %% below "
               "the train from 2 s, within %.1f %% of it after each re-measurement\n",
               (unsigned)r.u.remeasures, -100.0 * worst, 100.0 * after);
        CHECK(r.u.remeasures >= 3u);
        CHECK(worst > -0.125);
        CHECK(after < 0.03);
    }

    /* 2c. The same after a common slide onset: until 1 s every wheel decelerates alike at
     * 0.9 m/s^2 with the train at 0.25 from 21.6 km/h (a_learn learns the onset, as 03's 0.88
     * against 0.22), then every axle slides. Each re-measurement ends on a true speed point; the slope between
     * two (or from the last point the wheels rolled alike) is the train's mean deceleration and
     * lowers the fall bound: from 4 s to 9 s the reference is never more than 10 % below the
     * train; on the learned onset alone it falls to more than 15 % below. */
    run_init(&r, 6.0, 0.25, VASCU_REF);
    {
        double worst = 0.0;
        float learned = 0.0f;
        while (r.now < 9u * HZ) {
            slice(&r, ONSET);
            const double t = secs(r.now), e = ((double)r.u.v_ref - train_v(&r, t)) / train_v(&r, t);
            if (t >= 4.0 && e < worst) worst = e;
            if (r.now == HZ) learned = r.u.a_learn;
        }
        printf("every axle sliding after a common onset: learned %.2f m/s^2 at 1 s, measured "
               "between true points %.2f m/s^2, v_ref at most %.1f %% below the train from 4 s, "
               "%u re-measurements\n", (double)learned, (double)r.u.a_meas, -100.0 * worst,
               (unsigned)r.u.remeasures);
        CHECK(learned > 0.6f);
        CHECK(r.u.a_meas > 0.1f && r.u.a_meas < 0.4f);
        CHECK(worst > -0.10);
    }

    /* 2d. The same at 72 km/h, the adhesion back at 6 s: every wheel rolls with the train,
     * which now brakes at 1 m/s^2. After rolling alike for 1 s the slope is forgotten (a_learn
     * is the train's again): no valve vents from 7.5 s, the reference within 3 % of the train at
     * 10 s. Kept, the bound (about 0.5 m/s^2) leaves the reference above the braked wheels. */
    run_init(&r, 20.0, 0.25, VASCU_REF);
    r.t2 = 6.0;
    r.a2 = 1.0;
    {
        int vents = 0;
        float meas = -1.0f;
        while (r.now < 10u * HZ) {
            slice(&r, ONSET_ROLL);
            if (r.now == 6u * HZ) meas = r.u.a_meas;
            if (secs(r.now) >= 7.5) vents |= r.u.vent_line[0] | r.u.vent_line[1];
        }
        const double e = ((double)r.u.v_ref - train_v(&r, 10.0)) / train_v(&r, 10.0);
        printf("adhesion back at 6 s (train at 1 m/s^2): a_meas %.2f m/s^2 at 6 s, %.2f at 10 s, "
               "a_learn %.2f, v_ref %+.1f %% of the train at 10 s, %s from 7.5 s\n", (double)meas,
               (double)r.u.a_meas, (double)r.u.a_learn, 100.0 * e, vents ? "vents" : "no vent");
        CHECK(meas > 0.0f);
        CHECK(r.u.a_meas < 0.0f && !vents);
        CHECK(e > -0.03 && e < 0.03);
    }

    /* 2e. The mirror of 2c: a_learn learned low, the train then faster. The train brakes at
     * 0.3 m/s^2 from 108 km/h until 1 s (a_learn learns 0.3), then at 1 m/s^2 while every axle
     * slides (as ALL_SLIDE), so a_learn learns no more (05's 0.04 / 0.12 patches: a_learn kept
     * its start value, the train 0.5 m/s^2 on average, 0.9 on the 0.12 patches). The slope
     * between true points (a_meas) is newer than a_learn and is the bound's, higher or lower:
     * from 4 s to 9 s the reference is never more than 3 % above the train. On a_learn alone
     * (a_meas only where lower) the bound stays 0.575 m/s^2 and the reference runs above. */
    run_init(&r, 30.0, 0.3, VASCU_REF);
    r.t2 = 1.0;
    r.a2 = 1.0;
    {
        double high = 0.0;
        while (r.now < 9u * HZ) {
            slice(&r, ALL_SLIDE);
            const double t = secs(r.now), e = ((double)r.u.v_ref - train_v(&r, t)) / train_v(&r, t);
            if (t >= 4.0 && e > high) high = e;
        }
        printf("every axle sliding, the train from 0.3 to 1 m/s^2 at 1 s: a_learn %.2f, a_meas "
               "%.2f, bound %.2f m/s^2, v_ref at most %.1f %% above the train from 4 s, "
               "%u re-measurements\n", (double)r.u.a_learn, (double)r.u.a_meas,
               (double)r.u.a_bound, 100.0 * high, (unsigned)r.u.remeasures);
        CHECK(r.u.a_learn < 0.5f);
        CHECK(r.u.a_meas > 0.7f && r.u.a_bound > 1.0f);
        CHECK(high < 0.03);
    }

    /* 3. A slide that recovers: vent within 50 ms of its start, held once the wheel
     * re-accelerates (before it is back), re-applied (a first fill toward the pressure
     * memory, then pulse-and-pause stages) and back to fill; the other bogie's valve never
     * moves; stages in under half the time where the wheel re-accelerated faster than
     * accel_fast (good rail) than where it came back slowly. */
    double reapply_s[2] = {0.0, 0.0};
    for (int fast = 0; fast < 2; fast++) {
        const enum script sc = fast ? SLIDE_FAST : SLIDE_SLOW;
        run_init(&r, 30.0, 1.0, VASCU_REF);
        uint64_t t_vent = 0, t_hold = 0, t_reapply = 0, t_stages = 0, t_fill = 0;
        int toggles = 0, prev = 0, other = 0;
        float pmem = 0.0f;
        while (r.now < 6u * HZ) {
            slice(&r, sc);
            int l = lines(&r.u, 0);
            if (!t_vent && l == 3) t_vent = r.now, pmem = r.u.p_mem[0];
            if (t_vent && !t_hold && l == 1) t_hold = r.now;
            if (t_hold && !t_reapply && r.u.state[0] == VASCU_REAPPLY) t_reapply = r.now;
            if (t_reapply && !t_stages && r.u.stage[0] == 1u) t_stages = r.now;
            if (t_hold && !t_fill && r.u.state[0] == VASCU_REAPPLY && l != prev) toggles++;
            if (t_reapply && !t_fill && r.u.state[0] == VASCU_FILL) t_fill = r.now;
            prev = l;
            other |= lines(&r.u, 1);
        }
        double tv = secs(t_vent), th = secs(t_hold), tf = secs(t_fill);
        reapply_s[fast] = secs(t_fill - t_stages);
        printf("slide at 1.000 s, re-adhering at %s: vent %.3f s (memory %.2f of the demand), "
               "hold %.3f s, reapply %.3f s, stages %.3f s, fill %.3f s, %d reapply switchings\n",
               fast ? "19 m/s^2" : "3 m/s^2", tv, (double)pmem, th, secs(t_reapply),
               secs(t_stages), tf, toggles);
        CHECK(t_vent && tv < 1.05 && pmem > 0.5f);
        CHECK(t_hold && th > 1.7 && th < 1.8 + (fast ? 0.0 : 0.3)); /* re-acceleration from 1.7 s */
        CHECK(toggles >= 2 * 6 - 1); /* six stages of fill pulse and hold after the first fill */
        CHECK(t_reapply && t_stages > t_reapply && t_fill && r.u.fast[0] == fast);
        CHECK(r.u.vent_cycles[0] == 1 && r.u.watchdog_trips == 0 && !other);
    }
    CHECK(reapply_s[1] < 0.6 * reapply_s[0]);

    /* 4. No vent/hold flicker: while the slid wheel still decelerates (3 m/s^2) the valve
     * stays in vent; it holds only once the wheel re-accelerates, and does not vent again. */
    run_init(&r, 30.0, 1.0, VASCU_REF);
    uint64_t t_v = 0, t_h = 0, revent = 0;
    while (r.now < 3u * HZ) {
        slice(&r, FLICKER);
        int l = lines(&r.u, 0);
        if (!t_v && l == 3) t_v = r.now;
        if (t_v && !t_h && l == 1) t_h = r.now;
        if (t_h && !revent && l == 3) revent = r.now;
    }
    printf("flicker script: vent %.3f s, hold %.3f s (the wheel re-accelerates from 1.500 s), "
           "vent again %.3f s\n", secs(t_v), secs(t_h), secs(revent));
    CHECK(t_v && t_h && secs(t_h) > 1.5 && !revent);

    /* 5. Fill-to-hold: a slip speed growing slowly (1 m/s per s, the wheel decelerating 1 m/s^2
     * more than the train) stops the filling (hold coil only) at the lap threshold, well
     * before the vent threshold; the valve never vents and goes back to fill as the wheel
     * comes back. */
    run_init(&r, 30.0, 1.0, VASCU_REF);
    uint64_t t_lap = 0, t_back = 0;
    int vented = 0;
    while (r.now < 4u * HZ) {
        slice(&r, CREEP);
        if (!t_lap && r.u.state[0] == VASCU_LAP && lines(&r.u, 0) == 1) t_lap = r.now;
        if (t_lap && !t_back && r.u.state[0] == VASCU_FILL) t_back = r.now;
        vented |= lines(&r.u, 0) == 3;
    }
    printf("creeping slip: lap (hold coil) at %.3f s (slip speed %.2f m/s), fill again %.3f s\n",
           secs(t_lap), secs(t_lap) - 1.0, secs(t_back));
    CHECK(t_lap && secs(t_lap) > 2.2 && secs(t_lap) < 2.6 && t_back && !vented);

    /* 6. Speed-dependent thresholds with a minimum slip speed: a wheel 10 % below the train
     * vents at 30 m/s (3 m/s over 0.5 + 8 % = 2.9 m/s), not at 3 m/s (0.3 m/s under 0.74). */
    for (int slow = 0; slow < 2; slow++) {
        run_init(&r, slow ? 3.0 : 30.0, 0.0, VASCU_REF);
        int v3 = 0;
        while (r.now < 6u * HZ) {
            slice(&r, STEP10);
            v3 |= lines(&r.u, 0) == 3;
        }
        printf("10 %% slip at %s m/s: %s\n", slow ? "3" : "30", v3 ? "vents" : "no vent");
        CHECK(v3 == !slow);
    }

    /* 7. Safety timer: a wheel that never re-adheres is released until the timer trips 4 s
     * after it left fill; the brake is latched in fill for 1 s; then WSP control again:
     * it vents again and trips again 4 s later. */
    run_init(&r, 30.0, 1.0, VASCU_REF);
    uint64_t trip1 = 0, revent2 = 0, trip2 = 0;
    int restore_clean = 1;
    while (r.now < 12u * HZ) {
        slice(&r, NEVER);
        if (!trip1 && r.u.watchdog_trips == 1) trip1 = r.now;
        if (trip1 && !revent2) {
            if (r.now - trip1 < HZ - 2u * SLICE && lines(&r.u, 0) != 0) restore_clean = 0;
            if (lines(&r.u, 0) == 3) revent2 = r.now;
        }
        if (!trip2 && r.u.watchdog_trips == 2) trip2 = r.now;
    }
    double t1 = secs(trip1), tr = secs(revent2), t2 = secs(trip2);
    printf("never re-adheres from 1.000 s: trip %.3f s, vents again %.3f s, trip %.3f s\n", t1,
           tr, t2);
    CHECK(trip1 && t1 > 4.9 && t1 < 5.1);
    CHECK(restore_clean);
    CHECK(revent2 && tr - t1 > 0.99 && tr - t1 < 1.1);
    CHECK(trip2 && t2 - tr > 3.9 && t2 - tr < 4.2);

    /* 7b. The pressure memory after a trip: the wheel slides at 0.4 s (the estimate about half
     * the demand) and never re-adheres; the trip's latched fill takes the brake to about 0.8
     * of the demand, where the wheel slides again. That slide leaves the memory at the one
     * before the trip (it may only lower it): the next first fill goes to 0.8 of that, not of
     * the latched fill's pressure. */
    run_init(&r, 30.0, 1.0, VASCU_REF);
    r.t0 = 0.4;
    {
        float before = 0.0f, after = 0.0f, at_revent = 0.0f;
        uint64_t trip = 0, rev = 0;
        while (r.now < 7u * HZ) {
            slice(&r, NEVER);
            if (!trip && r.u.watchdog_trips == 1u) trip = r.now, before = r.u.p_mem[0];
            if (trip && !rev && lines(&r.u, 0) == 3) {
                rev = r.now;
                at_revent = r.u.p_est[0];
                after = r.u.p_mem[0];
            }
        }
        printf("slide at 0.4 s, trip %.3f s: memory %.3f before it, %.3f after the slide at "
               "%.3f s (estimate %.3f there)\n", secs(trip), (double)before, (double)after,
               secs(rev), (double)at_revent);
        CHECK(trip && rev && before > 0.3f && at_revent > before + 0.2f);
        CHECK(after <= before + 1e-6f);
    }

    /* 8. Only a fill long enough to be a re-application resets the timer: a wheel that slides
     * again at every fill gives short fills (under 0.1 s: even the unit's own 0.1 s
     * re-application 3 s into the release is cut short by the slide) between releases; the
     * timer counts through them and trips, restoring the brake. A timer reset by every fill
     * never counts past one release and never trips. */
    float top[2] = {0.0f, 0.0f};
    uint32_t trips[2] = {0u, 0u};
    for (int v = 0; v < 2; v++) {
        run_init(&r, 30.0, 1.0, v ? VASCU_TIMER_RESET : VASCU_REF);
        while (r.now < 10u * HZ) {
            slice(&r, PULSED);
            top[v] = r.u.out_s[0] > top[v] ? r.u.out_s[0] : top[v];
        }
        printf("slides at every fill, %s: longest count of the safety timer %.2f s, %u trips, "
               "%u dumps\n", v ? "timer reset by every fill" : "reference", (double)top[v],
               (unsigned)r.u.watchdog_trips, (unsigned)r.u.vent_cycles[0]);
        CHECK(r.u.vent_cycles[0] >= 5u);
        trips[v] = r.u.watchdog_trips;
    }
    CHECK(top[0] > 3.9f && trips[0] >= 1u && top[1] < 1.5f && trips[1] == 0u);

    /* 9. Plausibility: axle 1's sensor goes silent at 1 s (open circuit): its reading falls
     * faster than a wheelset can, it is not used and the sensor fails within 20 ms; valve 1
     * follows axle 2 (rolling): never vents. */
    run_init(&r, 30.0, 1.0, VASCU_REF);
    uint64_t t_fail = 0;
    int v1 = 0;
    while (r.now < 4u * HZ) {
        slice(&r, SILENT);
        if (!t_fail && r.u.sensor_faults == 1) t_fail = r.now;
        v1 |= lines(&r.u, 0) == 3;
    }
    printf("sensor silent from 1.000 s: failed at %.3f s (why %u), valve 1 state %d\n",
           secs(t_fail), (unsigned)r.u.fail_why[0], (int)r.u.state[0]);
    CHECK(t_fail && secs(t_fail) > 1.0 && secs(t_fail) < 1.03 && r.u.fail_why[0] == 1u);
    CHECK(r.u.failed[0] && r.u.sensor_faults == 1 && !v1 && r.u.state[0] == VASCU_FILL);

    /* 10. Cross-axle comparison: axle 1's sensor reads 25 % high from the start: out of the
     * calibration range of the others, failed within 0.3 s; the reference stays the train's
     * and no valve vents (the others would read 20 % slip against it). */
    run_init(&r, 30.0, 1.0, VASCU_REF);
    any = 0;
    t_fail = 0;
    while (r.now < 5u * HZ) {
        slice(&r, HIGH);
        if (!t_fail && r.u.sensor_faults == 1) t_fail = r.now;
        any |= lines(&r.u, 0) | lines(&r.u, 1);
    }
    printf("sensor 25 %% high: failed at %.3f s (why %u), v_ref %.3f m/s (train %.3f)\n",
           secs(t_fail), (unsigned)r.u.fail_why[0], (double)r.u.v_ref, train_v(&r, 5.0));
    CHECK(t_fail && secs(t_fail) < 0.3 && r.u.fail_why[0] == 2u && !any);
    CHECK_NEAR(r.u.v_ref, train_v(&r, 5.0), 0.05);

    /* 11. Diameter calibration: a wheel 10 % smaller (reads 11 % high: every other axle
     * would show 10 % slip against it) is calibrated within the brake's dead time: no
     * release, ever; its factor 1/0.9, the sensor not failed. */
    run_init(&r, 30.0, 1.0, VASCU_REF);
    any = 0;
    while (r.now < 5u * HZ) {
        slice(&r, SMALL);
        any |= lines(&r.u, 0) | lines(&r.u, 1);
    }
    printf("wheel 10 %% small: calibration factor %.4f, sensor faults %u, coils %s\n",
           (double)r.u.cal[0], (unsigned)r.u.sensor_faults, any ? "energised" : "never");
    CHECK(!any && r.u.sensor_faults == 0);
    CHECK_NEAR(r.u.cal[0], 1.0 / 0.9, 0.005);

    /* 13. Degraded mode of a valve blind to its bogie's trailing axle (per-bogie valves):
     * axle 1 slides at 1 s (the pressure memory), every wheel rolls from 2 s, axle 2's sensor
     * opens at 3 s. The valve, which would fill to the demand on axle 1's rolling alone, is
     * vented to blind_free of its limit (blind_cap of the memory) and then kept at most at the
     * limit (+ blind_band) to 10 s: the probe's 0.1 s fill every 3 s resets the safety timer,
     * which never trips. Blind to its leading axle (axle 1 open, axle 2 seen) the valve
     * fills to the demand: the seen trailing wheel is the lighter one and slides first. */
    for (uint32_t lead = 0; lead < 2; lead++) {
        run_init(&r, 30.0, 0.5, VASCU_REF);
        r.silent = lead ? 0u : 1u;
        float mem = 0.0f, low = 1.0f, high = 0.0f;
        uint32_t probes = 0;
        int was_fill = 0;
        while (r.now < 10u * HZ) {
            slice(&r, BLIND);
            const double t = secs(r.now);
            if (t < 3.0) mem = r.u.p_mem[0];
            if (t > 3.0 && t < 4.0 && r.u.p_est[0] < low) low = r.u.p_est[0];
            if (t > 4.0 && r.u.p_est[0] > high) high = r.u.p_est[0];
            const int fill = !r.u.hold_line[0];
            probes += t > 4.0 && fill && !was_fill;
            was_fill = fill;
        }
        const float cap = r.u.cfg.blind_cap * mem;
        printf("valve blind to its %s axle from 3 s: memory %.3f, limit %.3f, lowest %.3f in "
               "3-4 s, highest %.3f after 4 s, %u fills after 4 s, %u trips, sensor %u failed\n",
               lead ? "leading" : "trailing", (double)mem, (double)cap, (double)low,
               (double)high, (unsigned)probes, (unsigned)r.u.watchdog_trips,
               (unsigned)r.u.failed[r.silent]);
        CHECK(mem > 0.5f && r.u.failed[r.silent] && r.u.sensor_faults == 1u);
        if (!lead) {
            CHECK(low <= r.u.cfg.blind_free * cap + 0.01f);
            /* at most the limit and the rise of one probe fill (0.1 s at tau_fill from it) */
            const float probe = (1.0f - cap) * r.u.cfg.t_fill_reset_s / r.u.cfg.tau_fill_s;
            CHECK(high <= cap + probe + 0.01f && high > 0.8f * cap);
            CHECK(probes >= 2u && r.u.watchdog_trips == 0u);
        } else {
            CHECK(high > 0.95f && r.u.watchdog_trips == 0u);
        }
    }

    /* 14. A re-measurement vents the valve with the fastest wheel, but not one whose safety
     * timer would trip during it (out of fill for more than t_release_max - t_remeasure_max_s)
     * while another valve has the time: every axle sliding for 20 s from 30 m/s. */
    run_init(&r, 30.0, 1.0, VASCU_REF);
    {
        uint32_t starts = 0, bad = 0, mattered = 0;
        while (r.now < 20u * HZ) {
            float out[VASCU_VALVES];
            float vfast[VASCU_VALVES];
            for (uint32_t k = 0; k < 2; k++) {
                out[k] = r.u.out_s[k];
                vfast[k] = r.u.v[2 * k] > r.u.v[2 * k + 1] ? r.u.v[2 * k] : r.u.v[2 * k + 1];
            }
            const int32_t was = r.u.remeasure;
            slice(&r, ALL_SLIDE);
            if (was || !r.u.remeasure) continue;
            const uint32_t k = (uint32_t)r.u.remeasure - 1u, o = k ^ 1u;
            const float lim = r.u.cfg.t_release_max - r.u.cfg.t_remeasure_max_s;
            starts++;
            bad += out[k] + 0.01f > lim && out[o] + 0.01f < lim;
            mattered += vfast[o] > vfast[k];
        }
        printf("every axle sliding for 20 s: %u re-measurements, %u on a valve without the time "
               "while the other had it, %u on the slower valve (the faster had no time), %u "
               "trips\n", (unsigned)starts, (unsigned)bad, (unsigned)mattered,
               (unsigned)r.u.watchdog_trips);
        CHECK(starts >= 5u && bad == 0u);
    }

    /* 15. The probe's fill resets the timer unless the wheel slides: a wheel that hovers
     * between the fill and the lap thresholds (slip grows 2 m/s per s in fill: over the lap
     * criteria, under the vent criteria) is never re-applied by the control; the probe 3 s
     * into the release fills for t_fill_reset_s (the lap criteria do not cut it short) and
     * resets the timer: no trip in 12 s. Cut short by the lap criteria, it refires every other
     * cycle (5 ms fills that reset nothing but raise the pressure) and the timer trips. */
    run_init(&r, 30.0, 1.0, VASCU_REF);
    {
        double longest = 0.0, run = 0.0;
        uint32_t probes = 0;
        int was_fill = 1;
        while (r.now < 12u * HZ) {
            slice(&r, HOVER);
            const int fill = !r.u.hold_line[0];
            if (secs(r.now) > 1.5 && fill && !was_fill) probes++;
            run = fill ? run + (double)SLICE / HZ : 0.0;
            const int ctl = r.u.state[0] != VASCU_FILL && r.u.state[0] != VASCU_RESTORE;
            if (secs(r.now) > 1.5 && ctl && run > longest) longest = run;
            was_fill = fill;
        }
        printf("wheel hovering over the lap threshold for 11 s: %u fills, longest %.3f s, "
               "%u trips, %u dumps\n", (unsigned)probes, longest, (unsigned)r.u.watchdog_trips,
               (unsigned)r.u.vent_cycles[0]);
        CHECK(r.u.vent_cycles[0] >= 2u && probes >= 3u && probes < 20u);
        CHECK(longest >= 0.099 && r.u.watchdog_trips == 0u);
    }

    /* 16. The speed's span, kept from reading to reading, is at every control cycle the walk
     * back from the newest edge over the ring (the fewest periods that span speed_window_s,
     * at most the ring's 31): periods drifting from 10k ticks (31 periods in the 20 ms
     * window, the ring's limit) to 3M (one), jittered in whole 10k ticks (spans of exactly
     * the window), with sudden steps both ways, gaps, edges at or before the last (ignored),
     * the edge count past its saturation, and from none to over a ring's worth of edges
     * between two cycles. */
    {
        static struct vascu s;
        struct vascu_config sc;
        vascu_default_config(&sc, HZ, TEETH, DIAM, 2);
        vascu_init(&s, &sc, 30.0f);
        uint32_t lcg = 12345u, bad = 0u, checked = 0u, exact = 0u, most = 0u, quiet = 0u;
        uint32_t seen_k[VASCU_RING] = {0}, since[VASCU_AXLES] = {0};
        uint64_t t[VASCU_AXLES] = {0};
        double period = 10000.0;
        for (uint32_t e = 0; e < 40000u; e++) {
            lcg = lcg * 1664525u + 1013904223u;
            const uint32_t a = (lcg >> 8) % VASCU_AXLES, roll = (lcg >> 12) % 1000u;
            period *= roll < 500u ? 1.01 : 0.99;            /* drift */
            if (roll < 5u) period *= 8.0;                   /* a sudden step down in speed */
            if (roll >= 995u) period /= 8.0;                /* and up */
            period = period < 10000.0 ? 10000.0 : (period > 3e6 ? 3e6 : period);
            /* whole 10k ticks: spans of exactly the window (168 of them) come often */
            uint64_t dt = 10000u * (uint64_t)(period * (0.9 + 0.2 * ((lcg >> 20) % 256u) / 255.0)
                                              / 10000.0 + 0.5);
            if (roll >= 300u && roll < 310u) dt = 0u;      /* at the last edge: ignored */
            if (roll >= 310u && roll < 312u) dt = 3u * (uint64_t)sc.speed_window_s * HZ; /* gap */
            if (roll >= 312u && roll < 314u) quiet = 200u; /* no cycle for 200 edges */
            t[a] += dt;
            since[a] += s.n_rise[a] >= 2u;
            vascu_pulse(&s, a, roll >= 314u && roll < 316u && t[a] > 1u ? t[a] - 1u : t[a]);
            if (quiet > 0u) quiet--;
            if (quiet > 0u || roll % 8u != 0u) continue;
            (void)vascu_update(&s, s.next_cycle);         /* one control cycle */
            for (uint32_t i = 0; i < VASCU_AXLES; i++) {
                const uint32_t n = s.n_rise[i];
                if (n < 2u) continue;
                const uint64_t *ring = s.rise[i];
                const uint64_t last = ring[(n - 1u) % VASCU_RING];
                const uint32_t k_max = n - 1u < VASCU_RING - 1u ? n - 1u : VASCU_RING - 1u;
                uint32_t k = 1u;
                while (k < k_max && last - ring[(n - 1u - k) % VASCU_RING] < s.window_ticks) k++;
                bad += s.span_k[i] != k;
                exact += last - ring[(n - 1u - k) % VASCU_RING] == s.window_ticks;
                seen_k[k]++;
                checked++;
                most = since[i] > most ? since[i] : most;
                since[i] = 0u;
            }
        }
        uint32_t kinds = 0u;
        for (uint32_t k = 0; k < VASCU_RING; k++) kinds += seen_k[k] != 0u;
        printf("speed span kept over %u readings: %u differ from the walk back; spans 1: %u, "
               "31: %u, %u distinct, %u of exactly the window, up to %u edges between two "
               "cycles; edge counts %u %u %u %u\n", (unsigned)checked, (unsigned)bad,
               (unsigned)seen_k[1], (unsigned)seen_k[VASCU_RING - 1u], (unsigned)kinds,
               (unsigned)exact, (unsigned)most, (unsigned)s.n_rise[0], (unsigned)s.n_rise[1],
               (unsigned)s.n_rise[2], (unsigned)s.n_rise[3]);
        CHECK(checked > 12000u && bad == 0u);
        CHECK(seen_k[1] > 100u && seen_k[VASCU_RING - 1u] > 100u && kinds >= 25u &&
              exact > 100u && most > VASCU_RING);
    }

    /* 12. The variants' configuration: oversensitive halves every threshold; fixed_slope has
     * the 1.6 m/s^2 slope whatever the learned deceleration. */
    struct vascu_config a, b;
    vascu_default_config(&a, HZ, TEETH, DIAM, 2);
    b = a;
    vascu_variant(&b, VASCU_OVERSENSITIVE);
    CHECK(b.dv_vent0 == 0.5f * a.dv_vent0 && b.k_vent == 0.5f * a.k_vent &&
          b.decel_vent == 0.5f * a.decel_vent && b.variant == VASCU_OVERSENSITIVE);
    b = a;
    vascu_variant(&b, VASCU_FIXED_SLOPE);
    CHECK(b.a_ref_min == 1.6f && b.a_ref_max == 1.6f);
    b = a;
    vascu_variant(&b, VASCU_VARIANTS);
    CHECK(memcmp(&a, &b, sizeof a) == 0);

    return check_report("test_vascu");
}
