/* The emulator core, target-independent: configuration, model, signal chain, run control
 * and statistics. Board firmware, QEMU image and host-sim all run through this one struct;
 * they differ only in how the pulse edges leave and the drive-line edges arrive.
 *
 * Per step (sim_step): plant step, tooth engine (the edges
 * of this step are in s->edges[0 .. n_edges), in model ticks of the timer clock s->timer_hz),
 * valve decoder evaluated at the step's end tick -> valve states used by the next step.
 * Drive-line edges are handed in with sim_drive_edge() between steps. The model inputs that
 * come from the configuration (adhesion, brake demand) are derived when a run starts and
 * whenever a parameter is set through sim_set_param(), not in every step, except the
 * adhesion of the axles that follow a track profile (model/adhesion.h): it is taken from the
 * cells under them before every plant step. */
#ifndef WSP_FIRMWARE_SIM_H
#define WSP_FIRMWARE_SIM_H

#include "firmware/emu/config.h"
#include "firmware/emu/stats.h"
#include "firmware/signal/tooth.h"
#include "firmware/signal/valve.h"
#include "model/adhesion.h"
#include "model/plant.h"

#define SIM_EDGE_CAP 256       /* pulse edges one step may emit (checked at start) */

/* The step guard (sim_step): a step after which the model's state is outside what any car
 * can do ends the run as an error (SIM_ERR_DIVERGED, s->error_why; telemetry TLM_ERROR),
 * never as a stop: a state that is not finite; the car's centre of mass (its momentum over
 * its mass) accelerating by more than SIM_GUARD_ACCEL (5 g: only the rail's forces change
 * the momentum, and friction caps them at mu g <= 1 g); a train, bogie or wheelset speed
 * below -SIM_GUARD_V_NEG (running backwards: a braked car on level track does not; the
 * regularised contact rests within millimetres per second of 0), a rim speed below
 * -SIM_GUARD_RIM_NEG (a locked wheel's rim follows its caliper on the heaving, pitching
 * frame: model/plant.c's stuck pads; with the largest brakes of the registry that swings it
 * by up to 0.6 m/s), or any of them above SIM_GUARD_V_OVER train.v0 + SIM_GUARD_V_NEG
 * (nothing drives the car). config_check_step keeps the suspension stable; the guard
 * catches whatever else leaves physics, before a speed can overflow an integer. */
#define SIM_GUARD_ACCEL 50.0f   /* m/s^2 */
#define SIM_GUARD_V_NEG 0.3f    /* m/s (about 1 km/h) */
#define SIM_GUARD_RIM_NEG 2.0f  /* m/s */
#define SIM_GUARD_V_OVER 1.05f

/* What the board's (and QEMU's) drivers lost since `run`: hal_pulse_stats, hal_capture_stats,
 * hal_uart_stats (hal/hal_*.h) and the events the step refused, filled in by the platform's
 * application (firmware/app/step.c). host-sim leaves them at 0: its summary prints its own
 * bench's counts instead (pulse_refused, capture_dropped, events_ahead: host-sim/main.c).
 * Any of them non-zero sets TLM_IO_LOSS. */
struct sim_losses {
    uint32_t edges_late;      /* pulse edges emitted after their due time */
    uint32_t edges_dropped;   /* pulse edges refused: an output's queue was full */
    uint32_t capture_dropped; /* drive-line events lost: the capture queue was full */
    uint32_t overcaptures;    /* drive-line edges lost: a second edge before the interrupt */
    uint32_t events_ahead;    /* drive-line events refused: stamped over 2 steps ahead */
    uint32_t rx_lost;         /* UART bytes received and lost (ring full, receiver overrun) */
    uint32_t rx_errors;       /* UART bytes with a framing, noise or parity error */
    uint32_t tx_lost;         /* UART bytes refused (TX ring full) */
};

struct sim {
    /* What every step reads and writes, first: within the loads' short offsets. */
    uint64_t ticks_per_step;
    uint64_t tick;        /* state.step * ticks_per_step, added up by sim_step */
    uint64_t end_tick;    /* the tick that ends the run: sim.t_end in steps times
                             ticks_per_step, or with sim.stop_at_rest (not live) the tick of
                             the step the car came to rest */
    float v_stop;         /* sim.v_stop in m/s (not live: fixed for the run) */
    float guard_dv;       /* the step guard's largest speed change per step, m/s */
    float guard_v_max;    /* ... and its top speed, m/s */
    uint32_t guard_hi2;   /* the top half of guard_v_max's bits less 1, in both halves (sim.c) */
    float guard_mass;     /* consts.mass_total, kg: the centre of mass's speed, within reach */
    float v_cm;           /* the centre of mass's speed after the last step (the guard's), m/s:
                             the next step's starting figure, the state being the same */
    uint32_t fault_steps; /* steps with a valve in drive-line FAULT (last legal state kept) */
    int valve_fault;      /* a valve was in FAULT after the last step */
    int n_edges;
    uint32_t stream_every; /* steps between telemetry lines */
    uint32_t stream_left; /* steps to the next multiple of stream_every, counted down by sim_step */
    int running;  /* a run is going: sim_step advances it */
    int adh_on;
    /* Track adhesion (model/adhesion.h), in use when the profile has a stretch: the cells
     * live outside this struct (sim.c, one set per program; the telemetry snapshot copies
     * struct sim), the axles' state here. */
    struct adh_track *track;
    struct adh_consts adh_c;
    struct adh_axles adh;
    struct wsp_config cfg;
    struct plant_consts consts;
    struct plant_state state;
    struct plant_inputs in;
    struct run_stats stats;
    struct tooth_engine tooth;
    struct vdec dec;
    uint32_t timer_hz; /* the tick clock: HAL_TICK_HZ (the board's timers), host-sim --timer-hz */
    const char *error_why; /* the step guard ended the last run: why (NULL: it did not) */
    struct tooth_edge edges[SIM_EDGE_CAP];
    struct tooth_fault faults[TOOTH_MAX_OUTPUTS]; /* injected faults, kept across runs */
    uint32_t overruns;    /* model steps that overran their period (counted by the platform) */
    uint32_t slips;       /* step periods lost this run by the timer: not real time (platform) */
    uint32_t tx_drops;    /* telemetry lines the link could not take (counted by the platform) */
    struct sim_losses losses; /* pin and link losses of this run (counted by the platform) */
    uint32_t reply_drops; /* reply lines the link could not take, each dropped whole, since the
                             link came up (client connected, boot); counted by the platform */
    float stream_hz;      /* telemetry rate, 0 = off */
    int finished; /* the last run ended (stopped at rest or reached sim.t_end) */
    int started;  /* a run was prepared (state valid) */
};

/* Defaults loaded, no run. */
void sim_init(struct sim *s);
/* Start a run from the configuration. Returns 0, or ERR_INVALID with a reason when the
 * parameters do not make a physical car or a valid signal chain (nothing changes then). */
int sim_start(struct sim *s, const char **why);
void sim_stop(struct sim *s);
/* Store a parsed parameter value (config.h) into s->cfg; during a run (live parameters) the
 * model inputs follow at once, from the next step on. Every change of s->cfg while a run is
 * prepared must come through here. */
void sim_set_param(struct sim *s, const struct param_value *pv);
/* One model step of the running sim. Returns 0, SIM_ERR_DIVERGED when the step guard ended
 * the run (s->error_why says why), or the tooth engine's TOOTH_ERR_* if it refused the step
 * (the run stops; cannot happen within the checked configuration). */
int sim_step(struct sim *s);
/* A drive-line edge (line 2v = hold of valve v, 2v+1 = vent) at a model tick. Inline: the
 * step drains every captured edge through it. */
static inline void sim_drive_edge(struct sim *s, uint32_t line, uint64_t tick, uint8_t level)
{
    (void)vdec_edge_in(&s->dec, line, tick, level);
}
/* The step guard on s->state as a step left it: NULL, or what left physics (the text
 * s->error_why takes). v_cm_prev: the centre of mass's speed before the step; s->v_cm: after
 * it (set once the state is finite). sim_step runs it inline; this is for its tests. */
const char *sim_guard_of(struct sim *s, float v_cm_prev);
/* Time t (s) as a step count at step dt: t / dt rounded to the nearest step (0 for dt <= 0).
 * In doubles: for run setup and timed events' loading, not for every step. */
uint64_t sim_steps_of(float t, float dt);
/* Model tick at the end of the last step (inline: the step reads it several times). */
static inline uint64_t sim_tick(const struct sim *s) { return s->tick; }
float sim_time_s(const struct sim *s);
/* The steps of the run that passed the step guard (and were counted in s->stats): the tick
 * over ticks_per_step, as sim_step adds one to the other in each of them. */
uint64_t sim_steps_done(const struct sim *s);
/* Set the telemetry rate (0 = off); returns 0 or ERR_RANGE. */
int sim_set_stream(struct sim *s, float hz);
/* Inject (or with an all-zero fault, clear) a fault on pulse output `output` (2k = axle k+1
 * channel A, 2k+1 = channel B); applies at once if a run is prepared. Returns 0,
 * ERR_BAD_VALUE (no such output, or a fault the tooth engine refuses) or ERR_STATE (a
 * channel B output while tooth.channel_b is 0); nothing changes on an error. */
int sim_set_fault(struct sim *s, uint32_t output, const struct tooth_fault *f);
/* Telemetry due after this step. */
int sim_stream_due(const struct sim *s);

#endif
