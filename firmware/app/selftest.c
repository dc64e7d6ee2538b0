/* The board self-tests: `selftest loop` (outputs back through jumpers) and `selftest watchdog`;
 * `selftest stall` and `selftest drive` (the platform's drive-line source, QEMU only). */
#include <string.h>

#include "firmware/app/app.h"
#include "hal/hal_linesrc.h"

/* selftest loop: the pattern's first edge at 1000 ticks (inside the first step), the test
 * given up after 5 s (the pattern takes about 0.15 s), and its verdict: the edges' delay may
 * vary by 2 ticks (input resynchronisation) and be at most 32 ticks (0.4 us: the capture
 * filter's 8 ticks, resynchronisation and the slave timers' start a few ticks after TIM2). */
#define APP_LOOP_START_TICKS 1000u
#define APP_LOOP_TIMEOUT_US 5000000u
#define APP_LOOP_JITTER_OK 2u
#define APP_LOOP_ERROR_OK 32u
/* `selftest loop fast`: gaps of 1.4 us to 36 us, about 9 edges per step per output (72 a
 * step on 8 lines: more than the step takes, HAL_CAPTURE_QUEUE; fewer than the pulse
 * queues hold with the 2-step latency, so no edge is refused on the way out). */
#define APP_LOOP_FAST 14u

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
 * the virtual pin bus), scored edge by edge. Takes about 0.2 s. `selftest loop fast`: the
 * pattern APP_LOOP_FAST times faster, more edges per step than the capture queue takes (a
 * chattering line on every input): it passes if the step stayed bounded (`step_max`) and
 * every edge that did not come back is counted (lost = capture_dropped - capture_masked:
 * each masked stretch ends with one event carrying its last edge, hal_capture.h). */
static void selftest_loop(bool fast)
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
    loop_init_speed(&loop, n, APP_LOOP_START_TICKS,
                    HAL_PULSE_LATENCY_STEPS * (HAL_TICK_HZ / rate), fast ? APP_LOOP_FAST : 1u);
    loop_steps = 0u;
    loop_refused = 0u;
    loop_step_max = 0u;
    loop_active = true;
    if (hal_step_start(rate) != HAL_OK) {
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
    hal_capture_stats_t c1;
    hal_capture_stats(&c1);
    uint32_t masked = c1.masked - c0.masked;
    bool pass = complete && r.lost == 0u && r.extra == 0u && r.bad_level == 0u &&
                lo.edges_late == 0u && lo.edges_dropped == 0u && loop_refused == 0u &&
                lo.capture_dropped == 0u && lo.overcaptures == 0u &&
                r.jitter <= APP_LOOP_JITTER_OK && r.error_max <= APP_LOOP_ERROR_OK;
    if (fast) {
        pass = complete && r.extra == 0u && r.bad_level == 0u && loop_refused == 0u &&
               lo.edges_dropped == 0u && r.lost + masked == lo.capture_dropped + lo.overcaptures;
    }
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
    put_kv(&l, " capture_masked=", masked);
    put_kv(&l, " step_max=", loop_step_max);
    put_kv(&l, " complete=", complete ? 1u : 0u);
    put_str(&l, virt ? " wiring=virtual" : " wiring=jumpers");
    put_str(&l, pass ? " result=pass" : " result=FAIL");
    line_send(&l);
}

/* `selftest stall N` (during a run): the next step runs N step periods long, by the timer, as
 * a heavy step would; the bench must then count one overrun and N - 1 lost periods
 * (`slips`, the `#` line at the run's end, TLM_SLIP), and the run go on in time. */
static void selftest_stall(const char *arg)
{
    long v = 0;
    int rc = parse_int(arg, &v);
    if (rc != NUM_OK) {
        cmd_error(&uart_out, ERR_BAD_VALUE, num_error(rc));
        return;
    }
    if (v < 1 || v > (long)APP_STALL_MAX) {
        cmd_error(&uart_out, ERR_RANGE, "selftest stall N 1..100");
        return;
    }
    if (!run_active()) {
        cmd_error(&uart_out, ERR_STATE, "selftest stall: only during a run");
        return;
    }
    stall_periods = (uint32_t)v;
    say("OK selftest stall\n");
}

/* `selftest drive [MASK HIGH_NS LOW_NS | off]`: the drive lines of MASK (bit k = line k)
 * toggled asynchronously to the step by the platform (hal_linesrc.h), during runs too; then,
 * or alone, what it did. Refused where the lines are real (board). */
static void selftest_drive(char **tok, int n)
{
    hal_linesrc_config_t cfg = {0u, 0u, 0u};
    if (n == 5) {
        long v[3];
        for (int k = 0; k < 3; k++) {
            int rc = parse_int(tok[2 + k], &v[k]);
            if (rc != NUM_OK) {
                cmd_error(&uart_out, ERR_BAD_VALUE, num_error(rc));
                return;
            }
        }
        if (v[0] < 1 || v[0] >= (1L << HAL_CAPTURE_MAX) || v[1] < 1 || v[1] > 1000000000L ||
            v[2] < 1 || v[2] > 1000000000L) {
            cmd_error(&uart_out, ERR_RANGE, "selftest drive MASK 1..255 HIGH_NS LOW_NS 1..1e9");
            return;
        }
        cfg = (hal_linesrc_config_t){(uint32_t)v[0], (uint32_t)v[1], (uint32_t)v[2]};
    } else if (n != 2 && !(n == 3 && strcmp(tok[2], "off") == 0)) {
        cmd_error(&uart_out, ERR_SYNTAX, "usage: selftest drive [MASK HIGH_NS LOW_NS | off]");
        return;
    }
    hal_linesrc_stats_t st;
    if ((n != 2 && !hal_linesrc_set(&cfg)) || !hal_linesrc_stats(&st)) {
        cmd_error(&uart_out, ERR_STATE, "selftest drive: no line source on this platform "
                                        "(the unit is on the pins)");
        return;
    }
    struct line l = {{0}, 0u};
    put_kv(&l, "OK selftest drive mask=", st.cfg.mask);
    put_kv(&l, " high_ns=", st.cfg.high_ns);
    put_kv(&l, " low_ns=", st.cfg.low_ns);
    put_kv(&l, " edges=", st.edges);
    put_kv(&l, " serviced=", st.serviced);
    put_kv(&l, " folded=", st.folded);
    put_kv(&l, " clamped=", st.clamped);
    put_kv(&l, " level=", st.level);
    put_kv(&l, " late_max_ns=", st.late_max_ns);
    line_send(&l);
}

void cmd_selftest(const char *line)
{
    char buf[CMD_LINE_MAX + 1];
    char *tok[5];
    int n = cmd_split(line, buf, tok, 5);
    if (n >= 2 && strcmp(tok[1], "drive") == 0) {
        selftest_drive(tok, n);
        return;
    }
    if (n == 3 && strcmp(tok[1], "stall") == 0) {
        selftest_stall(tok[2]);
        return;
    }
    if (n == 3 && strcmp(tok[1], "loop") == 0 && strcmp(tok[2], "fast") == 0) {
        if (run_active()) {
            cmd_error(&uart_out, ERR_BUSY, "selftest: stop the run first");
            return;
        }
        selftest_loop(true);
        return;
    }
    if (n != 2) {
        cmd_error(&uart_out, ERR_SYNTAX, "usage: selftest loop [fast] | selftest watchdog | "
                                         "selftest stall N | selftest drive ...");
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
        selftest_loop(false);
        return;
    }
    cmd_error(&uart_out, ERR_BAD_VALUE, "selftest: loop or watchdog");
}
