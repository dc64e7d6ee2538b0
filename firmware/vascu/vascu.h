/* Virtual ASCU: a reference wheel slide protection controller that sees only what a real
 * unit sees: the tooth-wheel pulse edges of each axle (channel A), and that drives only the
 * dump valve coils (hold, vent) of each valve. It closes the loop in host-sim and the QEMU
 * image when no real ASCU is connected; it is deliberately simple and documented, not any
 * supplier's logic.
 *
 * Speed: period measurement between rising edges, v = (pi d / N) / period, with the diameter
 * and tooth count the unit is configured with (so a wrong diameter is seen as a speed error,
 * as on a real unit); after a period with no edge the speed is bounded by one tooth pitch over
 * the time since the last edge, so it falls to zero when the wheel stops.
 * Every control cycle (cycle_s):
 *   reference speed  v_ref = max(max_i v_i, v_ref - a_ref_max * cycle)   (train speed estimate)
 *   slip             s_i = (v_ref - v_i) / v_ref,  wheel deceleration  d_i = -dv_i/dt (filtered)
 *   per valve, over its axles (worst axle):
 *     FILL -> VENT   if s > slip_vent or d > decel_vent
 *     VENT -> HOLD   when the wheel recovers: d < 0 (accelerating) or s < slip_hold
 *     HOLD -> VENT   if s > slip_vent again while d > 0;  HOLD -> FILL when s < slip_fill
 *   (s and d of a valve: the largest of its axles'; s = 0 while v_ref <= 0.1 m/s)
 *   vent safety timer: a valve venting or holding longer than t_release_max in one release
 *   is forced back to FILL, and stays there until s < slip_fill (WSP watchdog, protects the
 *   brake); below v_min (of v_ref) the WSP is inactive (all FILL).
 * Drive lines: FILL = no coil, HOLD = hold coil, VENT = hold + vent coils. */
#ifndef WSP_HOSTSIM_VASCU_H
#define WSP_HOSTSIM_VASCU_H

#include <stdint.h>

#define VASCU_AXLES 4
#define VASCU_VALVES 4

struct vascu_config {
    uint32_t timer_hz;    /* tick rate of the edge timestamps */
    uint32_t teeth;       /* tooth count the unit is configured with */
    float diameter;       /* wheel diameter it assumes, m */
    uint32_t valves;      /* 2: per bogie (axles 1-2, 3-4); 4: per axle */
    float cycle_s;        /* control cycle */
    float slip_vent, slip_hold, slip_fill;
    float decel_vent;     /* m/s^2 */
    float a_ref_max;      /* reference speed may fall at most this fast, m/s^2 */
    float v_min;          /* m/s */
    float t_release_max;  /* s */
};

enum vascu_valve { VASCU_FILL = 0, VASCU_HOLD = 1, VASCU_VENT = 2 };

struct vascu {
    struct vascu_config cfg;
    uint64_t last_rise[VASCU_AXLES];
    uint64_t period[VASCU_AXLES]; /* ticks, 0 = none measured yet */
    float v[VASCU_AXLES], v_prev[VASCU_AXLES], decel[VASCU_AXLES];
    float v_ref;
    uint64_t next_cycle;
    uint64_t cycle_ticks;
    enum vascu_valve state[VASCU_VALVES];
    float released_s[VASCU_VALVES]; /* time in HOLD/VENT since the last FILL */
    uint8_t lockout[VASCU_VALVES];  /* safety timer fired: FILL until slip clears */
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
