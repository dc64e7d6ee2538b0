/* host-sim's bench: the firmware's pin path (firmware/emu/pins.h) on the virtual pin bus
 * (hal/common/vpin.c) with the virtual bench (firmware/vascu/bench.h), the same code the
 * QEMU image links: each step's pulse edges leave the outputs two steps after their model
 * time, the virtual ASCU (with wsp=ref) sees them then, and its drive lines come back
 * through the capture queue, stamped with the ticks of its control cycles, into the valve
 * decoder at the next step. With wsp=off the drive lines stay low (valves in fill). The VCD
 * recorder is attached to the pins: it writes what leaves and enters them, when. */
#ifndef WSP_HOSTSIM_BENCH_H
#define WSP_HOSTSIM_BENCH_H

#include "firmware/emu/pins.h"
#include "firmware/emu/sim.h"
#include "firmware/link/cmd.h"
#include "firmware/link/scenario.h"
#include "hal/hal_bench.h"
#include "host-sim/vcd.h"

struct bench {
    struct pins_counts counts;
};

/* After sim_start(): the pins connected for the run (vcd NULL: no recording; else opened on
 * `path` with every pin of this configuration: axleN_a, axleN_b with tooth.channel_b 1,
 * valveN_hold, valveN_vent per valve, in the timescale of vcd.h). 0, or -1 if the VCD
 * cannot be written (the pins are connected all the same). */
int bench_init(struct bench *b, struct sim *s, struct vcd *vcd, const char *path,
               uint64_t timescale_ps);
/* One step as the firmware's step interrupt runs it: the captured drive-line events in, the
 * timed events due (their replies to `out`), sim_step(), the pulse edges out, the bench up to
 * the next step. Returns sim_step()'s result. */
int bench_step(struct bench *b, struct sim *s, struct scenario *sc, const struct cmd_out *out);

#endif
