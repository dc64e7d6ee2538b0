/* Virtual ASCU: a reference wheel slide protection controller that sees only what a real
 * unit sees: the tooth-wheel pulse edges of each axle (channel A), and that drives only the
 * dump valve coils (hold, vent) of each valve. It closes the loop in host-sim and the QEMU
 * image when no real ASCU is connected. Its outline is that of a UIC 541-05 / EN 15595 class
 * controller (slip and deceleration criteria against a reference speed, vent until the wheel
 * re-accelerates, hold, staged re-application, a safety timer that restores the brake); every
 * rule and figure below is the project's choice, documented, not any supplier's logic and not
 * taken from the standards' text.
 *
 * Speed: from the rising edges, v = k (pi d / N) / (time of the last k periods), k as many
 * as span speed_window_s or the VASCU_RING - 1 kept (at least one), with the diameter and
 * tooth count the unit is configured with (so a wrong diameter is seen as a speed error, as on
 * a real unit); averaging over teeth keeps the tooth pitch's and the edges' jitter out of the
 * slip. After a period with no edge the speed is bounded by one tooth pitch over the time
 * since the last edge, so it falls to zero when the wheel stops.
 * Sensor supervision: an axle whose sensor gave no edge for sensor_timeout_s while v_ref is
 * above sensor_v_min is taken as failed (open circuit, a dead sensor: a vented wheel on any
 * rail turns within a fraction of a second) and counted in sensor_faults; its valve is then
 * controlled from its other axles, or kept in FILL (the brake as demanded) if it has none.
 * An edge ends the failure.
 * Every control cycle (cycle_s):
 *   reference speed  v_ref = max(max_i v_i, v_ref - a_ref_max * cycle)   (train speed estimate:
 *                    the fastest wheel, falling no faster than a braked train can)
 *   slip             s_i = (v_ref - v_i) / v_ref (0 while v_ref <= 0.1 m/s)
 *   deceleration     d_i = -dv_i/dt, first-order filtered (about 15 ms); d < 0: accelerating
 *   per valve, over its axles: s and d of its most slipping axle, d_max the largest d of
 *   its axles (a slide may start on any of them: the FILL -> VENT criteria use d_max).
 * Valve states and their changes (t: time in the state):
 *   FILL     the brake as demanded (no coil).
 *            -> VENT     s > slip_vent, or d_max > decel_vent (a wheel braking far harder
 *                        than the train can: the slide starting, before the slip shows)
 *   VENT     pressure falling (hold + vent coils).
 *            -> HOLD     the wheel re-accelerates: d < -accel_hold, or s < slip_hold with
 *                        d_max < decel_vent. Venting stops only once the brake is clearly
 *                        below what the rail transmits; holding where the wheel merely stops
 *                        decelerating would leave it sliding.
 *   HOLD     pressure held (hold coil).
 *            -> REAPPLY  s < slip_fill and d_max < decel_vent: the wheel has caught up
 *            -> VENT     d > 0 and the FILL criteria (it slides again), or s > slip_fill and
 *                        d > -accel_min for hold_wait (it is not catching up: vent deeper)
 *   REAPPLY  staged re-application: reapply_pulse_s of fill then reapply_pause_s of hold,
 *            reapply_stages times (the pressure climbs in steps towards the adhesion limit
 *            instead of jumping back to the demand). Pauses of reapply_pause_fast_s instead
 *            where the held wheel re-accelerated faster than accel_fast during its release
 *            (VENT and HOLD since it left fill): I dw/dt = r mu N - T, so its
 *            re-acceleration shows the adhesion left at the released pressure; above
 *            accel_fast the rail has recovered (a wheel freed of its brake gains about
 *            r^2 N / I = 74 m/s^2 per unit of mu on the default car: 6 m/s^2 is mu 0.08) and
 *            the brake goes back in under half the time.
 *            -> VENT     as from FILL
 *            -> FILL     after the last stage
 *   Safety timer: a valve out of fill (VENT or HOLD, and REAPPLY's pauses) for t_release_max
 *   without a fill pulse is forced to FILL for t_restore_s, whatever the slip (the brake is
 *   restored on that axle, the trip counted); then WSP control resumes in FILL. A wheel that
 *   never re-adheres therefore gets bounded releases, not a valve locked in fill or vent.
 *   Below v_min (of v_ref) the WSP is inactive (every valve FILL, timers cleared).
 * Drive lines: FILL = no coil, HOLD = hold coil, VENT = hold + vent coils. */
#ifndef WSP_HOSTSIM_VASCU_H
#define WSP_HOSTSIM_VASCU_H

#include <stdint.h>

#define VASCU_AXLES 4
#define VASCU_VALVES 4
#define VASCU_RING 32 /* rising edges kept per axle for the speed */

struct vascu_config {
    uint32_t timer_hz;    /* tick rate of the edge timestamps */
    uint32_t teeth;       /* tooth count the unit is configured with */
    float diameter;       /* wheel diameter it assumes, m */
    uint32_t valves;      /* 2: per bogie (axles 1-2, 3-4); 4: per axle */
    float cycle_s;        /* control cycle, s */
    float slip_vent, slip_hold, slip_fill;
    float decel_vent;     /* wheel deceleration that vents at any slip, m/s^2 */
    float accel_hold;     /* wheel re-acceleration that ends a vent, m/s^2 */
    float accel_min;      /* re-acceleration below which a held wheel is not catching up */
    float hold_wait;      /* s a held wheel may stall before venting again */
    float reapply_pulse_s, reapply_pause_s;
    uint32_t reapply_stages;
    float accel_fast;           /* re-acceleration in a release that shortens the pauses, m/s^2 */
    float reapply_pause_fast_s; /* REAPPLY's pause after such a release, s */
    float a_ref_max;      /* reference speed may fall at most this fast, m/s^2 */
    float v_min;          /* m/s */
    float t_release_max;  /* safety timer, s */
    float t_restore_s;    /* forced fill after a trip, s */
    float speed_window_s; /* speed averaged over the teeth passing in this time, s */
    float sensor_timeout_s, sensor_v_min; /* sensor supervision: s, m/s */
};

enum vascu_valve { VASCU_FILL = 0, VASCU_HOLD = 1, VASCU_VENT = 2, VASCU_REAPPLY = 3,
                   VASCU_RESTORE = 4 };

struct vascu {
    struct vascu_config cfg;
    uint64_t rise[VASCU_AXLES][VASCU_RING]; /* the last rising edges' ticks, a ring */
    uint32_t n_rise[VASCU_AXLES];           /* rising edges seen (saturating) */
    uint8_t failed[VASCU_AXLES];            /* sensor taken as failed */
    uint32_t sensor_faults;                 /* failures found */
    uint64_t window_ticks, sensor_ticks;
    float v[VASCU_AXLES], v_prev[VASCU_AXLES], decel[VASCU_AXLES];
    float v_ref;
    uint64_t next_cycle;
    uint64_t cycle_ticks;
    enum vascu_valve state[VASCU_VALVES];
    float in_state_s[VASCU_VALVES]; /* time in the current state (REAPPLY: in its stage) */
    float released_s[VASCU_VALVES]; /* time out of fill since the last fill (safety timer) */
    uint32_t stage[VASCU_VALVES];   /* REAPPLY: stages begun */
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
void vascu_init(struct vascu *u, const struct vascu_config *c, float v0);
/* A rising edge of axle `axle`'s channel A at `tick`. */
void vascu_pulse(struct vascu *u, uint32_t axle, uint64_t tick);
/* Run the control cycles due up to `now`; returns 1 if any drive line changed (at
 * u->line_tick). */
int vascu_update(struct vascu *u, uint64_t now);

#endif
