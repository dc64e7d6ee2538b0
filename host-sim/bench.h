/* The virtual bench: what the board's timers and pins do, in software. After every model
 * step the tooth engine turns the wheel angles into pulse edges at the board's timer clock;
 * the edges go to the virtual pin bus (VCD recorder, virtual ASCU); the ASCU's drive lines
 * come back as timestamped edges into the valve decoder, whose states the pneumatics use in
 * the next step. With wsp=off the drive lines stay low (valves in fill). */
#ifndef WSP_HOSTSIM_BENCH_H
#define WSP_HOSTSIM_BENCH_H

#include "firmware/sim.h"
#include "firmware/tooth.h"
#include "firmware/valve.h"
#include "host-sim/vascu.h"
#include "host-sim/vcd.h"

#define BENCH_TIMER_HZ 84000000u /* the board's 32-bit timers: 84 MHz */
#define BENCH_EDGE_CAP 512

struct bench {
    struct tooth_engine tooth;
    struct vdec dec;
    struct vascu ascu;
    struct vcd *vcd; /* NULL: no recording */
    uint64_t ticks_per_step;
    uint32_t n_valves;
    uint8_t hold[VDEC_MAX_VALVES], vent[VDEC_MAX_VALVES]; /* drive-line levels */
    uint32_t fault_steps; /* steps with a valve in drive-line FAULT */
    struct tooth_edge edges[BENCH_EDGE_CAP];
};

/* After sim_start(). Returns 0, or -1 with *why (e.g. sim.dt not a whole number of ticks). */
int bench_init(struct bench *b, struct sim *s, struct vcd *vcd, const char **why);
/* Open a VCD with the bench's signal names (axleN_a, axleN_b, valveN_hold, valveN_vent). */
int bench_vcd_open(struct bench *b, struct vcd *v, const struct sim *s, const char *path);
/* After sim_step(): pulses, ASCU, decoder; sets s->in.valve. Returns 0, -1 on an engine error. */
int bench_step(struct bench *b, struct sim *s);

#endif
