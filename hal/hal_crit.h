/* Critical sections: mask all maskable interrupts (PRIMASK) and restore the previous state,
 * so sections nest. Keep them short: pulse edges are hardware-timed, but the next compare is
 * written from an interrupt that a long section delays. Host: no-ops (single-threaded). */
#ifndef WSP_HAL_CRIT_H
#define WSP_HAL_CRIT_H

#include <stdint.h>

typedef uint32_t hal_crit_t;

hal_crit_t hal_crit_enter(void);      /* returns the previous PRIMASK, then masks */
void hal_crit_exit(hal_crit_t saved); /* restores the PRIMASK returned by the matching enter */

#endif
