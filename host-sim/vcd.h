/* Value Change Dump writer for the virtual pin bus (GTKWave, PulseView). Times are timer
 * ticks written in picoseconds (1 ps timescale), so every tick has its own timestamp. */
#ifndef WSP_HOSTSIM_VCD_H
#define WSP_HOSTSIM_VCD_H

#include <stdint.h>
#include <stdio.h>

#define VCD_MAX_SIGNALS 16

struct vcd {
    FILE *f;
    uint32_t timer_hz;
    uint64_t last_tick;
    int started;
    int n;
    uint8_t level[VCD_MAX_SIGNALS];
};

/* Open `path` and declare the signals (names, initial levels); returns 0 or -1. */
int vcd_open(struct vcd *v, const char *path, uint32_t timer_hz, int n, const char *const *names,
             const uint8_t *initial);
/* Signal `sig` takes `level` at `tick`; ticks must not decrease. */
void vcd_change(struct vcd *v, uint64_t tick, int sig, uint8_t level);
void vcd_close(struct vcd *v);

#endif
