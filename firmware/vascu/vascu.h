/* Virtual ASCU: a reference wheel slide protection controller that sees only what a real
 * unit sees: the tooth-wheel pulse edges of each axle (channel A), and that drives only the
 * dump valve coils (hold, vent) of each valve. It closes the loop in host-sim and the QEMU
 * image when no real ASCU is connected. Its outline is that of a UIC 541-05 / EN 15595 class
 * controller; every rule, figure and its source is in firmware/vascu/README.md, with the
 * defective variants (enum vascu_variant) and what a real unit with each defect does.
 *
 * Each control cycle (cycle_s), in this order:
 *  1. Speed per axle from the rising edges: v = k pitch / (time of the last k periods), k as
 *     many as span speed_window_s; after a quiet time longer than a period, bounded by one
 *     pitch over the quiet time (so a stopped wheel reads 0).
 *  2. Plausibility per sensor: a reading that moved from the last plausible one faster than
 *     a_plaus (no wheelset can: README) is suspect and not used; a_plaus_count suspect cycles
 *     in a leaky count (one leaks per a_plaus_leak_s) fail the sensor. During diameter
 *     calibration a sensor reading more than cal_max above the median of the others for
 *     cal_fail_s fails (no wheel diameter difference is that large; one reading low may be
 *     a sliding wheel and is left to the control). A failed sensor is out
 *     of the reference and the control for the run (latched, counted, reported); its valve
 *     is run from the bogie's other axle; a valve blind to its bogie's trailing axle (the
 *     lighter wheel in braking) keeps its pressure at most blind_cap of its pressure memory,
 *     first vented to blind_free of that on the failure (blind_limit in vascu.c).
 *  3. Diameter calibration while the wheels roll alike (every valve in fill for cal_quiet_s,
 *     the wheels' decelerations within cal_decel_spread of each other, the train decelerating
 *     less than cal_decel_max): each axle's ratio to the median of the axles, filtered with
 *     cal_tau_s (cal_tau_first_s until cal_first_s of it), within 1 +- cal_max; speeds are
 *     divided by it. WSP control waits for the first cal_first_s of calibration (at most cal_wait_s).
 *  4. Reference speed: the fastest calibrated plausible wheel, rising at most a_up, falling
 *     at most a_bound = clamp(a_gain a + a_margin, a_ref_min, a_ref_max), a = a_learn, the
 *     train's deceleration learned (filter a_learn_tau_s) while every wheel is near the
 *     reference and every valve fills, or a_meas while there is one (newer, higher or
 *     lower): the slope between true speed
 *     points (a re-measurement's end, the last cycle learning) at least t_slope_min_s apart,
 *     each new slope averaged with the last in equal parts, forgotten once a_learn has learned
 *     for t_slope_min_s without a break (the wheels roll alike again: a_learn is the train's). When no wheel reaches the bound for t_remeasure_s
 *     (every axle slides; below sensor_v_min: when no valve has been in fill for hold_wait with
 *     its wheels at the reference for t_remeasure_s, a released wheel coming back to a fallen
 *     reference confirming nothing), the valve with the fastest wheel is vented (under-braked;
 *     one whose safety timer lacks t_remeasure_max_s only if no other valve has it)
 *     down to v_min, until that wheel has re-accelerated and levels off after at least
 *     tau_vent_s (or t_remeasure_max_s): its speed is then the reference, also downwards.
 *  5. Control per valve, on the slip speed dv = v_ref - v of its most slipping axle and the
 *     largest deceleration d_max of its axles, thresholds dv0 + k v_ref (a minimum slip
 *     speed, and a share of the speed):
 *       FILL    -> VENT  dv > vent or d_max > decel_vent;  -> LAP  dv > lap or
 *                        d_max > a_learn + decel_lap (fill-to-hold: stop adding brake)
 *       LAP     (hold) -> VENT as from FILL; -> FILL  dv < fill and d_max < a_learn + decel_lap
 *       VENT    -> HOLD  the wheel re-accelerates (d < -accel_hold), or dv < lap and it no
 *                        longer decelerates faster than the train (no vent/hold flicker)
 *       HOLD    -> REAPPLY dv < fill and d_max < a_learn + decel_lap; -> VENT d > decel_vent
 *                        (a new slide), or dv > fill and d > -accel_min for hold_wait
 *       REAPPLY fill to mem_first of the pressure memory (the estimated pressure when the
 *                        slide began), then reapply_stages of a reapply_pulse_s fill and a pause
 *                        (reapply_pause_s, reapply_pause_fast_s after a release with
 *                        re-acceleration over accel_fast) -> FILL; -> VENT as from FILL; -> HOLD
 *                        on LAP's criteria (stay at the pressure the rail takes), except in
 *                        a probe's first fill (t_probe_s into a release) until it has lasted
 *                        t_fill_reset_s: only VENT's criteria cut it short
 *       RESTORE the safety timer's latched fill, t_restore_s; a slide that begins in the
 *                        fill after it lowers the pressure memory only (the latched fill's
 *                        pressure is the watchdog's, not one the control found the rail took)
 *     The cylinder pressure is estimated from the unit's own valve states (tau_fill_s,
 *     tau_vent_s, as a share of the demand).
 *  6. Safety timer per valve, apart from the states: counts time out of fill; only a fill
 *     lasting t_fill_reset_s resets it; past t_release_max it trips: RESTORE (latched fill)
 *     for t_restore_s, counted. Below v_min (of v_ref) every valve fills, timers cleared.
 * Drive lines: FILL = no coil, HOLD/LAP = hold coil, VENT = hold + vent coils.
 *
 * Peripheral re-acceleration of a released wheelset: r dw/dt = r^2 mu N / I with N the
 * wheelset's load: on the default car (model/hanvit200.c: 39 t over four wheelsets, r 0.43 m,
 * I 120 kg m^2) 0.43^2 x 95.6 kN / 120 = 147 m/s^2 per unit of mu, so accel_fast 6 m/s^2 is mu
 * of about 0.04. */
#ifndef WSP_HOSTSIM_VASCU_H
#define WSP_HOSTSIM_VASCU_H

#include <stdint.h>

#define VASCU_AXLES 4
#define VASCU_VALVES 4
#define VASCU_RING 32 /* rising edges kept per axle for the speed */

/* Defective variants (README.md: what a real unit with each defect does). */
enum vascu_variant {
    VASCU_REF = 0,          /* the reference unit */
    VASCU_FIXED_SLOPE,      /* reference falls at a fixed 1.6 m/s^2, no learning, no re-measure */
    VASCU_TIMER_RESET,      /* safety timer restarted by every fill (each re-application pulse) */
    VASCU_DUMP_ONLY,        /* no fill-to-hold, no staged re-application: hold, then full fill */
    VASCU_OVERSENSITIVE,    /* slip and deceleration thresholds halved */
    VASCU_NO_PLAUSIBILITY,  /* no sensor plausibility, no diameter calibration, v_ref unbounded up */
    VASCU_VARIANTS
};

struct vascu_config {
    uint32_t timer_hz;    /* tick rate of the edge timestamps */
    uint32_t teeth;       /* tooth count the unit is configured with */
    float diameter;       /* wheel diameter it assumes, m */
    uint32_t valves;      /* 2: per bogie (axles 1-2, 3-4); 4: per axle */
    uint32_t variant;     /* enum vascu_variant */
    float cycle_s;        /* control cycle, s */
    /* slip speed thresholds dv0 (m/s) + k x v_ref */
    float dv_vent0, k_vent, dv_lap0, k_lap, dv_fill0, k_fill;
    float decel_vent;     /* wheel deceleration that vents at any slip, m/s^2 */
    float decel_lap;      /* deceleration beyond the train's that stops filling, m/s^2 */
    float blind_gain;     /* threshold factor for a valve with a failed sensor among its axles */
    float blind_cap;      /* that valve's pressure limit, share of its pressure memory */
    float blind_band;     /* above the limit by this share of the demand: vented down to it */
    float blind_free;     /* on the failure first vented to this share of the limit */
    float accel_hold;     /* wheel re-acceleration that ends a vent, m/s^2 */
    float accel_min;      /* re-acceleration below which a held wheel is not catching up */
    float hold_wait;      /* s a held wheel may stall before venting again */
    float reapply_pulse_s, reapply_pause_s, reapply_pause_fast_s;
    uint32_t reapply_stages; /* pulse-and-pause stages after the first fill */
    float accel_fast;     /* re-acceleration in a release that shortens the pauses, m/s^2 */
    float mem_first;      /* first re-application fill: to this share of the pressure memory */
    float tau_fill_s, tau_vent_s; /* the pressure estimate's time constants, s */
    /* reference speed */
    float a_up;           /* the reference rises at most this fast, m/s^2 */
    float a_gain, a_margin, a_ref_min, a_ref_max; /* its fall bound from the learned decel */
    float a_learn0;       /* learned deceleration at the start, m/s^2 */
    float a_learn_tau_s;
    float t_remeasure_s, t_remeasure_max_s;
    float t_slope_min_s;  /* true points at least this far apart give a train deceleration */
    float v_min;          /* m/s */
    /* safety timer */
    float t_release_max;  /* time out of fill that trips it, s */
    float t_fill_reset_s; /* a fill at least this long resets it, s */
    float t_restore_s;    /* latched fill after a trip, s */
    float t_probe_s;      /* the control re-applies after this long without a re-application */
    float speed_window_s; /* speed averaged over the teeth passing in this time, s */
    /* plausibility and calibration */
    float a_plaus;        /* m/s^2 */
    float a_plaus_count, a_plaus_leak_s;
    float sensor_v_min;   /* m/s: plausibility checked above this reference speed */
    float cal_max, cal_tau_s, cal_tau_first_s, cal_first_s, cal_quiet_s;
    float cal_decel_spread, cal_decel_max, cal_fail_s, cal_wait_s;
};

enum vascu_valve { VASCU_FILL = 0, VASCU_HOLD = 1, VASCU_VENT = 2, VASCU_REAPPLY = 3,
                   VASCU_RESTORE = 4, VASCU_LAP = 5 };

struct vascu {
    struct vascu_config cfg;
    uint64_t rise[VASCU_AXLES][VASCU_RING]; /* the last rising edges' ticks, a ring */
    uint32_t n_rise[VASCU_AXLES];           /* rising edges seen (saturating) */
    uint32_t span_k[VASCU_AXLES];           /* periods the last reading spanned (1.) */
    uint32_t fresh[VASCU_AXLES];            /* rising edges since it (saturating at the ring) */
    uint8_t failed[VASCU_AXLES];            /* sensor taken as failed (latched for the run) */
    uint8_t fail_why[VASCU_AXLES];          /* 1 implausible change, 2 out of calibration range */
    uint32_t sensor_faults;                 /* failures found */
    float t_failed[VASCU_AXLES];            /* run time of the failure, s */
    uint64_t window_ticks;
    float v_ok[VASCU_AXLES];    /* last plausible raw reading, m/s */
    float t_ok[VASCU_AXLES];    /* s since it */
    float suspect[VASCU_AXLES]; /* leaky count of implausible readings */
    float cal[VASCU_AXLES];     /* reading / true speed */
    float cal_out_s[VASCU_AXLES]; /* calibration time with the ratio out of range */
    float cal_s;                /* calibration time so far */
    uint8_t retake;             /* the first calibration done: v_ref from the wheels again */
    float quiet_s;              /* time every valve has been in fill */
    float v[VASCU_AXLES];       /* calibrated speed, m/s */
    float v_prev[VASCU_AXLES];  /* the last cycle's plausible reading */
    float decel[VASCU_AXLES];   /* filtered calibrated deceleration, m/s^2 */
    float v_ref, a_learn, a_bound;
    float a_meas;               /* train deceleration between true points, m/s^2 (<0: none) */
    float t_true, v_true;       /* the last true point: a re-measurement's end or rolling alike */
    float alike_s;              /* time a_learn has been learning without a break */
    float bound_s;              /* time no wheel reached the reference's fall bound */
    int32_t remeasure;          /* valve under re-measurement + 1, 0 none */
    float remeasure_s, remeasure_acc;
    uint32_t remeasures;
    float t_s;                  /* run time, s */
    uint64_t next_cycle;
    uint64_t cycle_ticks;
    enum vascu_valve state[VASCU_VALVES];
    float in_state_s[VASCU_VALVES]; /* time in the current state (REAPPLY: in its stage) */
    float out_s[VASCU_VALVES];      /* safety timer: time out of fill */
    float fill_s[VASCU_VALVES];     /* continuous fill time */
    float since_reapply_s[VASCU_VALVES]; /* control: time out of fill since a t_fill_reset fill */
    uint8_t probing[VASCU_VALVES];  /* REAPPLY begun by the probe (its first fill t_fill_reset) */
    uint32_t stage[VASCU_VALVES];   /* REAPPLY: stages begun (0: the first fill) */
    float p_est[VASCU_VALVES];      /* estimated cylinder pressure, share of the demand */
    float p_mem[VASCU_VALVES];      /* pressure memory: p_est when the slide began */
    uint8_t restored[VASCU_VALVES]; /* in a trip's latched fill or the fill after it */
    uint8_t capping[VASCU_VALVES];  /* blind valve venting: 1 down to its limit, 2 below it */
    uint8_t blind_seen[VASCU_VALVES]; /* the valve's blind degraded mode has begun */
    float reaccel[VASCU_VALVES];    /* strongest re-acceleration in the current release */
    uint8_t fast[VASCU_VALVES];     /* REAPPLY with the short pauses */
    uint32_t vent_cycles[VASCU_VALVES];
    uint32_t watchdog_trips;
    uint8_t hold_line[VASCU_VALVES], vent_line[VASCU_VALVES];
    uint64_t line_tick; /* tick of the control cycle that last changed a drive line */
    float pitch_hz;     /* tooth pitch (m) times the timer rate: speed = pitch_hz / period */
};

void vascu_default_config(struct vascu_config *c, uint32_t timer_hz, uint32_t teeth,
                          float diameter, uint32_t valves);
/* The variant's changes to a configuration (variant < VASCU_VARIANTS, else none). */
void vascu_variant(struct vascu_config *c, uint32_t variant);
void vascu_init(struct vascu *u, const struct vascu_config *c, float v0);
/* A rising edge of axle `axle`'s channel A at `tick`. */
void vascu_pulse(struct vascu *u, uint32_t axle, uint64_t tick);
/* Run the control cycles due up to `now`; returns 1 if any drive line changed (at
 * u->line_tick). */
int vascu_update(struct vascu *u, uint64_t now);

#endif
