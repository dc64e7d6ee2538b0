/* Hooks between the HAL's shared pieces and the platform that links them (not for the
 * application). Each is defined once per platform image. */
#ifndef WSP_HAL_COMMON_INTERNAL_H
#define WSP_HAL_COMMON_INTERNAL_H

#include "hal/hal_fault.h"

/* Put every pulse output in its fault state (high-Z) using no RAM state that a fault could
 * have corrupted. Board: pulse.c; QEMU and host: vpin.c; a weak no-op in fault.c for images
 * without pulse outputs (unit tests). */
void hal_plat_outputs_safe(void);

/* Where a capture interrupt taken now would run (the interrupt mask lifted or about to be
 * set, the capture queue or a level read): the platform services its asynchronous
 * drive-line source (QEMU: hal/qemu/linesrc.c, hal_linesrc.h). Returns at once if PRIMASK
 * is set. A weak no-op in crit.c and vpin.c where there is none (board, host). */
void hal_plat_capture_service(void);

/* Last step of the fault handler, after the record is written: board resets, QEMU reports
 * and exits (or resets). Unit-test images use QEMU's. */
void hal_plat_fault_finish(const hal_fault_record_t *rec) __attribute__((noreturn));

#endif
