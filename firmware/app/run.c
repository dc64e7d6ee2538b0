/* Run control (`run`, the step interrupt started and stopped).
 *
 * Timed events: `at T COMMAND` lines (as in scenario files, firmware/link/scenario.h) are
 * queued before a run and run by the step itself, before the model step at run time T, at
 * every run from its start: so a scenario file sent line by line reproduces host-sim's run
 * exactly, whatever the link's timing.
 */
#include <string.h>

#include "firmware/app/app.h"

uint32_t step_rate_hz;
bool stepping;             /* main loop: the step interrupt is started */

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

void stop_stepping(void)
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
    scenario_run_start(&events, &sim);   /* timed events from the start, counters at 0 */
    hal_crit_stats_reset();
    snap_full = false;                    /* a line of the last run not sent yet: stale */
    drops_step = 0u;
    drops_link = 0u;
    tlm_seq = 0u;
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
void cmd_run(const char *line)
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
