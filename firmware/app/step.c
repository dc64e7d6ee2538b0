/* The step interrupt and the telemetry snapshot handover (the two contexts: app.h).
 *
 * Telemetry is formatted in the main loop because a line costs about 21000 instructions
 * (64-bit decimal conversions: more than a whole model step, more than a 100 us period at
 * 168 MHz), while copying the snapshot costs the step a few hundred. A line due while the
 * previous snapshot is still being sent, or that the UART cannot take whole, is dropped and
 * counted (sim.tx_drops); the sequence number goes on, so the host sees the gap.
 */
#include <stddef.h>
#include <string.h>

#include "firmware/app/app.h"

/* Stop a run whose steps overrun back to back for this long (time, not steps: a step that
 * overruns by several periods counts them all): the CPU cannot keep up with sim.dt, the
 * outputs are no longer real time, and the main loop (which only runs between steps) would
 * starve until the watchdog resets the board, 0.34 s at the LSI's fastest. */
#define APP_OVERRUN_GUARD_US 200000u

struct step_stats stats;
uint32_t tlm_seq;
bool overrun_streak;      /* the last steps overran back to back ... */
uint64_t streak_t0;       /* ... since this hal_uptime_us() */
volatile bool guard_stopped;
uint32_t open_want; /* open-circuit state computed by the last step, bit per output */
uint32_t open_now;  /* as applied to the pins */
static char tlm_buf[TLM_LINE_MAX];
/* The telemetry snapshot: struct sim without its edge buffer (tlm_format() does not read the
 * edges), handed from the step to the main loop. */
static struct sim snap;
static uint32_t snap_seq, snap_extra;
volatile bool snap_full;        /* set by the step, cleared by the main loop */
uint32_t drops_step;            /* lines not handed over: snapshot still busy */
volatile uint32_t drops_link;   /* lines the UART refused (main loop) */
/* The run's last line found the snapshot busy: the main loop takes it once the run ended. */
volatile bool final_due;
static uint32_t final_seq;
/* The capture and UART counters at `run` (the pulse counters restart with hal_pulse_reset). */
hal_capture_stats_t cap_base;
hal_uart_stats_t uart_base;
/* The snapshot copies struct sim up to edges and from faults on: nothing may lie between. */
_Static_assert(offsetof(struct sim, faults) ==
                   offsetof(struct sim, edges) + sizeof ((struct sim *)0)->edges,
               "struct sim: the telemetry snapshot skips edges only; faults must follow it");

/* Every pulse output's statistics in one: counts summed, arm_ticks_max the largest. */
hal_pulse_stats_t pulse_totals(void)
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
struct sim_losses losses_since(const hal_capture_stats_t *c0, const hal_uart_stats_t *u0)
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
void losses_update(struct sim *s)
{
    s->losses = losses_since(&cap_base, &uart_base);
    s->losses.events_ahead = stats.pins.capture_ahead;
}

/* ---- the step ----------------------------------------------------------------------------- */

volatile uint32_t stall_periods;

/* `selftest stall`: this step lasts n periods by the timer (the wait is the step's work). */
static void stall(uint32_t n)
{
    uint64_t t0 = hal_uptime_us();
    uint64_t us = (uint64_t)n * 1000000u / step_rate_hz;
    while (hal_uptime_us() - t0 < us) {
    }
}

/* `selftest loop` in the step: the captures of the last step scored, the pattern's edges of
 * this step pushed (as a model step pushes its tooth edges), the bench run (QEMU: the
 * loopback on the virtual pin bus). */
struct loopcheck loop;
volatile bool loop_active;
uint64_t loop_steps;
uint32_t loop_refused;
uint32_t loop_step_max;

static void loop_step(void)
{
    uint32_t c0 = hal_cycles();
    uint64_t end = (loop_steps + 1u) * hal_step_period_ticks();
    hal_capture_event_t ev;
    for (uint32_t n = 0; n < PINS_CAPTURE_PER_STEP && hal_capture_pop(&ev); n++) {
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
    uint32_t d = hal_cycles() - c0;
    loop_step_max = d > loop_step_max ? d : loop_step_max;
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
            hal_pulse_set_open(pins_pulse_out(o), (open_want >> o) & 1u);
        }
    }
    open_now = open_want;
}

void telemetry(struct sim *s)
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
        snap_extra = tlm_bench_status();
        snap_full = true;
    }
}

/* Replies of timed events (in the step): OK dropped, an ERR reported as one line
 * "# at: ERR ..." (cmd_errors_write), queued for the main loop to send (out.c). */
static void event_emit(void *ctx, const char *text, size_t n)
{
    (void)ctx;
    info_put(text, n);
}

static struct cmd_errors event_errors = {event_emit, NULL, "# at", 0};
static const struct cmd_out event_out = {cmd_errors_write, &event_errors};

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
    s->slips = hal_step_slips();          /* the HAL moved the epoch on: edges keep spacing */
    if (stall_periods) {
        stall(stall_periods);
        stall_periods = 0u;
    }
    /* Open-circuit changes of the last step, a step later: closer to when its edges leave
     * (they go out two steps after their model time). */
    if (open_want != open_now) {
        apply_open_states();
    }
    pins_in(s, &stats.pins);
    if (events.next < events.count) {
        scenario_dispatch(&events, s, &event_out);  /* as host-sim: due events, then the step */
    }
    (void)sim_step(s);                    /* a refused step stops the run (sim.h) */
    pins_out(s, &stats.pins);
    open_want = tooth_open_mask(&s->tooth);
    uint32_t c1 = hal_cycles();
    pins_bench(s);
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

/* The telemetry line of the step's snapshot, if one is waiting; then the run's last line if
 * the step found the snapshot busy. */
void send_telemetry(void)
{
    send_info();                          /* the step's '#' lines first: they are older */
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
        snap_extra = tlm_bench_status();
        snap_full = true;
        hal_lock_exit(c);
        send_telemetry();
    }
}
