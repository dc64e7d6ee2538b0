/* The virtual bench: what the board's pins carry, in software. The sim's pulse edges of
 * each step go to the virtual pin bus (VCD recorder, virtual ASCU); the ASCU's drive lines
 * come back as timestamped edges into the sim's valve decoder. With wsp=off the drive lines
 * stay low (valves in fill). */
#ifndef WSP_HOSTSIM_BENCH_H
#define WSP_HOSTSIM_BENCH_H

#include "firmware/emu/sim.h"
#include "firmware/vascu/vascu.h"
#include "host-sim/vcd.h"

struct bench {
    struct vascu ascu;
    struct vcd *vcd; /* NULL: no recording */
    uint32_t n_valves;
    uint8_t hold[VDEC_MAX_VALVES], vent[VDEC_MAX_VALVES]; /* drive-line levels */
};

/* After sim_start(). */
void bench_init(struct bench *b, const struct sim *s);
/* Record every pin of this configuration to a VCD (axleN_a, axleN_b with tooth.channel_b 1,
 * valveN_hold, valveN_vent per valve) in the timescale (vcd.h); 0 or -1. */
int bench_vcd_open(struct bench *b, struct vcd *v, const struct sim *s, const char *path,
                   uint64_t timescale_ps);
/* After sim_step(): this step's pulse edges to the pins, the ASCU's drive lines back. */
void bench_step(struct bench *b, struct sim *s);

#endif
