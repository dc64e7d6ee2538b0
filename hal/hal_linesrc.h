/* A test signal on the drive-line inputs, asynchronous to the step (`selftest drive`): the
 * lines of a mask toggle together, high for high_ns and low for low_ns of the platform's
 * clock, whatever the application is doing, so edges arrive between runs, during a run's
 * start and while the step drains, as a real unit's do on the board.
 *
 * QEMU (hal/qemu/linesrc.c): the lines run on TIM2's emulated time (less the periods QEMU
 * skips in WFI, as the step's clock). An edge is serviced where the board's capture interrupt
 * would be taken: when the interrupt mask is lifted or about to be set (hal_crit_*,
 * hal_lock_exit) and when the application reads the capture queue or a level; it is stamped
 * with its own time against the epoch in force then, as the capture ISR does
 * (hal_capture.h), and queued on the virtual pin bus (counted, masked and dropped there as
 * the board's driver does). A line whose capture interrupt is off costs nothing per edge: its
 * edges are counted here as `folded` and only its last one is handed to the bus.
 * Board: nothing (the unit is on the pins): hal_linesrc_set() returns false. */
#ifndef WSP_HAL_LINESRC_H
#define WSP_HAL_LINESRC_H

#include <stdbool.h>
#include <stdint.h>

typedef struct {
    uint32_t mask;       /* bit per drive line; 0 = off (the lines keep their levels) */
    uint32_t high_ns;    /* each high phase, ns of the platform's clock (>= 1) */
    uint32_t low_ns;     /* each low phase (>= 1); the first edge goes high after it */
} hal_linesrc_config_t;

typedef struct {
    hal_linesrc_config_t cfg;
    uint64_t edges;      /* level changes made, all lines */
    uint64_t serviced;   /* of them handed to the capture path one by one */
    uint64_t folded;     /* of them on lines whose capture interrupt was off: not seen */
    uint32_t clamped;    /* of the serviced, those made before the epoch in force when they
                            were serviced (a run started meanwhile): stamped at tick 0 */
    uint32_t level;      /* bit per line: its level now */
    uint32_t late_max_ns; /* longest wait from an edge to its servicing (a masked stretch) */
} hal_linesrc_stats_t;

/* Start (mask != 0: the counters restart, the mask's lines go low first) or stop (mask 0:
 * the lines and the counters stay as they are) the source. false where there is none
 * (board) or the config is out of range. */
bool hal_linesrc_set(const hal_linesrc_config_t *cfg);

/* What it did since it was set; false (and zeros) where there is none. */
bool hal_linesrc_stats(hal_linesrc_stats_t *st);

#endif
