/* The board self-tests: `selftest loop` (outputs back through jumpers) and `selftest watchdog`. */
#include <string.h>

#include "firmware/app/app.h"

/* selftest loop: the pattern's first edge at 1000 ticks (inside the first step), the test
 * given up after 5 s (the pattern takes about 0.15 s), and its verdict: the edges' delay may
 * vary by 2 ticks (input resynchronisation) and be at most 32 ticks (0.4 us: the capture
 * filter's 8 ticks, resynchronisation and the slave timers' start a few ticks after TIM2). */
#define APP_LOOP_START_TICKS 1000u
#define APP_LOOP_TIMEOUT_US 5000000u
#define APP_LOOP_JITTER_OK 2u
#define APP_LOOP_ERROR_OK 32u

/* ---- board self-tests ---------------------------------------------------------------------- */

/* `selftest watchdog`: the main loop stops kicking (interrupts stay on); the watchdog must
 * reset the board within its period, and the boot report then names it. */
static void selftest_watchdog(void)
{
    struct line l = {{0}, 0u};
    put_kv(&l, "OK selftest watchdog: kicks stopped, reset within ", APP_WDG_TIMEOUT_MS);
    put_str(&l, " ms (the boot report names the watchdog)");
    line_send(&l);
    (void)hal_uart_flush(APP_TX_WAIT_MS);
    for (;;) {                            /* hung, as a busy main loop would be */
    }
}

/* The HAL's name of pulse output o ("1a".."4a", "1b".."4b", as `fault`) and drive line k. */
static void put_output(struct line *l, uint32_t o)
{
    put_kv(l, "", o < 4u ? o + 1u : o - 3u);
    put_str(l, o < 4u ? "a" : "b");
}

static void put_line_name(struct line *l, uint32_t k)
{
    put_kv(l, "valve ", k / 2u + 1u);
    put_str(l, k % 2u ? " vent" : " hold");
}

/* `selftest loop`: loopcheck.h's pattern on every output, back through the jumpers (QEMU:
 * the virtual pin bus), scored edge by edge. Takes about 0.2 s. */
static void selftest_loop(void)
{
    uint32_t n = hal_pulse_count() < hal_capture_count() ? hal_pulse_count()
                                                         : hal_capture_count();
    uint32_t rate = HAL_STEP_RATE_DEFAULT_HZ;
    hal_pulse_reset();
    open_want = 0u;
    open_now = 0u;
    bool virt = hal_bench_loopback();
    hal_capture_event_t ev;
    while (hal_capture_pop(&ev)) {
    }
    hal_capture_stats_t c0;
    hal_uart_stats_t u0;
    hal_capture_stats(&c0);
    hal_uart_stats(&u0);
    loop_init(&loop, n, APP_LOOP_START_TICKS, HAL_PULSE_LATENCY_STEPS * (HAL_TICK_HZ / rate));
    loop_steps = 0u;
    loop_refused = 0u;
    loop_active = true;
    if (hal_step_start(rate) == 0u) {
        loop_active = false;
        hal_bench_stop();
        cmd_error(&uart_out, ERR_STATE, "selftest loop: step timer refused: the clock is not at"
                                        " 168 MHz (see the boot report)");
        return;
    }
    uint64_t t0 = hal_uptime_us();
    while (loop_active && hal_uptime_us() - t0 < APP_LOOP_TIMEOUT_US) {
        hal_idle();
        hal_wdg_kick();
    }
    hal_step_stop();
    bool complete = !loop_active;
    loop_active = false;
    hal_bench_stop();
    struct sim_losses lo = losses_since(&c0, &u0);
    hal_pulse_reset();                    /* outputs low again */
    struct loop_result r;
    loop_result(&loop, &r);
    struct line l = {{0}, 0u};
    for (uint32_t o = 0; o < n; o++) {
        if (loop_lost(&loop, o) != 0u || loop.out[o].bad_level != 0u) {
            put_str(&l, "# selftest loop: output ");
            put_output(&l, o);
            put_str(&l, " -> ");
            put_line_name(&l, o);
            put_kv(&l, ": sent ", loop.out[o].pushed);
            put_kv(&l, " captured ", loop.out[o].captured);
            put_kv(&l, " lost ", loop_lost(&loop, o));
            put_kv(&l, " bad_level ", loop.out[o].bad_level);
            line_send(&l);
        }
    }
    bool pass = complete && r.lost == 0u && r.extra == 0u && r.bad_level == 0u &&
                lo.edges_late == 0u && lo.edges_dropped == 0u && loop_refused == 0u &&
                lo.capture_dropped == 0u && lo.overcaptures == 0u &&
                r.jitter <= APP_LOOP_JITTER_OK && r.error_max <= APP_LOOP_ERROR_OK;
    put_kv(&l, "OK selftest loop outputs=", n);
    put_kv(&l, " sent=", r.sent);
    put_kv(&l, " captured=", r.captured);
    put_kv(&l, " lost=", r.lost);
    put_kv(&l, " extra=", r.extra);
    put_kv(&l, " bad_level=", r.bad_level);
    put_kv(&l, " error_max=", r.error_max);
    put_kv(&l, " jitter=", r.jitter);
    put_str(&l, " delay_min=");
    put_str(&l, r.delay_min < 0 ? "-" : "");
    put_u64(&l, (uint64_t)(r.delay_min < 0 ? -(int64_t)r.delay_min : r.delay_min));
    put_str(&l, " delay_max=");
    put_str(&l, r.delay_max < 0 ? "-" : "");
    put_u64(&l, (uint64_t)(r.delay_max < 0 ? -(int64_t)r.delay_max : r.delay_max));
    put_kv(&l, " late=", lo.edges_late);
    put_kv(&l, " refused=", loop_refused);
    put_kv(&l, " capture_dropped=", lo.capture_dropped);
    put_kv(&l, " overcaptures=", lo.overcaptures);
    put_kv(&l, " complete=", complete ? 1u : 0u);
    put_str(&l, virt ? " wiring=virtual" : " wiring=jumpers");
    put_str(&l, pass ? " result=pass" : " result=FAIL");
    line_send(&l);
}

void cmd_selftest(const char *line)
{
    char buf[CMD_LINE_MAX + 1];
    char *tok[3];
    int n = cmd_split(line, buf, tok, 3);
    if (n != 2) {
        cmd_error(&uart_out, ERR_SYNTAX, "usage: selftest loop | selftest watchdog");
        return;
    }
    if (run_active()) {
        cmd_error(&uart_out, ERR_BUSY, "selftest: stop the run first");
        return;
    }
    if (strcmp(tok[1], "watchdog") == 0) {
        selftest_watchdog();
    }
    if (strcmp(tok[1], "loop") == 0) {
        selftest_loop();
        return;
    }
    cmd_error(&uart_out, ERR_BAD_VALUE, "selftest: loop or watchdog");
}
