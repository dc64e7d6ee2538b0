/* Virtual pin bus: the other side of hal_pulse.h and hal_capture.h on platforms without pins
 * (QEMU, host). The virtual ASCU or a recorder links against it; the board has no
 * implementation (using it in a board image is a link error, on purpose).
 *
 * Pulse side: when a consumer is attached, every edge the application pushes is queued per
 * output, stamped with its emission time (model tick + hal_pulse_latency_ticks(), as the board
 * would put it on the pin), for hal_vpin_pulse_pop(). A full queue refuses the push just as
 * the board's does. With no consumer attached the bus is a sink: edges only update the pin
 * state (level, edge count), so an application running alone never sees a full queue.
 * Drive side: hal_vpin_drive() injects a drive-line edge, which the application reads back
 * with hal_capture_pop(). */
#ifndef WSP_HAL_VPIN_H
#define WSP_HAL_VPIN_H

#include <stdbool.h>
#include <stdint.h>

#include "hal/hal_pulse.h"

typedef struct {
    uint64_t tick;      /* emission time, model ticks (pulse) */
    uint8_t index;      /* output index */
    uint8_t level;
} hal_vpin_edge_t;

typedef struct {
    uint8_t level;      /* level after the last edge pushed (less those a stop took back) */
    uint8_t open;       /* hal_pulse_set_open() state */
    uint32_t edges;     /* level changes since hal_pulse_reset() or hal_pulse_begin(): pushed
                           ones (less those a stop took back) and hal_pulse_set_level ones */
    uint64_t last_tick; /* emission time of the last of them */
} hal_vpin_pin_t;

/* Attach (queue edges for hal_vpin_pulse_pop) or detach (sink) the consumer; either way the
 * queues are emptied. */
void hal_vpin_attach(bool attached);

/* Oldest queued edge of output out; false if none. */
bool hal_vpin_pulse_pop(unsigned out, hal_vpin_edge_t *edge);
/* The oldest queued edge of every output whose bit in skip is clear and whose queue holds
 * one, into edge[out]; returns the outputs popped (bit per output). */
uint32_t hal_vpin_pulse_pop_each(uint32_t skip, hal_vpin_edge_t edge[HAL_PULSE_MAX]);

void hal_vpin_pulse_pin(unsigned out, hal_vpin_pin_t *pin);

/* Inject an edge on drive line `line` at model tick `tick`. Returns false if the capture
 * queue is full or the line is out of range (the application sees it counted as dropped). */
bool hal_vpin_drive(unsigned line, uint64_t tick, bool level);

/* The lines whose capture is off (bit per line: an event found the queue full,
 * hal_capture.h): their edges are dropped until hal_capture_pop() has freed half the queue. */
uint32_t hal_vpin_masked_lines(void);

#endif
