/* `cpu`: the step's cycle figures, the drivers' loss counters, the longest masked stretches. */
#include "firmware/app/app.h"

/* ---- platform commands -------------------------------------------------------------------- */

/* `cpu`: cycle statistics of this run's steps (hal_cycles() counts: CPU cycles on the board,
 * emulated ns under QEMU, i.e. instructions with -icount shift=0). */
void cmd_cpu(void)
{
    struct step_stats st;
    hal_crit_t c = hal_lock_enter();
    st = stats;
    uint32_t overruns = sim.overruns;
    uint32_t slips = sim.slips;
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
    put_kv(&l, " pulse_refused=", st.pins.pulse_refused);
    put_kv(&l, " capture_events=", st.pins.capture_events);
    hal_capture_stats_t cap;
    hal_capture_stats(&cap);
    put_kv(&l, " capture_masked=", cap.masked - cap_base.masked);
    put_kv(&l, " capture_deferred=", st.pins.capture_deferred);
    put_kv(&l, " capture_late=", st.pins.capture_late);
    put_kv(&l, " overruns=", overruns);
    put_kv(&l, " slips=", slips);
    put_kv(&l, " idle_skipped=", hal_step_idle_skipped());
    put_kv(&l, " reply_drops=", sim.reply_drops);
    put_kv(&l, " edges_late=", lo.edges_late);
    put_kv(&l, " edges_dropped=", lo.edges_dropped);
    put_kv(&l, " capture_dropped=", lo.capture_dropped);
    put_kv(&l, " overcaptures=", lo.overcaptures);
    put_kv(&l, " events_ahead=", lo.events_ahead);
    put_kv(&l, " rx_lost=", lo.rx_lost);
    put_kv(&l, " rx_errors=", lo.rx_errors);
    put_kv(&l, " tx_lost=", lo.tx_lost);
    put_kv(&l, " rx_lines_refused=", shell.lines_lost);
    put_kv(&l, " info_drops=", info_drops);
    put_kv(&l, " link_baud=", app_link_baud());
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
