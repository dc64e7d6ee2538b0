#include "host-sim/bench.h"

static int sig_output(uint32_t output) { return (int)output; } /* axleN_a/b first */
static int sig_line(uint32_t line) { return (int)TOOTH_MAX_OUTPUTS + (int)line; }

int bench_init(struct bench *b, struct sim *s, struct vcd *vcd, const char **why)
{
    *b = (struct bench){0};
    double ticks = (double)s->cfg.plant.dt * (double)BENCH_TIMER_HZ;
    b->ticks_per_step = (uint64_t)(ticks + 0.5);
    /* float dt is not exact (1e-3f is 84000.004 ticks): accept a relative 1e-6 mismatch. */
    double mismatch = (double)b->ticks_per_step - ticks;
    if (b->ticks_per_step == 0 || mismatch > 1e-6 * ticks || -mismatch > 1e-6 * ticks) {
        *why = "sim.dt must be a whole number of 84 MHz timer ticks (e.g. 1e-4)";
        return -1;
    }
    struct tooth_config tc = {PLANT_AXLES, {0}, s->cfg.channel_b != 0};
    for (int i = 0; i < PLANT_AXLES; i++) tc.teeth[i] = (uint32_t)s->cfg.teeth;
    if (tooth_init(&b->tooth, &tc, s->state.angle, 0) != 0) {
        *why = "tooth engine refused the configuration";
        return -1;
    }
    b->n_valves = (uint32_t)s->consts.n_cyl;
    struct vdec_config dc;
    vdec_default_config(&dc, b->n_valves, BENCH_TIMER_HZ);
    vdec_init(&b->dec, &dc, 0);
    struct vascu_config ac;
    vascu_default_config(&ac, BENCH_TIMER_HZ, (uint32_t)s->cfg.teeth, 2.0f * s->cfg.wheel_radius,
                         b->n_valves);
    vascu_init(&b->ascu, &ac, s->cfg.v0_kmh / 3.6f);
    b->vcd = vcd;
    return 0;
}

int bench_vcd_open(struct bench *b, struct vcd *v, const struct sim *s, const char *path)
{
    static const char *const names[] = {
        "axle1_a", "axle1_b", "axle2_a", "axle2_b", "axle3_a", "axle3_b", "axle4_a", "axle4_b",
        "valve1_hold", "valve1_vent", "valve2_hold", "valve2_vent",
        "valve3_hold", "valve3_vent", "valve4_hold", "valve4_vent"};
    uint8_t init[VCD_MAX_SIGNALS] = {0};
    for (uint32_t o = 0; o < TOOTH_MAX_OUTPUTS; o++) init[o] = tooth_level(&b->tooth, o);
    int n = (int)TOOTH_MAX_OUTPUTS + 2 * s->consts.n_cyl;
    if (vcd_open(v, path, BENCH_TIMER_HZ, n, names, init) != 0) return -1;
    b->vcd = v;
    return 0;
}

int bench_step(struct bench *b, struct sim *s)
{
    uint64_t now = s->state.step * b->ticks_per_step;
    int n = tooth_step(&b->tooth, s->state.angle, now, b->edges, BENCH_EDGE_CAP);
    if (n < 0) return -1;
    for (int k = 0; k < n; k++) {
        const struct tooth_edge *e = &b->edges[k];
        if (b->vcd) vcd_change(b->vcd, e->tick, sig_output(e->output), e->level);
        if (e->level && e->output % 2u == 0u) vascu_pulse(&b->ascu, e->output / 2u, e->tick);
    }
    if (s->cfg.wsp == WSP_REF && vascu_update(&b->ascu, now)) {
        uint64_t t = b->ascu.line_tick;
        for (uint32_t v = 0; v < b->n_valves; v++) {
            if (b->ascu.hold_line[v] != b->hold[v]) {
                b->hold[v] = b->ascu.hold_line[v];
                vdec_edge_in(&b->dec, VDEC_LINE_HOLD(v), t, b->hold[v]);
                if (b->vcd) vcd_change(b->vcd, t, sig_line(VDEC_LINE_HOLD(v)), b->hold[v]);
            }
            if (b->ascu.vent_line[v] != b->vent[v]) {
                b->vent[v] = b->ascu.vent_line[v];
                vdec_edge_in(&b->dec, VDEC_LINE_VENT(v), t, b->vent[v]);
                if (b->vcd) vcd_change(b->vcd, t, sig_line(VDEC_LINE_VENT(v)), b->vent[v]);
            }
        }
    }
    vdec_update(&b->dec, now);
    for (uint32_t v = 0; v < b->n_valves; v++) {
        enum vdec_state st = vdec_state_of(&b->dec, v);
        if (st == VDEC_FAULT) {
            /* Vent without hold: reported by the decoder; the pneumatics keep the last legal
             * state rather than guess what the valve does. */
            b->fault_steps++;
            continue;
        }
        s->in.valve[v] = (enum valve_state)st;
    }
    return 0;
}
