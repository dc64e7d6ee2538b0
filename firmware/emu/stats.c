#include "firmware/emu/stats.h"

void stats_reset(struct run_stats *st, float v0)
{
    *st = (struct run_stats){0};
    st->v0 = v0;
}
