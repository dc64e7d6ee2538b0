/* host-sim: the plant and emulator core on a PC.
 *
 *   host-sim [--set NAME=VALUE ...] [--csv FILE] [--vcd FILE [--vcd-timescale T]]
 *            [--telemetry FILE] [--timer-hz HZ] [--params [--long]] [SCENARIO_FILE]
 *   host-sim --serve stdio|pty|tcp:ADDR:PORT [--serve-speed X] [--nvm FILE] [--set ...]
 *            [--vcd FILE] [SCENARIO_FILE]
 *   host-sim --help | --version
 *
 * Runs the scenario as fast as it can (not in real time) until the car stops or sim.t_end,
 * then prints the summary, one key=value per line. --params prints every parameter as
 * NAME VALUE UNIT (after the scenario and flags are applied) and exits. --serve serves the
 * command language and telemetry in real time (X times faster with --serve-speed) instead:
 * host-sim/serve.h. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <errno.h>
#if defined(__unix__) || defined(__APPLE__)
#include <sys/stat.h>
#endif

#include "firmware/link/cmd.h"
#include "firmware/link/scenario.h"
#include "firmware/emu/sim.h"
#include "firmware/link/telemetry.h"
#include "hal/hal_bench.h"
#include "hal/hal_capture.h"
#include "firmware/vascu/bench.h"
#include "firmware/vascu/vascu.h"
#include "host-sim/bench.h"
#include "host-sim/serve.h"


/* Replies to scenario and flag commands go through cmd_errors_write to hostsim_stderr:
 * errors as "host-sim: WHERE:LINE: ERR ...", OK replies dropped. */
void hostsim_stderr(void *ctx, const char *text, size_t len)
{
    (void)ctx;
    fprintf(stderr, "host-sim: %.*s", (int)len, text);
}

/* `params` reply lines to stdout, without its closing OK line. */
static void params_stdout(void *ctx, const char *text, size_t len)
{
    (void)ctx;
    if (!(len >= 3 && memcmp(text, "OK ", 3) == 0)) fwrite(text, 1, len, stdout);
}

static void usage(FILE *f)
{
    fprintf(f, "usage: host-sim [--set NAME=VALUE ...] [--csv FILE] [--telemetry FILE]\n"
               "                [--vcd FILE [--vcd-timescale T]] [--timer-hz HZ] [--params [--long]]\n"
               "                [SCENARIO_FILE]\n"
               "       host-sim --serve stdio|pty|tcp:ADDR:PORT [--serve-speed X] [--nvm FILE]\n"
               "                [--set NAME=VALUE ...] [--vcd FILE [--vcd-timescale T]] [SCENARIO_FILE]\n"
               "       host-sim --help | --version\n");
    if (f != stdout) return;
    fprintf(f, "\n"
               "Batch: runs the scenario as fast as it can until the car stops or sim.t_end and\n"
               "prints a key=value summary. --set flags apply after the scenario's own lines.\n"
               "  --set NAME=VALUE    set a parameter (repeatable; host-sim --params lists them)\n"
               "  --csv FILE          time series at log.rate\n"
               "  --telemetry FILE    the same samples as telemetry lines (the serial format)\n"
               "  --vcd FILE          every pin as a Value Change Dump\n"
               "  --vcd-timescale T   1ps (default: every timer tick), 10ps, 100ps, 1ns, 10ns,\n"
               "                      100ns or 1us (edges rounded down to it)\n"
               "  --params            print every parameter as NAME VALUE UNIT and exit\n"
               "  --params --long     ... with range, default, live flag and description\n"
               "  --timer-hz HZ       the timer clock edges and captures are stamped in: 84e6\n"
               "                      (default: STM32F405/407 boards), 90e6 (F446), 100e6 (F411)\n"
               "Serving: the command language and telemetry in real time over one link.\n"
               "  --serve stdio|pty|tcp:ADDR:PORT   ADDR a loopback address: 127.0.0.1,\n"
               "                      localhost, [::1]; PORT 0 = any free port\n"
               "  --serve-speed X     X times faster than real time, 0.01..1000 (default 1)\n"
               "  --nvm FILE          the store behind save and load (default: memory only)\n"
               "Exit status: 0 done, 1 a run-time error, 2 bad arguments or scenario.\n");
}

/* Processor time: the runner is single-threaded, so this is its time on one core. Plain
 * C (clock), so the same file builds for the QEMU image with semihosting. */
static double wall_s(void) { return (double)clock() / (double)CLOCKS_PER_SEC; }

static void csv_header(FILE *f, const struct sim *s)
{
    fprintf(f, "t_s,x_m,v_train_kmh");
    for (int i = 1; i <= PLANT_AXLES; i++) {
        fprintf(f, ",axle%d_v_kmh,axle%d_creep,axle%d_fcreep_kN,axle%d_load_kN", i, i, i, i);
    }
    for (int k = 1; k <= s->consts.n_cyl; k++) {
        fprintf(f, ",cyl%d_kPa", k);
    }
    for (int k = 1; k <= s->consts.n_cyl; k++) {
        fprintf(f, ",valve%d", k);
    }
    if (s->adh_on) {
        for (int i = 1; i <= PLANT_AXLES; i++) fprintf(f, ",axle%d_mu", i);
    }
    for (int i = 1; i <= PLANT_AXLES; i++) fprintf(f, ",axle%d_mu_avail", i);
    if (s->consts.p.brake.supply) fprintf(f, ",air_res_kPa");
    fprintf(f, "\n");
}

static void csv_row(FILE *f, const struct sim *s)
{
    const struct plant_state *st = &s->state;
    fprintf(f, "%.6f,%.4f,%.5f", (double)sim_time_s(s), plant_position_m(st),
            (double)(st->v_body * 3.6f));
    for (int i = 0; i < PLANT_AXLES; i++) {
        const struct plant_axle_out *o = &st->out[i];
        fprintf(f, ",%.5f,%.6f,%.5f,%.5f", (double)(o->v_wheel * 3.6f), (double)o->creep,
                (double)(o->f_creep / 1000.0f), (double)(o->n_wheel / 1000.0f));
    }
    for (int k = 0; k < s->consts.n_cyl; k++) {
        fprintf(f, ",%.3f", (double)(st->brake.p_cyl[k] / 1000.0f));
    }
    for (int k = 0; k < s->consts.n_cyl; k++) {
        fprintf(f, ",%d", (int)s->in.valve[k]);
    }
    if (s->adh_on) {
        for (int i = 0; i < PLANT_AXLES; i++) fprintf(f, ",%.5f", (double)s->in.mu[i]);
    }
    for (int i = 0; i < PLANT_AXLES; i++) {
        fprintf(f, ",%.5f", (double)s->state.out[i].mu_avail);
    }
    if (s->consts.p.brake.supply) fprintf(f, ",%.3f", (double)(st->brake.p_res / 1000.0f));
    fprintf(f, "\n");
}

static void print_summary(const struct sim *s, const struct bench *b, const char *name, double wall)
{
    const struct run_stats *r = &s->stats;
    const double dt = (double)s->consts.p.dt;
    double t_end = r->stopped ? (double)r->stop_time_s : (double)sim_time_s(s);
    double dist = r->stopped ? r->stop_distance_m : plant_position_m(&s->state);
    printf("scenario=%s\n", name);
    printf("stopped=%d\n", r->stopped);
    printf("v0_kmh=%.3f\n", (double)(r->v0 * 3.6f));
    printf("stop_distance_m=%.3f\n", dist);
    printf("stop_time_s=%.3f\n", t_end);
    printf("mean_decel_mps2=%.4f\n", t_end > 0.0 ? ((double)r->v0 - (double)s->state.v_body) / t_end : 0.0);
    for (int i = 0; i < PLANT_AXLES; i++) {
        printf("axle%d_max_creep=%.4f\n", i + 1, (double)r->max_creep[i]);
        printf("axle%d_slide_time_s=%.3f\n", i + 1, (double)r->slide_steps[i] * dt);
        printf("axle%d_locked_time_s=%.3f\n", i + 1, (double)r->locked_steps[i] * dt);
        printf("axle%d_revs=%.3f\n", i + 1,
               (double)s->state.angle[i] / (double)PLANT_ANGLE_ONE_REV);
    }
    for (int k = 0; k < s->consts.n_cyl; k++) {
        printf("valve%d_vent_time_s=%.3f\n", k + 1, (double)r->vent_steps[k] * dt);
        printf("valve%d_vent_cycles=%lu\n", k + 1, r->vent_cycles[k]);
    }
    if (s->consts.p.brake.supply) {
        /* the supply reservoir at the end of the run (the stop, when the car stopped) */
        printf("air_res_kPa_end=%.3f\n", (double)(s->state.brake.p_res / 1000.0f));
    }
    printf("wsp_watchdog_trips=%lu\n", (unsigned long)hal_bench_watchdog_trips());
    printf("wsp_sensor_faults=%lu\n", (unsigned long)hal_bench_sensor_faults());
    for (uint32_t i = 0; i < VASCU_AXLES; i++) {
        char line[160];
        if (vbench_sensor_line(i, line, sizeof line)) fputs(line, stdout);
    }
    printf("drive_line_fault_steps=%lu\n", (unsigned long)s->fault_steps);
    hal_capture_stats_t cs;
    hal_capture_stats(&cs);
    printf("pulse_refused=%lu\n", (unsigned long)b->counts.pulse_refused);
    printf("capture_dropped=%lu\n", (unsigned long)cs.dropped);
    printf("events_ahead=%lu\n", (unsigned long)b->counts.capture_ahead);
    printf("sim_dt_s=%g\n", dt);
    printf("sim_steps=%lu\n", (unsigned long)sim_steps_done(s));
    printf("wall_time_s=%.6f\n", wall);
    printf("realtime_factor=%.1f\n", wall > 0.0 ? (double)sim_time_s(s) / wall : 0.0);
}

/* Scenario errors after the first SCENARIO_ERRORS_SHOWN are counted, not printed: a file that
 * is not a scenario at all (a CSV, a binary) gives one screen, then "and N more". */
#define SCENARIO_ERRORS_SHOWN 20
struct capped {
    int shown, more;
};

static void capped_stderr(void *ctx, const char *text, size_t len)
{
    struct capped *c = ctx;
    if (c->shown == SCENARIO_ERRORS_SHOWN) {
        c->more++;
        return;
    }
    c->shown++;
    hostsim_stderr(NULL, text, len);
}

/* A scenario line's bytes as the link takes them (firmware/link/shell.c): printable ASCII
 * and tabs; anything else, a NUL included, refuses the line (ERR 06) with the byte named.
 * Returns 0 or the error code replied. */
static int check_bytes(const char *line, size_t n, int lineno, const struct cmd_out *out)
{
    static const unsigned char bom[3] = {0xEF, 0xBB, 0xBF};
    if (lineno == 1 && n >= 3 && memcmp(line, bom, 3) == 0) {
        return cmd_error(out, ERR_SYNTAX, "UTF-8 byte order mark (BOM) at the start of the "
                                          "file: save it as plain ASCII, without BOM");
    }
    for (size_t i = 0; i < n; i++) {
        unsigned char ch = (unsigned char)line[i];
        if ((ch < 0x20 && ch != '\t') || ch > 0x7e) {
            char why[64];
            snprintf(why, sizeof why, "non-printable character 0x%02X at column %zu", ch, i + 1);
            return cmd_error(out, ERR_SYNTAX, why);
        }
    }
    return 0;
}

static int load_scenario(struct scenario *sc, struct sim *s, const char *path)
{
#if defined(__unix__) || defined(__APPLE__)
    struct stat st;
    if (stat(path, &st) != 0) {
        fprintf(stderr, "host-sim: cannot open %s: %s\n", path, strerror(errno));
        return -1;
    }
    if (!S_ISREG(st.st_mode)) {
        fprintf(stderr, "host-sim: %s is not a regular file (a directory, device or pipe): give "
                        "a scenario file\n", path);
        return -1;
    }
#endif
    FILE *f = fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "host-sim: cannot open %s\n", path);
        return -1;
    }
    char line[512];
    struct capped cap = {0, 0};
    struct cmd_errors rf = {capped_stderr, &cap, path, 0};
    struct cmd_out out = {cmd_errors_write, &rf};
    int bad = 0;
    for (;;) {
        /* one line by bytes, NULs included; CR, LF or CRLF end it; an overlong one is
         * consumed whole and refused once */
        size_t n = 0;
        int ch, any = 0, too_long = 0;
        while ((ch = fgetc(f)) != EOF && ch != '\n') {
            any = 1;
            if (n < sizeof line - 1) {
                line[n++] = (char)ch;
            } else {
                too_long = 1;
            }
        }
        if (!any && ch == EOF) break;
        rf.line++;
        while (n && line[n - 1] == '\r') n--;
        line[n] = '\0';
        if (too_long) {
            cmd_error(&out, ERR_SYNTAX, "line too long");
            bad = 1;
            sc->lines++;
        } else if (check_bytes(line, n, rf.line, &out) != 0) {
            bad = 1;
            sc->lines++; /* counted as scenario_line counts every line */
        } else if (scenario_line(sc, s, line, &out) != 0) {
            bad = 1;
        }
        if (ch == EOF) break;
    }
    if (ferror(f)) {
        fprintf(stderr, "host-sim: cannot read %s: %s\n", path, strerror(errno));
        bad = 1;
    }
    fclose(f);
    if (cap.more) fprintf(stderr, "host-sim: %s: and %d more errors\n", path, cap.more);
    return bad ? -1 : 0;
}

/* Output files: a write or close that fails ends the run (exit 1) naming the file. */
static int out_failed(FILE *f, const char *path)
{
    if (!ferror(f)) return 0;
    fprintf(stderr, "host-sim: writing %s failed (disk full or not writable): output incomplete\n",
            path);
    return 1;
}

static int out_close(FILE *f, const char *path)
{
    if (!f) return 0;
    int bad = ferror(f);
    if (fclose(f) != 0 || bad) {
        fprintf(stderr, "host-sim: writing %s failed (disk full or not writable): output "
                        "incomplete\n", path);
        return 1;
    }
    return 0;
}

static const char *base_name(const char *path)
{
    const char *b = strrchr(path, '/');
    b = b ? b + 1 : path;
    static char name[64];
    size_t n = 0;
    while (b[n] && b[n] != '.' && n < sizeof name - 1) {
        name[n] = b[n];
        n++;
    }
    name[n] = '\0';
    return name;
}

int main(int argc, char **argv)
{
    static struct sim s;
    static struct scenario sc;
    sim_init(&s);
    scenario_init(&sc);
    const char *csv_path = NULL, *scenario_path = NULL, *vcd_path = NULL, *tlm_path = NULL;
    int list_params = 0;
    struct serve_opts serve = {NULL, 1.0, NULL, 1, NULL};
    /* Flags are applied after the scenario's own settings, so they override them. */
    const char *sets[64];
    int n_sets = 0;
    static const char *const with_value[] = {"--set", "--csv", "--telemetry", "--vcd",
                                             "--vcd-timescale", "--serve", "--serve-speed",
                                             "--nvm", "--timer-hz", NULL};
    for (int i = 1; i < argc; i++) {
        for (int k = 0; with_value[k]; k++) {
            if (strcmp(argv[i], with_value[k]) == 0 && i + 1 == argc) {
                fprintf(stderr, "host-sim: %s needs a value (%s)\n", argv[i],
                        k == 0 ? "--set NAME=VALUE" : "see host-sim --help");
                return 2;
            }
        }
        if (strcmp(argv[i], "--set") == 0 && i + 1 < argc) {
            if (n_sets == 64) {
                fprintf(stderr, "host-sim: too many --set\n");
                return 2;
            }
            sets[n_sets++] = argv[++i];
        } else if (strcmp(argv[i], "--csv") == 0 && i + 1 < argc) {
            csv_path = argv[++i];
        } else if (strcmp(argv[i], "--telemetry") == 0 && i + 1 < argc) {
            tlm_path = argv[++i];
        } else if (strcmp(argv[i], "--vcd") == 0 && i + 1 < argc) {
            vcd_path = argv[++i];
        } else if (strcmp(argv[i], "--vcd-timescale") == 0 && i + 1 < argc) {
            if (vcd_timescale_ps(argv[++i], &serve.vcd_timescale_ps) != 0) {
                fprintf(stderr, "host-sim: --vcd-timescale %s: expected 1ps, 10ps, 100ps, 1ns, "
                                "10ns, 100ns or 1us\n", argv[i]);
                return 2;
            }
        } else if (strcmp(argv[i], "--serve") == 0 && i + 1 < argc) {
            serve.spec = argv[++i];
            if (serve_check_spec(serve.spec) != 0) return 2;
        } else if (strcmp(argv[i], "--serve-speed") == 0 && i + 1 < argc) {
            float x;
            if (parse_float(argv[++i], &x) != 0 || !(x >= 0.01f && x <= 1000.0f)) {
                fprintf(stderr, "host-sim: --serve-speed: expected a number from 0.01 to 1000\n");
                return 2;
            }
            serve.speed = (double)x;
        } else if (strcmp(argv[i], "--timer-hz") == 0 && i + 1 < argc) {
            /* A whole number of MHz keeps whole ticks per microsecond (telemetry times) and
             * per 250 ps (VCD); 8-200 MHz covers every STM32F4 timer clock. */
            float hz;
            if (parse_float(argv[++i], &hz) != 0 || !(hz >= 8e6f && hz <= 200e6f) ||
                (uint32_t)hz % 1000000u != 0u) {
                fprintf(stderr, "host-sim: --timer-hz '%s': give the board's timer clock, a "
                                "whole number of MHz from 8e6 to 200e6 (84e6 F405/F407, 90e6 "
                                "F446, 100e6 F411)\n", argv[i]);
                return 2;
            }
            s.timer_hz = (uint32_t)hz;
        } else if (strcmp(argv[i], "--params") == 0) {
            list_params = list_params ? list_params : 1;
        } else if (strcmp(argv[i], "--long") == 0) {
            list_params = 2;
        } else if (strcmp(argv[i], "--nvm") == 0 && i + 1 < argc) {
            serve.nvm_path = argv[++i];
        } else if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            usage(stdout);
            return 0;
        } else if (strcmp(argv[i], "--version") == 0) {
            printf("host-sim (%s)\n", WSP_VERSION);
            return 0;
        } else if (argv[i][0] == '-' || scenario_path) {
            fprintf(stderr, "host-sim: unexpected argument '%s'\n", argv[i]);
            usage(stderr);
            return 2;
        } else {
            scenario_path = argv[i];
        }
    }
    if (scenario_path && load_scenario(&sc, &s, scenario_path) != 0) {
        fprintf(stderr, "host-sim: scenario rejected, nothing run\n");
        return 2;
    }
    for (int i = 0; i < n_sets; i++) {
        char line[CMD_LINE_MAX + 16];
        const char *eq = strchr(sets[i], '=');
        if (!eq || strlen(sets[i]) > CMD_LINE_MAX) {
            fprintf(stderr, "host-sim: --set %s: expected NAME=VALUE\n", sets[i]);
            return 2;
        }
        snprintf(line, sizeof line, "set %.*s %s", (int)(eq - sets[i]), sets[i], eq + 1);
        struct cmd_errors rf = {hostsim_stderr, NULL, "--set", i + 1};
        struct cmd_out out = {cmd_errors_write, &rf};
        if (cmd_exec(&s, line, &out) != 0) {
            return 2;
        }
    }
    if (scenario_path) {
        struct cmd_errors rf = {hostsim_stderr, NULL, scenario_path, 0};
        struct cmd_out out = {cmd_errors_write, &rf};
        if (scenario_check(&sc, &s, &rf.line, &out) != 0) {
            fprintf(stderr, "host-sim: scenario rejected, nothing run\n");
            return 2;
        }
    }
    if (list_params == 2) {
        /* the link's `params` listing (ranges, default, live flag, description) */
        struct cmd_out out = {params_stdout, NULL};
        return cmd_exec(&s, "params", &out) == 0 ? 0 : 1;
    }
    if (list_params) {
        char val[32];
        for (size_t i = 0; i < param_count(); i++) {
            const struct param_desc *d = param_at(i);
            param_format(&s.cfg, d, val, sizeof val);
            printf("%s %s %s\n", d->name, val, d->unit);
        }
        return 0;
    }
    if (serve.spec) {
        if (csv_path || tlm_path) {
            fprintf(stderr, "host-sim: --csv and --telemetry are batch options; with --serve, "
                            "record with tools/wsp_client.py\n");
            return 2;
        }
        serve.vcd_path = vcd_path;
        return serve_run(&s, &sc, &serve);
    }
    if (serve.nvm_path) {
        fprintf(stderr, "host-sim: --nvm is a --serve option (the store of save and load)\n");
        return 2;
    }
    const char *why = "";
    int start_rc = sim_start(&s, &why);
    if (start_rc != 0) {
        fprintf(stderr, "host-sim: ERR %02d %s\n", -start_rc, why);
        return 2;
    }
    scenario_run_start(&sc, &s);
    static struct bench bench;
    static struct vcd vcd;
    if (bench_init(&bench, &s, vcd_path ? &vcd : NULL, vcd_path, serve.vcd_timescale_ps) != 0) {
        fprintf(stderr, "host-sim: cannot write %s\n", vcd_path);
        return 2;
    }
    FILE *csv = NULL;
    if (csv_path) {
        csv = fopen(csv_path, "w");
        if (!csv) {
            fprintf(stderr, "host-sim: cannot write %s\n", csv_path);
            return 2;
        }
        csv_header(csv, &s);
    }
    FILE *tlm = NULL;
    uint32_t tlm_seq = 0;
    char tlm_line[TLM_LINE_MAX];
    if (tlm_path) {
        tlm = fopen(tlm_path, "w");
        if (!tlm) {
            fprintf(stderr, "host-sim: cannot write %s\n", tlm_path);
            return 2;
        }
    }
    unsigned long log_every = (unsigned long)(1.0 / ((double)s.cfg.log_rate * (double)s.cfg.plant.dt) + 0.5);
    if (log_every == 0) log_every = 1;
    struct cmd_errors rf = {hostsim_stderr, NULL, "at", 0};
    struct cmd_out events_out = {cmd_errors_write, &rf};
    double t0 = wall_s();
    /* The state at t = 0 first, as the CSV and the served stream: seq 0 is t = 0 everywhere. */
    if (csv) csv_row(csv, &s);
    if (tlm) {
        size_t n = tlm_format(&s, tlm_seq++, 0, tlm_line, sizeof tlm_line);
        fwrite(tlm_line, 1, n, tlm);
    }
    int rc = 0;
    while (s.running) {
        int step_rc = bench_step(&bench, &s, &sc, &events_out);
        int log_now = s.state.step % log_every == 0 || !s.running;
        if (tlm && (log_now || step_rc == SIM_ERR_DIVERGED)) {
            /* the run's last line carries FINISHED, and TLM_ERROR when the guard ended it */
            uint32_t extra = tlm_bench_status();
            size_t n = tlm_format(&s, tlm_seq++, extra, tlm_line, sizeof tlm_line);
            fwrite(tlm_line, 1, n, tlm);
        }
        if (step_rc == SIM_ERR_DIVERGED) {
            /* never a stop: no summary, the `#` line on both streams, exit 1 */
            char msg[200];
            snprintf(msg, sizeof msg, "# run ended as an error at t=%.6f s: %s (the model "
                     "left physics: not a result)\n", (double)sim_time_s(&s), s.error_why);
            fputs(msg, stdout);
            fprintf(stderr, "host-sim: %s", msg);
            rc = 1;
            break;
        }
        if (step_rc != 0) {
            fprintf(stderr, "host-sim: tooth engine error at t=%g s\n", (double)sim_time_s(&s));
            rc = 1;
            break;
        }
        if (csv && log_now) {
            csv_row(csv, &s);
            if (out_failed(csv, csv_path)) return 1;
        }
        if (tlm && log_now && out_failed(tlm, tlm_path)) return 1;
    }
    double wall = wall_s() - t0;
    if (out_close(csv, csv_path) | out_close(tlm, tlm_path)) return 1;
    if (vcd_end(&vcd, sim_tick(&s)) != 0) {
        fprintf(stderr, "host-sim: writing %s failed\n", vcd_path);
        return 1;
    }
    if (rc) return rc;
    print_summary(&s, &bench, scenario_path ? base_name(scenario_path) : "default", wall);
    if (fflush(stdout) != 0 || ferror(stdout)) {
        fprintf(stderr, "host-sim: writing the summary to stdout failed\n");
        return 1;
    }
    return sc.errors ? 1 : 0;
}
