/* The emulator application: the same code on the STM32F4 board and in the QEMU image; the
 * platform is chosen by the link (hal/<platform>/), including what sits on the other side of
 * the pins (hal/hal_bench.h: the real ASCU on the board, the virtual ASCU under QEMU).
 *
 * Locking: the main loop runs each command that touches what the step uses (set, stream,
 * fault, status, run, stop, reset, save, load, defaults) under the lock (hal_lock: the step
 * and the UART interrupt held off, the pulse and capture interrupts still running, so no
 * edge is delayed), so the step never sees half a change and `status` reads one consistent
 * state; its reply is buffered meanwhile and sent after. Interrupts are masked whole
 * (hal_crit) only in the HAL's pulse queue and time base, for the capture flush at the
 * epoch latch of a run, and around the main loop's check-then-sleep; `cpu` reports the
 * longest stretch of each kind. Commands that only read the configuration run unlocked,
 * because their replies are long: params, help, version, get (the step writes the
 * configuration only through timed events, one aligned word per parameter, so a reader sees
 * the old or the new value). A run is (re)started with the step interrupt stopped.
 */
#include <string.h>

#include "firmware/app/app.h"

struct sim sim;
static struct shell shell;
struct scenario events;     /* `at T COMMAND`: run by the step, at every run */

/* ---- command dispatch --------------------------------------------------------------------- */

/* The line's first word is `word` (alone: and nothing follows). */
static bool word_is(int n, char *const *tok, const char *word, bool alone)
{
    return n > 0 && strcmp(tok[0], word) == 0 && (!alone || n == 1);
}

static void exec_line(const char *line)
{
    char buf[CMD_LINE_MAX + 1];
    char *tok[CMD_WORDS_MAX];
    int n = cmd_split(line, buf, tok, CMD_WORDS_MAX); /* -1: cmd_exec says why */
    send_telemetry();                     /* what happened before this command, first */
    if (stepping && !run_active()) {
        stop_stepping();
    }
    if (word_is(n, tok, "cpu", true)) {
        cmd_cpu();
        return;
    }
    /* Timed events and comments: the link layer's, as in scenario files and host-sim. */
    if (word_is(n, tok, "at", false) || cmd_is_comment(line)) {
        (void)scenario_line(&events, &sim, line, &uart_out);
        return;
    }
    if (word_is(n, tok, "selftest", false)) {
        cmd_selftest(line);
        return;
    }
    if (word_is(n, tok, "run", true) && !run_active()) {
        cmd_run(line);
        return;
    }
    if (word_is(n, tok, "help", true)) {
        say("platform: cpu (step cycle statistics of this run) | at T COMMAND (timed event of"
            " every run: set of a live parameter, stream, fault, stop) | at clear | at |"
            " selftest loop (outputs jumpered to inputs) | selftest watchdog (resets)\n");
    }
    /* Read-only on the configuration, long replies: no need to hold the step off. */
    if (word_is(n, tok, "params", false) || word_is(n, tok, "help", false) ||
        word_is(n, tok, "version", false) || word_is(n, tok, "get", false)) {
        (void)cmd_exec(&sim, line, &uart_out);
        return;
    }
    reply_hold();
    hal_crit_t c = hal_lock_enter();
    if (stepping && word_is(n, tok, "status", true)) {
        losses_update(&sim);
    }
    int rc = cmd_exec(&sim, line, &uart_out);
    hal_lock_exit(c);
    reply_release();
    if (!run_active()) {
        stop_stepping();                  /* stop, reset: the step has nothing left to do */
    }
    if (rc == 0 && word_is(n, tok, "reset", true)) {
        cmd_counters_reset(&sim);         /* after stop_stepping() read the HAL's counts */
        drops_step = 0u;
        drops_link = 0u;
    }
}

static void input_byte(uint8_t byte)
{
    switch (shell_feed(&shell, byte)) {
    case SHELL_LINE:
        exec_line(shell.line);
        break;
    case SHELL_TOO_LONG:
        cmd_error(&uart_out, ERR_SYNTAX, "line too long");
        break;
    case SHELL_BAD_BYTE:
        cmd_error(&uart_out, ERR_SYNTAX, "non-printable character");
        break;
    case SHELL_NONE:
        break;
    }
}

/* ---- boot --------------------------------------------------------------------------------- */

static void report_reset_and_fault(void)
{
    static const char *const causes[] = {"power", "pin", "software", "watchdog", "brownout",
                                         "lowpower"};
    uint32_t flags = hal_reset_flags();
    if (flags) {
        struct line l = {{0}, 0u};
        put_str(&l, "# reset:");
        for (unsigned i = 0; i < sizeof causes / sizeof causes[0]; i++) {
            if (flags & (1u << i)) {
                put_str(&l, " ");
                put_str(&l, causes[i]);
            }
        }
        line_send(&l);
    }
    hal_fault_record_t r;
    if (hal_fault_last(&r)) {
        struct line l = {{0}, 0u};
        put_str(&l, "# FAULT ");
        put_str(&l, hal_fault_name(r.vector));
        put_kv(&l, " vector=", r.vector);
        put_hex(&l, " pc=", r.pc);
        put_hex(&l, " lr=", r.lr);
        put_hex(&l, " xpsr=", r.xpsr);
        put_hex(&l, " cfsr=", r.cfsr);
        put_hex(&l, " hfsr=", r.hfsr);
        put_hex(&l, " mmfar=", r.mmfar);
        put_hex(&l, " bfar=", r.bfar);
        put_hex(&l, " sp=", r.sp);
        put_kv(&l, " count=", r.count);
        line_send(&l);
        hal_fault_clear();                /* reported once */
    }
}

static void report_clock(int init_rc)
{
    const hal_clock_info_t *ci = hal_clock_info();
    if (init_rc == HAL_ERR_CLOCK) {
        say("# clock: PLL did not lock, running on HSI 16 MHz: run is refused\n");
    } else if (ci->source == HAL_CLOCK_HSI_PLL) {
        say("# clock: no crystal, 168 MHz from HSI (about 1 % frequency error)\n");
    } else if (ci->source == HAL_CLOCK_HSE_PLL) {
        struct line l = {{0}, 0u};
        put_kv(&l, "# clock: crystal osc_hz=", ci->osc_hz);
        put_kv(&l, " pll_m=", ci->pll_m);
        put_kv(&l, " pll_n=", ci->pll_n);
        put_kv(&l, " pll_p=", ci->pll_p);
        put_kv(&l, " pll_q=", ci->pll_q);
        put_kv(&l, " sysclk_hz=", ci->sysclk_hz);
        put_str(&l, ci->css_on ? " clock_security=on" : " clock_security=off");
        line_send(&l);
    }
}

static void report_config(void)
{
    const char *why = "";
    if (config_store_load(&sim.cfg, &why) == 0) {
        say("# config: loaded from storage\n");
    } else {
        say("# config: defaults: ");      /* a refused load changes nothing */
        say(why);
        say("\n");
    }
}

int main(void)
{
    int init_rc = hal_init();
    sim_init(&sim);
    lineout_init(&reply, uart_line, NULL, &sim.reply_drops);
    shell_init(&shell);
    scenario_init(&events);
    report_reset_and_fault();
    report_clock(init_rc);
    report_config();
    (void)hal_wdg_start(APP_WDG_TIMEOUT_MS);
    const char *version = strchr(WSP_VERSION, ' ');
    say("wsp-plant ready ");
    say(version ? version + 1 : WSP_VERSION);
    say(" ");
    say(hal_platform());
    say("\n");
    for (;;) {
        uint8_t rx[64];
        /* Check for input and sleep with interrupts masked (PRIMASK: an interrupt masked by
         * BASEPRI would not end the WFI): an interrupt that arrives in between stays pending
         * and ends the WFI at once, so no byte waits for the next one. The idle tick ends
         * the WFI at least every 10 ms, so the kick below runs while nothing else happens. */
        hal_crit_t c = hal_crit_enter();
        size_t n = hal_uart_read(rx, sizeof rx);
        if (n == 0u && !snap_full && !(stepping && !run_active())) {
            hal_idle();
        }
        hal_crit_exit(c);
        send_telemetry();
        for (size_t i = 0; i < n; i++) {
            input_byte(rx[i]);
        }
        if (stepping && !run_active()) {
            stop_stepping();
        }
        hal_wdg_kick();
    }
}
