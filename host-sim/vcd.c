#include "host-sim/vcd.h"

static char code_of(int sig) { return (char)('!' + sig); }

int vcd_open(struct vcd *v, const char *path, uint32_t timer_hz, int n, const char *const *names,
             const uint8_t *initial)
{
    *v = (struct vcd){0};
    if (n > VCD_MAX_SIGNALS) return -1;
    v->f = fopen(path, "w");
    if (!v->f) return -1;
    v->timer_hz = timer_hz;
    v->n = n;
    fprintf(v->f, "$version wsp-plant host-sim $end\n$timescale 1 ps $end\n");
    fprintf(v->f, "$comment timer clock %lu Hz: one tick = %.3f ps $end\n",
            (unsigned long)timer_hz, 1e12 / (double)timer_hz);
    fprintf(v->f, "$scope module wsp_plant $end\n");
    for (int i = 0; i < n; i++) {
        fprintf(v->f, "$var wire 1 %c %s $end\n", code_of(i), names[i]);
    }
    fprintf(v->f, "$upscope $end\n$enddefinitions $end\n#0\n$dumpvars\n");
    for (int i = 0; i < n; i++) {
        v->level[i] = initial[i] ? 1 : 0;
        fprintf(v->f, "%d%c\n", v->level[i], code_of(i));
    }
    fprintf(v->f, "$end\n");
    return 0;
}

void vcd_change(struct vcd *v, uint64_t tick, int sig, uint8_t level)
{
    if (!v->f || sig < 0 || sig >= v->n) return;
    level = level ? 1 : 0;
    if (v->level[sig] == level) return;
    if (tick != v->last_tick || !v->started) {
        /* ps = tick * 1e12 / f in integers: whole seconds, then the remainder (f is a
         * multiple of 4 kHz, so 1e12/4000 over f/4000 is exact up to the final rounding). */
        uint64_t q = tick / v->timer_hz, r = tick % v->timer_hz;
        uint64_t ps = q * 1000000000000ull + r * (1000000000000ull / 4000u) / (v->timer_hz / 4000u);
        fprintf(v->f, "#%llu\n", (unsigned long long)ps);
        v->last_tick = tick;
        v->started = 1;
    }
    fprintf(v->f, "%d%c\n", level, code_of(sig));
    v->level[sig] = level;
}

void vcd_close(struct vcd *v)
{
    if (v->f) fclose(v->f);
    v->f = NULL;
}
