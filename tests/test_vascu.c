/* The virtual ASCU (firmware/vascu/vascu.h) against scripted wheels: each axle's peripheral speed
 * is a function of time, its tooth edges placed exactly where the wheel has turned a whole
 * tooth pitch (constant speed inside each 50 us slice), and the unit sees only those edges.
 * Checked: no release on rolling wheels; a slide vents, the re-accelerating wheel is held,
 * then re-applied in stages and back to fill, in under half the time where the wheel re-accelerated
 * faster than accel_fast (good rail again) than where it came back slowly; a wheel that never
 * re-adheres trips the safety timer, which restores the brake for t_restore_s and then hands
 * the valve back to WSP control (vents again) instead of keeping it in fill for the rest of
 * the stop; a sensor that goes silent is taken as failed after sensor_timeout_s and its valve
 * follows its other axle. */
#include <string.h>

#include "firmware/vascu/vascu.h"
#include "tests/check.h"

#define HZ 84000000u
#define TEETH 90u
#define DIAM 0.86f
#define SLICE 4200u /* ticks: 50 us */

enum script { ROLL, SLIDE_RECOVER, SLIDE_RECOVER_SLOW, NEVER_RECOVER, SILENT };

struct wheel {
    double dist;     /* m turned since the last edge */
    uint64_t t;      /* ticks */
};

/* Train speed: 30 m/s braking at 1 m/s^2 from t = 0. */
static double train_v(double t) { return 30.0 - 1.0 * t; }

/* From 1 s a slide at 30 m/s^2 down to 40 % slip, stalled there until 1.7 s, then the wheel
 * re-adheres, re-accelerating at `reaccel` until back at the train's speed. */
static double slide_recover_v(double t, double reaccel)
{
    const double vt = train_v(t);
    if (t < 1.0) return vt;
    if (t < 1.7) {
        double v = vt - 30.0 * (t - 1.0);
        return v > 0.6 * vt ? v : 0.6 * vt;
    }
    double v = 0.6 * train_v(1.7) + reaccel * (t - 1.7);
    return v < vt ? v : vt;
}

/* Axle 1's speed under the script; the others roll with the train. */
static double axle1_v(enum script sc, double t)
{
    const double vt = train_v(t);
    switch (sc) {
    case SLIDE_RECOVER:
        return slide_recover_v(t, 19.0); /* good rail: over accel_fast */
    case SLIDE_RECOVER_SLOW:
        return slide_recover_v(t, 3.0);  /* mu 0.04 on a released wheel */
    case NEVER_RECOVER:
        return t < 1.0 ? vt : 0.5 * vt;
    case ROLL:
    case SILENT:
    default:
        return vt;
    }
}

struct run {
    struct vascu u;
    struct wheel w[VASCU_AXLES];
    uint64_t now;
};

static void run_init(struct run *r)
{
    struct vascu_config c;
    vascu_default_config(&c, HZ, TEETH, DIAM, 2);
    vascu_init(&r->u, &c, 30.0f);
    memset(r->w, 0, sizeof r->w);
    r->now = 0;
}

/* One slice: every edge the wheels make in it, then the unit's cycles due. */
static void slice(struct run *r, enum script sc)
{
    const double pitch = 3.14159265358979 * (double)DIAM / (double)TEETH / 2.0; /* a half tooth */
    const double t = (double)r->now / HZ;
    for (uint32_t i = 0; i < VASCU_AXLES; i++) {
        double v = i == 0 ? axle1_v(sc, t) : train_v(t);
        if (i == 0 && sc == SILENT && t >= 1.0) {
            continue; /* open circuit: no edges */
        }
        struct wheel *w = &r->w[i];
        double left = (double)SLICE / HZ; /* s */
        double at = 0.0;
        while (v > 0.0 && w->dist + v * left >= pitch) {
            double dt = (pitch - w->dist) / v;
            at += dt;
            left -= dt;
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

int main(void)
{
    struct run r;

    /* Rolling wheels on a braking train: no coil energised, ever. */
    run_init(&r);
    int any = 0;
    while (r.now < 5u * HZ) {
        slice(&r, ROLL);
        any |= lines(&r.u, 0) | lines(&r.u, 1);
    }
    CHECK(!any && r.u.vent_cycles[0] == 0 && r.u.watchdog_trips == 0);
    CHECK_NEAR(r.u.v_ref, train_v(5.0), 0.05);

    /* A slide that recovers: vent within 50 ms of its start, held once the wheel re-accelerates
     * (before it is back), then staged re-application (the hold coil switched off and on
     * again per stage), then plain fill; the other bogie's valve never moves. Twice: the
     * wheel re-adhering at 3 m/s^2 (mu 0.04: the long pauses), and at 19 m/s^2 (over
     * accel_fast: the short pauses). */
    double reapply_s[2] = {0.0, 0.0}; /* REAPPLY to FILL: slow, then fast re-adhesion */
    for (int fast = 0; fast < 2; fast++) {
        const enum script sc = fast ? SLIDE_RECOVER : SLIDE_RECOVER_SLOW;
        run_init(&r);
        uint64_t t_vent = 0, t_hold = 0, t_reapply = 0, t_fill = 0;
        int toggles = 0, prev = 0, other = 0;
        while (r.now < 6u * HZ) {
            slice(&r, sc);
            int l = lines(&r.u, 0);
            if (!t_vent && l == 3) t_vent = r.now;
            if (t_vent && !t_hold && l == 1) t_hold = r.now;
            if (t_hold && !t_reapply && r.u.state[0] == VASCU_REAPPLY) t_reapply = r.now;
            if (t_hold && !t_fill && r.u.state[0] == VASCU_REAPPLY && l != prev) toggles++;
            if (t_reapply && !t_fill && r.u.state[0] == VASCU_FILL) t_fill = r.now;
            prev = l;
            other |= lines(&r.u, 1);
        }
        double tv = (double)t_vent / HZ, th = (double)t_hold / HZ, tf = (double)t_fill / HZ;
        reapply_s[fast] = (double)(t_fill - t_reapply) / HZ;
        printf("slide at 1.000 s, re-adhering at %s: vent %.3f s, hold %.3f s, reapply %.3f s, "
               "fill %.3f s, %d reapply switchings\n", fast ? "19 m/s^2" : "3 m/s^2", tv, th,
               (double)t_reapply / HZ, tf, toggles);
        CHECK(t_vent && tv < 1.05);
        if (fast) {
            CHECK(t_hold && th > 1.7 && th < 1.8); /* re-acceleration from 1.7 s */
        } else {
            CHECK(t_hold && th > 3.5); /* slower than accel_hold: vented down to slip_hold */
        }
        CHECK(toggles >= 2 * 6 - 2); /* six stages of fill pulse and hold */
        CHECK(t_reapply && t_fill && r.u.fast[0] == fast);
        CHECK(r.u.vent_cycles[0] == 1 && r.u.watchdog_trips == 0 && !other);
    }
    /* Six stages of 30 ms fill: with 100 ms pauses 0.78 s, with 30 ms pauses 0.36 s (a stage
     * ends on a 5 ms cycle: up to one cycle late each, the time summed in float). */
    CHECK(reapply_s[0] > 0.77 && reapply_s[0] < 0.82);
    CHECK(reapply_s[1] > 0.35 && reapply_s[1] < 0.42);

    /* A wheel that never re-adheres: released (vented) until the safety timer trips after
     * 4 s, brake restored (no coil) for 1 s, then WSP control again: it vents again, and
     * trips again 4 s later. Never kept in fill for the rest of the stop. */
    run_init(&r);
    uint64_t trip1 = 0, revent = 0, trip2 = 0;
    int restore_clean = 1;
    while (r.now < 12u * HZ) {
        slice(&r, NEVER_RECOVER);
        if (!trip1 && r.u.watchdog_trips == 1) trip1 = r.now;
        if (trip1 && !revent) {
            if (r.now - trip1 < HZ - 2u * SLICE && lines(&r.u, 0) != 0) restore_clean = 0;
            if (lines(&r.u, 0) == 3) revent = r.now;
        }
        if (!trip2 && r.u.watchdog_trips == 2) trip2 = r.now;
    }
    double t1 = (double)trip1 / HZ, tr = (double)revent / HZ, t2 = (double)trip2 / HZ;
    printf("never re-adheres from 1.000 s: trip %.3f s, vents again %.3f s, trip %.3f s\n", t1,
           tr, t2);
    CHECK(trip1 && t1 > 4.9 && t1 < 5.1);
    CHECK(restore_clean);                     /* restored: no coil for t_restore_s */
    CHECK(revent && tr - t1 > 0.99 && tr - t1 < 1.1);
    CHECK(trip2 && t2 - tr > 3.9 && t2 - tr < 4.2);

    /* Axle 1's sensor goes silent at 1 s: its speed bound falls, the valve vents; after
     * 1.5 s without an edge the sensor is taken as failed and valve 1 follows axle 2,
     * rolling: back to fill, no trip. */
    run_init(&r);
    uint64_t t_fail = 0;
    while (r.now < 6u * HZ) {
        slice(&r, SILENT);
        if (!t_fail && r.u.sensor_faults == 1) t_fail = r.now;
    }
    double tfl = (double)t_fail / HZ;
    printf("sensor silent from 1.000 s: failed at %.3f s, valve 1 state %d\n", tfl,
           (int)r.u.state[0]);
    CHECK(t_fail && tfl > 2.49 && tfl < 2.6);
    CHECK(r.u.failed[0] && r.u.sensor_faults == 1 && r.u.watchdog_trips == 0);
    CHECK(lines(&r.u, 0) == 0 && r.u.state[0] == VASCU_FILL);

    return check_report("test_vascu");
}
