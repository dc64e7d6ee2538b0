/* No drive-line test source on the board: the unit under test is on the pins (hal_linesrc.h). */
#include <string.h>

#include "hal/hal_linesrc.h"

bool hal_linesrc_set(const hal_linesrc_config_t *cfg)
{
    (void)cfg;
    return false;
}

bool hal_linesrc_stats(hal_linesrc_stats_t *st)
{
    memset(st, 0, sizeof *st);
    return false;
}
