/* The step's pins: what lies between the model step and the platform's pulse outputs
 * (hal_pulse.h), drive-line captures (hal_capture.h) and bench (hal_bench.h). The board and
 * QEMU application (firmware/app/) and host-sim (host-sim/bench.c) run this one path, so the
 * pulse latency, the queues and the capture stamps are the same everywhere.
 *
 * A run, with the step stopped: pins_connect() after sim_start() (outputs reset, the bench
 * connected), then pins_capture_start() where the time base's epoch is latched (capture
 * queue emptied, lines already energised into the valve decoder at tick 0), then
 * pins_prime() (each output to the tooth engine's level at 0). Each step, in
 * this order:
 *   pins_in()      the drive-line events captured so far into the valve decoder
 *   (the timed events, sim_step())
 *   pins_out()     the step's tooth edges to the pulse outputs
 *   pins_bench()   the bench (the virtual ASCU, where there is one) up to when the next step
 *                  runs: what a unit on the pins has done by then is what that step reads */
#ifndef WSP_FIRMWARE_PINS_H
#define WSP_FIRMWARE_PINS_H

#include <stdint.h>

#include "firmware/emu/sim.h"
#include "hal/hal_capture.h"
#include "hal/hal_pulse.h"

/* Drive-line events the step takes at most: while it drains, the capture interrupts may
 * refill the queue (a chattering line), so the drain stops after one queue's worth and leaves
 * the rest for the next step; a line whose event finds the queue full is turned off meanwhile
 * (hal_capture.h), so the step and the interrupts stay bounded whatever the lines do. 64 a
 * step is 640,000 edges/s over all lines: every line's coil drive chopped at 40 kHz. */
#define PINS_CAPTURE_PER_STEP HAL_CAPTURE_QUEUE
/* Events pins_in() takes at once (hal_capture_take()), on the stack: PINS_CAPTURE_PER_STEP is a
 * whole number of takes. */
#define PINS_CAPTURE_TAKE HAL_CAPTURE_TAKE
_Static_assert(PINS_CAPTURE_PER_STEP % PINS_CAPTURE_TAKE == 0u,
               "pins_in: PINS_CAPTURE_PER_STEP a whole number of takes");

struct pins_counts {
    uint32_t pulse_refused;   /* hal_pulse_push refusals (queue full, output not on this pinout) */
    uint32_t capture_events;  /* drive-line events handed to the valve decoder */
    uint32_t capture_ahead;   /* drive-line events refused: stamped > 2 steps ahead */
    uint32_t capture_deferred; /* steps that took PINS_CAPTURE_PER_STEP events, leaving the rest */
    uint32_t capture_late;    /* events taken a step or more after their own step period */
};

/* The pulse output of tooth-engine output o (2k = axle k channel A, 2k+1 = channel B). */
static inline unsigned pins_pulse_out(uint32_t o)
{
    return HAL_PULSE_OF_SIGNAL(o);
}

/* Outputs begun (levels kept, nothing pending, statistics cleared) and the bench connected for the
 * run: with `wsp ref` the virtual ASCU where the platform has one (hal_bench_start), else
 * nothing (hal_bench_stop). The unit assumes the nominal diameter, 2 x wheel.radius. */
void pins_connect(const struct sim *s);
/* Capture events from before the run dropped; lines already high enter the valve decoder as
 * edges at tick 0 (valve.h). */
void pins_capture_start(struct sim *s);
/* The run's first state, set at its epoch (model tick 0) before the first step: each output
 * goes straight from the level it holds to the tooth engine's at the start (faults of the
 * configuration applied: the first step's transition edge then changes nothing), with one
 * edge at model tick 0, so it leaves with the latency like the run's other edges (the unit's
 * first period is then right); no edge where the level does not change. Open or driven as
 * the fault says, at once. Returns the outputs left open (bit o: tooth-engine output o). */
uint32_t pins_prime(const struct sim *s);
void pins_in(struct sim *s, struct pins_counts *c);
void pins_out(const struct sim *s, struct pins_counts *c);
void pins_bench(const struct sim *s);

#endif
