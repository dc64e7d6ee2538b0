/* QEMU's asynchronous drive-line source (hal_linesrc.h). QEMU's timers raise no capture
 * interrupt, so the edges are made where the board's capture ISR could first run after
 * them: hal_plat_capture_service(), called by the critical sections and the capture reads.
 * Each edge is stamped with its own time on the step's clock against the epoch of the
 * moment it is serviced, as the ISR stamps a capture (hal/stm32f4/capture.c). */
#include "hal/common/hal_internal.h"
#include "hal/common/timecalc.h"
#include "hal/hal_capture.h"
#include "hal/hal_linesrc.h"
#include "hal/hal_vpin.h"
#include "hal/qemu/hal_qemu.h"

#include <string.h>

static hal_linesrc_stats_t src;
static uint64_t next_ns;         /* virtual time of the next level change */

static uint32_t primask_get(void)
{
    uint32_t m;
    __asm__ volatile("mrs %0, primask" : "=r"(m));
    return m;
}

/* PRIMASK set without hal_crit_enter(), whose hook would call back in here. */
static uint32_t irq_off(void)
{
    uint32_t m = primask_get();
    __asm__ volatile("cpsid i" ::: "memory");
    return m;
}

static void irq_restore(uint32_t m) { __asm__ volatile("msr primask, %0" : : "r"(m) : "memory"); }

static uint64_t phase_ns(uint32_t level) { return level ? src.cfg.high_ns : src.cfg.low_ns; }

/* Every line of the mask to `level`, changed at virtual time t, as the ISR would queue it. */
static void drive_all(uint64_t t, uint32_t level)
{
    uint64_t at = hal_qemu_step_clock_at(t);
    uint64_t epoch = hal_qemu_step_epoch();
    uint64_t tick = timecalc_since(at, epoch);
    src.clamped += at < epoch ? (uint32_t)__builtin_popcount(src.cfg.mask) : 0u;
    for (unsigned line = 0; line < HAL_CAPTURE_MAX; line++) {
        if (src.cfg.mask & (1u << line)) {
            (void)hal_vpin_drive(line, tick, level != 0u);   /* full or off: counted there */
            src.serviced++;
        }
    }
}

/* Every line's capture off: the changes up to `now` in closed form, only the last one handed
 * to the bus if it leaves the level changed (so the level the line's capture takes up again
 * with is right, hal_capture.h; its tick that of an edge to that level). */
static void fold(uint64_t now, uint32_t lines)
{
    uint32_t level = src.level != 0u;
    uint64_t last;
    uint64_t n = timecalc_toggles(&next_ns, &level, src.cfg.high_ns, src.cfg.low_ns, now, &last);
    src.edges += n * lines;
    src.folded += (n - 1u) * lines;
    src.folded += (n & 1u) ? 0u : lines;    /* an even count leaves the level: none handed on */
    if (n & 1u) {
        src.level = level ? src.cfg.mask : 0u;
        drive_all(last, level);
    }
}

/* The edges due now, with interrupts enabled and the source on. */
__attribute__((noinline)) static void service_due(void)
{
    uint32_t m = irq_off();                     /* as the ISR: the step cannot preempt it */
    uint64_t now = hal_qemu_vtime_ns();
    if (now >= next_ns) {
        uint32_t late = now - next_ns > UINT32_MAX ? UINT32_MAX : (uint32_t)(now - next_ns);
        src.late_max_ns = late > src.late_max_ns ? late : src.late_max_ns;
        uint32_t lines = (uint32_t)__builtin_popcount(src.cfg.mask);
        while (now >= next_ns) {
            if ((hal_vpin_masked_lines() & src.cfg.mask) == src.cfg.mask) {
                fold(now, lines);
                break;
            }
            uint32_t level = src.level != 0u ? 0u : 1u;
            src.level = level ? src.cfg.mask : 0u;
            src.edges += lines;
            drive_all(next_ns, level);
            next_ns += phase_ns(level);
        }
    }
    irq_restore(m);
}

/* Out of line what only a running source needs: most calls find it off. */
void hal_plat_capture_service(void)
{
    if (src.cfg.mask != 0u && primask_get() == 0u) {
        service_due();
    }
}

bool hal_linesrc_set(const hal_linesrc_config_t *cfg)
{
    if (cfg->mask >= (1u << HAL_CAPTURE_MAX) ||
        (cfg->mask != 0u && (cfg->high_ns == 0u || cfg->low_ns == 0u))) {
        return false;
    }
    uint32_t m = irq_off();
    if (cfg->mask == 0u) {
        src.cfg.mask = 0u;                  /* stopped: the lines and counters stay */
    } else {
        memset(&src, 0, sizeof src);
        src.cfg = *cfg;
        uint64_t now = hal_qemu_vtime_ns();
        uint64_t tick = timecalc_since(hal_qemu_step_clock_at(now), hal_qemu_step_epoch());
        for (unsigned line = 0; line < HAL_CAPTURE_MAX; line++) {
            if ((cfg->mask & (1u << line)) && hal_capture_level(line)) {
                (void)hal_vpin_drive(line, tick, false);
                src.edges++;
                src.serviced++;
            }
        }
        next_ns = now + cfg->low_ns;
    }
    irq_restore(m);
    return true;
}

bool hal_linesrc_stats(hal_linesrc_stats_t *st)
{
    uint32_t m = irq_off();
    *st = src;
    irq_restore(m);
    return true;
}
