/* The emulator application: the same code on the STM32F4 board and in the QEMU image; the
 * platform is chosen by the link (hal/<platform>/), including what sits on the other side of
 * the pins (hal/hal_bench.h: the real ASCU on the board, the virtual ASCU under QEMU).
 *
 * Two contexts share struct sim:
 *   step interrupt (app_step_irq, lowest priority, sim.dt period): drive-line events in,
 *     one model step, its pulse edges out, the virtual ASCU (QEMU), cycle statistics, and
 *     when telemetry is due a snapshot of struct sim for the main loop. It never waits:
 *     every HAL call it makes is bounded.
 *   main loop: UART bytes -> command lines -> cmd_exec, replies, telemetry lines formatted
 *     from the snapshot, run start and stop, watchdog, idle.
 * Telemetry is formatted in the main loop because a line costs about 21000 instructions
 * (64-bit decimal conversions: more than a whole model step, more than a 100 us period at
 * 168 MHz), while copying the snapshot costs the step a few hundred. A line due while the
 * previous snapshot is still being sent, or that the UART cannot take whole, is dropped and
 * counted (sim.tx_drops); the sequence number goes on, so the host sees the gap.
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
 * The UART carries complete lines only: replies are written a line at a time and telemetry
 * a line at a time, each with one all-or-nothing hal_uart_write(), so they never interleave
 * inside a line. Lines starting with '#' are information (boot report, run stopped by the
 * overrun guard, a timed event refused); a client can ignore them.
 * Timed events: `at T COMMAND` lines (as in scenario files) are queued before a run and run
 * by the step itself, before the model step at run time T, at every run from its start: so a
 * scenario file sent line by line reproduces host-sim's run exactly, whatever the link's
 * timing. Only what may change during a run is accepted (set of a live parameter, stream,
 * fault, stop), and only before the run. */
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "firmware/link/cmd.h"
#include "firmware/emu/config.h"
#include "firmware/link/lineout.h"
#include "firmware/app/loopcheck.h"
#include "firmware/link/scenario.h"
#include "firmware/link/shell.h"
#include "firmware/emu/sim.h"
#include "firmware/link/telemetry.h"
#include "firmware/signal/tooth.h"
#include "hal/hal_bench.h"
#include "hal/hal_board.h"
#include "hal/hal_capture.h"
#include "hal/hal_crit.h"
#include "hal/hal_fault.h"
#include "hal/hal_pulse.h"
#include "hal/hal_status.h"
#include "hal/hal_time.h"
#include "hal/hal_uart.h"
#include "hal/hal_wdg.h"

/* The main loop kicks at least every few ms (its waits for UART space kick too, and a
 * flash erase feeds the watchdog itself): 500 ms leaves the LSI's 0.7x tolerance a wide
 * margin. */
#define APP_WDG_TIMEOUT_MS 500u
/* A reply line waits this long for UART space before it is dropped (cannot happen unless
 * the transmitter is stuck: 2 KB drain in 180 ms at 115200 baud). */
#define APP_TX_WAIT_MS 300u
#define APP_REPLY_CAP 1024u
/* Stop a run whose steps overrun back to back for this long (time, not steps: a step that
 * overruns by several periods counts them all): the CPU cannot keep up with sim.dt, the
 * outputs are no longer real time, and the main loop (which only runs between steps) would
 * starve until the watchdog resets the board, 0.34 s at the LSI's fastest. */
#define APP_OVERRUN_GUARD_US 200000u
/* selftest loop: the pattern's first edge at 1000 ticks (inside the first step), the test
 * given up after 5 s (the pattern takes about 0.15 s), and its verdict: the edges' delay may
 * vary by 2 ticks (input resynchronisation) and be at most 32 ticks (0.4 us: the capture
 * filter's 8 ticks, resynchronisation and the slave timers' start a few ticks after TIM2). */
#define APP_LOOP_START_TICKS 1000u
#define APP_LOOP_TIMEOUT_US 5000000u
#define APP_LOOP_JITTER_OK 2u
#define APP_LOOP_ERROR_OK 32u

static struct sim sim;
static struct shell shell;
static struct scenario events;     /* `at T COMMAND`: run by the step, at every run */

/* ---- step statistics: written by the step, read by the main loop with interrupts masked -- */
struct step_stats {
    uint32_t steps;        /* steps measured (running steps of this run) */
    uint64_t sum;          /* hal_cycles() counts of the step work: drive-line events in,
                              timed events, model, edges out; the bench and telemetry excluded */
    uint32_t max;
    uint32_t max_step;     /* model step number of the longest one */
    uint64_t bench_sum;    /* counts of hal_bench_step(): the virtual ASCU under QEMU (on the
                              board the unit under test is outside the chip: nothing runs) */
    uint32_t bench_max;
    uint32_t tlm_lines;    /* telemetry lines formatted */
    uint64_t tlm_sum;      /* counts spent formatting and queueing them */
    uint32_t tlm_max;
    uint32_t pulse_refused;   /* hal_pulse_push refusals (queue full, output not on this pinout) */
    uint32_t capture_events;  /* drive-line events handed to the valve decoder */
    uint32_t capture_ahead;   /* drive-line events refused: stamped > 2 steps ahead */
};

static struct step_stats stats;
static uint32_t tlm_seq;
static uint32_t step_rate_hz;
static bool overrun_streak;      /* the last steps overran back to back ... */
static uint64_t streak_t0;       /* ... since this hal_uptime_us() */
static volatile bool guard_stopped;
static volatile bool prime;       /* next step is a run's first: set the pins' start levels */
static bool stepping;             /* main loop: the step interrupt is started */
static uint32_t open_want; /* open-circuit state computed by the last step, bit per output */
static uint32_t open_now;  /* as applied to the pins */
static char tlm_buf[TLM_LINE_MAX];
/* The telemetry snapshot: struct sim without its edge buffer (tlm_format() does not read the
 * edges), handed from the step to the main loop. */
static struct sim snap;
static uint32_t snap_seq, snap_extra;
static volatile bool snap_full;        /* set by the step, cleared by the main loop */
static uint32_t drops_step;            /* lines not handed over: snapshot still busy */
static volatile uint32_t drops_link;   /* lines the UART refused (main loop) */
/* The run's last line found the snapshot busy: the main loop takes it once the run ended. */
static volatile bool final_due;
static uint32_t final_seq;
/* The capture and UART counters at `run` (the pulse counters restart with hal_pulse_reset). */
static hal_capture_stats_t cap_base;
static hal_uart_stats_t uart_base;

static bool run_active(void) { return *(volatile int *)&sim.running != 0; }

/* The pulse output of tooth-engine output o (2k = axle k channel A, 2k+1 = channel B). */
static unsigned pulse_out(uint32_t o)
{
    return o % 2u ? HAL_PULSE_CHANNEL_B(o / 2u) : HAL_PULSE_CHANNEL_A(o / 2u);
}

/* Every pulse output's statistics in one: counts summed, arm_ticks_max the largest. */
static hal_pulse_stats_t pulse_totals(void)
{
    hal_pulse_stats_t t = {0};
    for (unsigned o = 0; o < hal_pulse_count(); o++) {
        hal_pulse_stats_t ps;
        hal_pulse_stats(o, &ps);
        t.pushed += ps.pushed;
        t.dropped += ps.dropped;
        t.late += ps.late;
        t.redundant += ps.redundant;
        t.forced += ps.forced;
        t.arm_ticks_max = ps.arm_ticks_max > t.arm_ticks_max ? ps.arm_ticks_max : t.arm_ticks_max;
    }
    return t;
}

/* The drivers' loss counters since the capture and UART counters were c0 and u0 (the pulse
 * counters restart with hal_pulse_reset). */
static struct sim_losses losses_since(const hal_capture_stats_t *c0, const hal_uart_stats_t *u0)
{
    hal_pulse_stats_t ps = pulse_totals();
    hal_capture_stats_t cs;
    hal_capture_stats(&cs);
    hal_uart_stats_t us;
    hal_uart_stats(&us);
    return (struct sim_losses){
        .edges_late = ps.late,
        .edges_dropped = ps.dropped,
        .capture_dropped = cs.dropped - c0->dropped,
        .overcaptures = cs.overcaptures - c0->overcaptures,
        .events_ahead = 0u,
        .rx_lost = (us.rx_dropped - u0->rx_dropped) + (us.rx_overrun - u0->rx_overrun),
        .rx_errors = us.rx_errors - u0->rx_errors,
        .tx_lost = us.tx_dropped - u0->tx_dropped,
    };
}

/* This run's losses into s->losses (for status, cpu, TLM_IO_LOSS). */
static void losses_update(struct sim *s)
{
    s->losses = losses_since(&cap_base, &uart_base);
    s->losses.events_ahead = stats.capture_ahead;
}

/* ---- the step ----------------------------------------------------------------------------- */

/* `selftest loop` in the step: the captures of the last step scored, the pattern's edges of
 * this step pushed (as a model step pushes its tooth edges), the bench run (QEMU: the
 * loopback on the virtual pin bus). */
static struct loopcheck loop;
static volatile bool loop_active;
static uint64_t loop_steps;
static uint32_t loop_refused;

static void loop_step(void)
{
    uint64_t end = (loop_steps + 1u) * hal_step_period_ticks();
    hal_capture_event_t ev;
    while (hal_capture_pop(&ev)) {
        loop_capture(&loop, ev.line, ev.tick, ev.level != 0u);
    }
    for (uint32_t o = 0; o < loop.n_out; o++) {
        uint64_t t;
        bool level;
        while (loop_next(&loop, o, end, &t, &level)) {
            if (!hal_pulse_push(o, t, level)) {
                loop_refused++;
            }
            loop_pushed(&loop, o);
        }
    }
    loop_steps++;
    hal_bench_step(end);
    if (loop_done(&loop, end)) {
        loop_active = false;
    }
}

static void apply_open_states(void)
{
    uint32_t change = open_want ^ open_now;
    for (uint32_t o = 0; change != 0u; o++, change >>= 1) {
        if (change & 1u) {
            hal_pulse_set_open(pulse_out(o), (open_want >> o) & 1u);
        }
    }
    open_now = open_want;
}

/* A run's first step: the pins were reset low; drive each to the tooth engine's level at
 * angle 0, at model tick 0 (emitted after the pulse latency like every edge). */
static void prime_pins(struct sim *s)
{
    for (uint32_t o = 0; o < TOOTH_MAX_OUTPUTS; o++) {
        if (tooth_output_active(&s->tooth, o) && tooth_level(&s->tooth, o) &&
            !hal_pulse_push(pulse_out(o), 0u, true)) {
            stats.pulse_refused++;
        }
    }
}

static void telemetry(struct sim *s)
{
    uint32_t seq = tlm_seq++;
    bool busy = snap_full;
    if (busy && !s->running) {
        final_due = true;                 /* the last line is never dropped */
        final_seq = seq;
        return;
    }
    drops_step += busy ? 1u : 0u;
    s->tx_drops = drops_step + drops_link;
    losses_update(s);
    if (!busy) {
        memcpy(&snap, s, offsetof(struct sim, edges));
        memcpy(&snap.faults, &s->faults, sizeof *s - offsetof(struct sim, faults));
        snap_seq = seq;
        snap_extra = hal_bench_watchdog_trips() ? TLM_WSP_WATCHDOG : 0u;
        snap_full = true;
    }
}

/* Replies of timed events (in the step): OK dropped, an ERR reported as one '#' line (an
 * error reply is always one write starting with ERR: cmd.h). */
static void event_write(void *ctx, const char *text, size_t n)
{
    static const char prefix[] = "# at: ";
    (void)ctx;
    if (n < 3u || memcmp(text, "ERR", 3u) != 0) {
        return;
    }
    char line[sizeof prefix + CMD_LINE_MAX];
    n = n < CMD_LINE_MAX ? n : CMD_LINE_MAX;
    memcpy(line, prefix, sizeof prefix - 1u);
    memcpy(line + sizeof prefix - 1u, text, n);
    (void)hal_uart_write(line, sizeof prefix - 1u + n);   /* one write: stays whole */
}

static const struct cmd_out event_out = {event_write, NULL};

void app_step_irq(void)
{
    uint32_t c0 = hal_cycles();
    struct sim *s = &sim;
    if (loop_active) {
        loop_step();
        return;
    }
    if (!s->running) {
        return;                           /* the run ended; the main loop stops the step */
    }
    /* Overruns are counted by the HAL after a step returns: this sees the previous one's. */
    uint32_t ov = hal_step_overruns();
    if (ov == s->overruns) {
        overrun_streak = false;
    } else if (!overrun_streak) {
        overrun_streak = true;
        streak_t0 = hal_uptime_us();
    } else if (hal_uptime_us() - streak_t0 >= APP_OVERRUN_GUARD_US) {
        s->overruns = ov;
        sim_stop(s);
        s->finished = 1;                  /* ended, with its last line, as at sim.t_end */
        guard_stopped = true;
        if (s->stream_every) {
            telemetry(s);
        }
        return;
    }
    s->overruns = ov;
    if (prime) {
        prime_pins(s);
        prime = false;
    }
    /* Open-circuit changes of the last step, a step later: closer to when its edges leave
     * (they go out two steps after their model time). */
    apply_open_states();
    /* An event stamped more than two steps ahead of the model cannot be real (a stale or
     * wrapped stamp): refused and counted, so the valve decoder never jumps ahead. */
    uint64_t ahead = sim_tick(s) + 2u * s->ticks_per_step;
    hal_capture_event_t ev;
    while (hal_capture_pop(&ev)) {
        if (ev.tick > ahead) {
            stats.capture_ahead++;
            continue;
        }
        sim_drive_edge(s, ev.line, ev.tick, ev.level);
        stats.capture_events++;
    }
    if (events.next < events.count) {
        scenario_dispatch(&events, s, &event_out);  /* as host-sim: due events, then the step */
    }
    (void)sim_step(s);                    /* a refused step stops the run (sim.h) */
    for (int k = 0; k < s->n_edges; k++) {
        const struct tooth_edge *e = &s->edges[k];
        if (!hal_pulse_push(pulse_out(e->output), e->tick, e->level != 0u)) {
            stats.pulse_refused++;
        }
    }
    open_want = tooth_open_mask(&s->tooth);
    uint32_t c1 = hal_cycles();
    hal_bench_step(sim_tick(s));
    uint32_t c2 = hal_cycles();
    uint32_t d = c1 - c0;
    stats.bench_sum += c2 - c1;
    stats.bench_max = c2 - c1 > stats.bench_max ? c2 - c1 : stats.bench_max;
    stats.steps++;
    stats.sum += d;
    if (d > stats.max) {
        stats.max = d;
        stats.max_step = (uint32_t)s->state.step;
    }
    /* The last line of a run (FINISHED in its status) goes out whatever the phase. tlm_*:
     * what the step spends handing the line over, not the formatting. */
    if (s->stream_every && (sim_stream_due(s) || !s->running)) {
        telemetry(s);
        uint32_t dt = hal_cycles() - c2;
        stats.tlm_lines++;
        stats.tlm_sum += dt;
        stats.tlm_max = dt > stats.tlm_max ? dt : stats.tlm_max;
    }
}

/* ---- output ------------------------------------------------------------------------------- */

/* One whole line to the UART, waiting (main loop, outside any critical section) for room.
 * Returns false if the UART refused it (all or nothing; the HAL counts the bytes). */
static bool uart_put(const char *p, size_t n)
{
    uint32_t t0 = hal_cycles();
    uint32_t limit = hal_cycles_hz() / 1000u * APP_TX_WAIT_MS;
    while (hal_uart_tx_free() < n && hal_cycles() - t0 < limit) {
        hal_wdg_kick();
    }
    return hal_uart_write(p, n) == n;
}

/* The telemetry line of the step's snapshot, if one is waiting; then the run's last line if
 * the step found the snapshot busy. */
static void send_telemetry(void)
{
    if (snap_full) {
        size_t n = tlm_format(&snap, snap_seq, snap_extra, tlm_buf, sizeof tlm_buf);
        snap_full = false;                /* the snapshot is free once formatted */
        if (n == 0u || !uart_put(tlm_buf, n)) {
            drops_link = drops_link + 1u;
        }
    }
    if (final_due && !run_active()) {
        /* The step no longer touches the sim: the main loop takes the last line itself. */
        hal_crit_t c = hal_lock_enter();
        final_due = false;
        sim.tx_drops = drops_step + drops_link;
        losses_update(&sim);
        memcpy(&snap, &sim, offsetof(struct sim, edges));
        memcpy(&snap.faults, &sim.faults, sizeof sim - offsetof(struct sim, faults));
        snap_seq = final_seq;
        snap_extra = hal_bench_watchdog_trips() ? TLM_WSP_WATCHDOG : 0u;
        snap_full = true;
        hal_lock_exit(c);
        send_telemetry();
    }
}

static bool tlm_after_reply;   /* `run`: its OK goes out before the t = 0 telemetry line */

/* A reply line (lineout.h's sink); a telemetry line already due goes first, so lines keep
 * their order. False if the UART did not take it whole: lineout counts it as dropped. */
static bool uart_line(void *ctx, const char *p, size_t n)
{
    (void)ctx;
    if (!tlm_after_reply) {
        send_telemetry();
    }
    return uart_put(p, n);
}

/* Replies: whole lines only, held back while a command runs masked (sim.reply_drops counts
 * the lines that could not go out). */
static struct lineout reply;

static void reply_write(void *ctx, const char *text, size_t n)
{
    (void)ctx;
    lineout_write(&reply, text, n);
}

static const struct cmd_out uart_out = {reply_write, NULL};

static void reply_hold(void) { lineout_hold(&reply); }

static void reply_release(void) { lineout_release(&reply); }

/* A line builder for the application's own lines (no printf in the image). */
struct line {
    char buf[LINEOUT_CAP]; /* one reply line: lineout drops a longer one whole */
    size_t n;
};

static void put_str(struct line *l, const char *s)
{
    while (*s && l->n + 1u < sizeof l->buf) {
        l->buf[l->n++] = *s++;
    }
}

static void put_u64(struct line *l, uint64_t v)
{
    char tmp[20];
    int k = 0;
    do {
        tmp[k++] = (char)('0' + (int)(v % 10u));
        v /= 10u;
    } while (v);
    while (k && l->n + 1u < sizeof l->buf) {
        l->buf[l->n++] = tmp[--k];
    }
}

static void put_kv(struct line *l, const char *key, uint64_t v)
{
    put_str(l, key);
    put_u64(l, v);
}

/* v / div with two decimals, rounded. */
static void put_ratio(struct line *l, const char *key, uint64_t v, uint64_t div)
{
    uint64_t x100 = div ? (v * 100u + div / 2u) / div : 0u;
    put_kv(l, key, x100 / 100u);
    put_str(l, ".");
    put_str(l, x100 % 100u < 10u ? "0" : "");
    put_u64(l, x100 % 100u);
}

static void put_hex(struct line *l, const char *key, uint32_t v)
{
    put_str(l, key);
    put_str(l, "0x");
    for (int sh = 28; sh >= 0; sh -= 4) {
        char c[2] = {"0123456789abcdef"[(v >> (unsigned)sh) & 0xFu], '\0'};
        put_str(l, c);
    }
}

static void line_send(struct line *l)
{
    l->buf[l->n++] = '\n';
    reply_write(NULL, l->buf, l->n);
    l->n = 0u;
}

static void say(const char *text)
{
    reply_write(NULL, text, strlen(text));
}

/* ---- platform commands -------------------------------------------------------------------- */

/* `cpu`: cycle statistics of this run's steps (hal_cycles() counts: CPU cycles on the board,
 * emulated ns under QEMU, i.e. instructions with -icount shift=0). */
static void cmd_cpu(void)
{
    struct step_stats st;
    hal_crit_t c = hal_lock_enter();
    st = stats;
    uint32_t overruns = sim.overruns;
    if (stepping) {
        losses_update(&sim);
    }
    struct sim_losses lo = sim.losses;
    hal_lock_exit(c);
    hal_crit_stats_t cs;
    hal_crit_stats(&cs);
    uint64_t hz = hal_cycles_hz();
    uint64_t period = step_rate_hz ? hz / step_rate_hz : 0u;
    struct line l = {{0}, 0u};
    put_kv(&l, "OK cpu steps=", st.steps);
    put_ratio(&l, " mean=", st.sum, st.steps);
    put_kv(&l, " max=", st.max);
    put_kv(&l, " max_step=", st.max_step);
    put_kv(&l, " sum=", st.sum);
    put_kv(&l, " period=", period);
    put_ratio(&l, " load_mean_pct=", st.sum * 100u, (uint64_t)st.steps * period);
    put_ratio(&l, " load_max_pct=", (uint64_t)st.max * 100u, period);
    put_ratio(&l, " bench_mean=", st.bench_sum, st.steps);
    put_kv(&l, " bench_max=", st.bench_max);
    put_kv(&l, " tlm_lines=", st.tlm_lines);
    put_ratio(&l, " tlm_mean=", st.tlm_sum, st.tlm_lines);
    put_kv(&l, " tlm_max=", st.tlm_max);
    put_kv(&l, " pulse_refused=", st.pulse_refused);
    put_kv(&l, " capture_events=", st.capture_events);
    put_kv(&l, " overruns=", overruns);
    put_kv(&l, " reply_drops=", sim.reply_drops);
    put_kv(&l, " edges_late=", lo.edges_late);
    put_kv(&l, " edges_dropped=", lo.edges_dropped);
    put_kv(&l, " capture_dropped=", lo.capture_dropped);
    put_kv(&l, " overcaptures=", lo.overcaptures);
    put_kv(&l, " events_ahead=", lo.events_ahead);
    put_kv(&l, " rx_lost=", lo.rx_lost);
    put_kv(&l, " rx_errors=", lo.rx_errors);
    put_kv(&l, " tx_lost=", lo.tx_lost);
    hal_pulse_stats_t ps = pulse_totals();
    put_kv(&l, " edges_forced=", ps.forced);
    put_kv(&l, " arm_ticks_max=", ps.arm_ticks_max);
    put_kv(&l, " irq_off_max=", cs.irq_off_max);
    put_hex(&l, " irq_off_at=", cs.irq_off_pc);
    put_kv(&l, " lock_max=", cs.lock_max);
    put_hex(&l, " lock_at=", cs.lock_pc);
    put_kv(&l, " cycles_hz=", hz);
    put_kv(&l, " uptime_ms=", hal_uptime_us() / 1000u);
    put_kv(&l, " step_hz=", step_rate_hz);
    put_str(&l, " bench=");
    put_str(&l, hal_bench_name());
    line_send(&l);
}

/* ---- run control -------------------------------------------------------------------------- */

/* The step rate sim.dt asks for, exactly as sim_start() rounds it to timer ticks; 0 if it
 * is not one the time base can run (84 MHz / ticks whole, within the HAL's range). */
static uint32_t rate_for_dt(float dt)
{
    uint64_t ticks = (uint64_t)(dt * (float)HAL_TICK_HZ + 0.5f);
    if (ticks == 0u || HAL_TICK_HZ % ticks != 0u) {
        return 0u;
    }
    uint64_t rate = HAL_TICK_HZ / ticks;
    return rate >= HAL_STEP_RATE_MIN_HZ && rate <= HAL_STEP_RATE_MAX_HZ ? (uint32_t)rate : 0u;
}

static void stop_stepping(void)
{
    if (!stepping) {
        return;
    }
    hal_step_stop();
    stepping = false;
    sim.overruns = hal_step_overruns();   /* the last step's, counted after it returned */
    losses_update(&sim);                  /* the run's final counts, for status and cpu */
    if (guard_stopped) {
        guard_stopped = false;
        say("# run stopped: steps overran their period back to back for 0.2 s "
            "(sim.dt too small for this CPU; see cpu)\n");
    }
}

/* After sim_start() succeeded, with the step stopped: pins, bench and counters for a new run,
 * then the step interrupt at the rate of sim.dt. false if the time base refused. */
static bool start_run(uint32_t rate)
{
    hal_pulse_reset();
    open_want = 0u;
    open_now = 0u;
    if (sim.cfg.wsp == WSP_REF) {
        /* The unit assumes the nominal diameter, as host-sim's (host-sim/bench.c). */
        hal_bench_config_t bc = {(uint32_t)sim.cfg.teeth, 2.0f * sim.cfg.wheel_radius,
                                 (uint32_t)sim.consts.n_cyl, sim.cfg.v0_kmh / 3.6f};
        (void)hal_bench_start(&bc);      /* false on the board: the real unit is on the pins */
    } else {
        hal_bench_stop();
    }
    memset(&stats, 0, sizeof stats);
    hal_capture_stats(&cap_base);
    hal_uart_stats(&uart_base);
    memset(&sim.losses, 0, sizeof sim.losses);
    hal_crit_stats_reset();
    snap_full = false;                    /* a line of the last run not sent yet: stale */
    drops_step = 0u;
    drops_link = 0u;
    events.next = 0;                      /* the timed events again, from the start */
    events.errors = 0;
    tlm_seq = 0u;
    sim.overruns = 0u;
    sim.tx_drops = 0u;
    overrun_streak = false;
    guard_stopped = false;
    final_due = false;
    if (sim.stream_every) {
        telemetry(&sim);                  /* the state at t = 0 first, as host-sim --serve */
    }
    prime = true;
    step_rate_hz = rate;
    /* Drive-line events from before this run are stale; lines already energised enter the
     * valve decoder as edges at tick 0 (valve.h). Flushed and sampled with every interrupt
     * masked up to the epoch latch in hal_step_start(): an edge serviced before is flushed,
     * one after is stamped against the new epoch (an edge captured in between, before the
     * latch, at 0: timecalc_since). */
    hal_crit_t c = hal_crit_enter();
    hal_capture_event_t ev;
    while (hal_capture_pop(&ev)) {
    }
    for (uint32_t line = 0; line < hal_capture_count(); line++) {
        if (hal_capture_level(line)) {
            sim_drive_edge(&sim, line, 0u, 1u);
        }
    }
    uint32_t period = hal_step_start(rate);
    hal_crit_exit(c);
    if (period == 0u) {
        return false;
    }
    stepping = true;
    return true;
}

/* `run`: refuse a sim.dt the time base cannot step at before anything changes; then start
 * the run with its reply held until the step interrupt is really going. */
static void cmd_run(const char *line)
{
    uint32_t rate = rate_for_dt(sim.cfg.plant.dt);
    if (rate == 0u) {
        cmd_error(&uart_out, ERR_RANGE, "sim.dt gives no whole step rate of 100..50000 Hz"
                                        " (e.g. 1e-4 = 10 kHz)");
        return;
    }
    stop_stepping();
    reply_hold();
    hal_crit_t c = hal_lock_enter();
    int rc = cmd_exec(&sim, line, &uart_out);
    hal_lock_exit(c);
    if (rc == 0 && !start_run(rate)) {
        sim_stop(&sim);
        lineout_discard(&reply);          /* not "OK run" after all */
        reply_release();
        cmd_error(&uart_out, ERR_STATE, "step timer refused: the clock is not at 168 MHz "
                                        "(see the boot report)");
        return;
    }
    tlm_after_reply = true;               /* OK run, then the state at t = 0, as host-sim */
    reply_release();
    tlm_after_reply = false;
}

/* ---- timed events -------------------------------------------------------------------------- */

/* Up to `max` blank-separated words of text into tok (in buf); returns the count. */
static int split_words(const char *text, char *buf, size_t cap, char **tok, int max)
{
    size_t n = strlen(text);
    if (n >= cap) {
        n = cap - 1u;
    }
    memcpy(buf, text, n);
    buf[n] = '\0';
    int k = 0;
    char *p = buf;
    while (k < max) {
        while (*p == ' ') {
            p++;
        }
        if (*p == '\0') {
            break;
        }
        tok[k++] = p;
        while (*p && *p != ' ') {
            p++;
        }
        if (*p) {
            *p++ = '\0';
        }
    }
    return k;
}

/* `at` lists the events, `at clear` forgets them, `at T COMMAND` queues one (before a run:
 * adding while the step dispatches would disturb its order). scenario_line() checks the
 * command as a scenario file's (cmd_check_timed), so a bad one is refused here, not at T. */
static void cmd_at(const char *line)
{
    char buf[CMD_LINE_MAX + 1];
    char *tok[5];
    int n = split_words(line, buf, sizeof buf, tok, 5);
    if (n == 1) {
        struct line l = {{0}, 0u};
        for (int i = 0; i < events.count; i++) {
            char t[24];
            format_float(events.ev[i].t, t, sizeof t);
            put_str(&l, "at ");
            put_str(&l, t);
            put_str(&l, " ");
            put_str(&l, events.ev[i].cmd);
            line_send(&l);
        }
        put_kv(&l, "OK at ", (uint64_t)events.count);
        line_send(&l);
        return;
    }
    if (run_active()) {
        cmd_error(&uart_out, ERR_BUSY, "at: timed events are set up before run");
        return;
    }
    if (n == 2 && strcmp(tok[1], "clear") == 0) {
        scenario_init(&events);
        say("OK at clear\n");
        return;
    }
    if (n < 3) {
        cmd_error(&uart_out, ERR_SYNTAX, "usage: at T COMMAND | at clear | at");
        return;
    }
    /* scenario_line() replies only on error (and then queues nothing). */
    if (scenario_line(&events, &sim, line, &uart_out) == 0) {
        say("OK ");
        while (*line == ' ') {
            line++;
        }
        say(line);
        say("\n");
    }
}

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

static void cmd_selftest(const char *line)
{
    char buf[CMD_LINE_MAX + 1];
    char *tok[3];
    int n = split_words(line, buf, sizeof buf, tok, 3);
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

/* ---- command dispatch --------------------------------------------------------------------- */

static bool word_is(const char *line, const char *word, bool alone)
{
    while (*line == ' ') {
        line++;
    }
    size_t n = strlen(word);
    if (strncmp(line, word, n) != 0) {
        return false;
    }
    const char *rest = line + n;
    if (*rest != '\0' && *rest != ' ') {
        return false;
    }
    while (*rest == ' ') {
        rest++;
    }
    return !alone || *rest == '\0';
}

static void exec_line(const char *line)
{
    send_telemetry();                     /* what happened before this command, first */
    if (stepping && !run_active()) {
        stop_stepping();
    }
    if (word_is(line, "cpu", true)) {
        cmd_cpu();
        return;
    }
    if (word_is(line, "at", false)) {
        cmd_at(line);
        return;
    }
    if (word_is(line, "selftest", false)) {
        cmd_selftest(line);
        return;
    }
    if (word_is(line, "run", true) && !run_active()) {
        cmd_run(line);
        return;
    }
    if (word_is(line, "help", true)) {
        say("platform: cpu (step cycle statistics of this run) | at T COMMAND (timed event of"
            " every run: set of a live parameter, stream, fault, stop) | at clear | at |"
            " selftest loop (outputs jumpered to inputs) | selftest watchdog (resets)\n");
    }
    /* Read-only on the configuration, long replies: no need to hold the step off. */
    if (word_is(line, "params", false) || word_is(line, "help", false) ||
        word_is(line, "version", false) || word_is(line, "get", false)) {
        (void)cmd_exec(&sim, line, &uart_out);
        return;
    }
    reply_hold();
    hal_crit_t c = hal_lock_enter();
    if (stepping && word_is(line, "status", true)) {
        losses_update(&sim);
    }
    int rc = cmd_exec(&sim, line, &uart_out);
    hal_lock_exit(c);
    reply_release();
    if (!run_active()) {
        stop_stepping();                  /* stop, reset: the step has nothing left to do */
    }
    if (rc == 0 && word_is(line, "reset", true)) {
        sim.overruns = 0u;                /* after stop_stepping() read the HAL's count */
        sim.tx_drops = 0u;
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
