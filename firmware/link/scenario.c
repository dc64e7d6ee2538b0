#include "firmware/link/scenario.h"

#include <string.h>

void scenario_init(struct scenario *sc)
{
    sc->count = 0;
    sc->next = 0;
    sc->errors = 0;
    sc->lines = 0;
}

/* `at` alone: every event as `at T COMMAND`, then OK at N. */
static int list_events(const struct scenario *sc, const struct cmd_out *out)
{
    char t[24];
    for (int i = 0; i < sc->count; i++) {
        format_float(sc->ev[i].t, t, sizeof t);
        cmd_puts(out, "at ");
        cmd_puts(out, t);
        cmd_puts(out, " ");
        cmd_puts(out, sc->ev[i].cmd);
        cmd_puts(out, "\n");
    }
    format_uint(t, sizeof t, 0, (uint64_t)sc->count, 10u, 1u);
    cmd_puts(out, "OK at ");
    cmd_puts(out, t);
    cmd_puts(out, "\n");
    return 0;
}

/* `at ...` with its words in tok (the line's copy): 0 or the error code replied. */
static int at_line(struct scenario *sc, const struct sim *s, const char *line, int n,
                   char *const *tok, const char *buf, const struct cmd_out *out)
{
    if (n == 1) return list_events(sc, out);
    if (s->running) return cmd_error(out, ERR_BUSY, "at: timed events are set up before run");
    if (n == 2 && strcmp(tok[1], "clear") == 0) {
        int lines = sc->lines;
        scenario_init(sc);
        sc->lines = lines;
        cmd_puts(out, "OK at clear\n");
        return 0;
    }
    float t;
    int rc = parse_float(tok[1], &t);
    if (rc != NUM_OK) return cmd_error(out, ERR_BAD_VALUE, num_error(rc));
    if (!(t >= 0.0f && t <= SCENARIO_T_MAX)) return cmd_error(out, ERR_RANGE, "at: T 0..1000000 s");
    if (n == 2) return cmd_error(out, ERR_SYNTAX, "at: missing command (at T COMMAND)");
    const char *cmd = line + (tok[2] - buf);
    struct cmd_prepared prep;
    rc = cmd_prepare(cmd, &prep, out);
    if (rc) return rc;
    if (sc->count == SCENARIO_MAX_EVENTS) {
        return cmd_error(out, ERR_STATE, "too many timed events (64): at clear first");
    }
    /* Insert after every event with time <= t: time order, file order for ties. */
    int k = sc->count;
    while (k > 0 && sc->ev[k - 1].t > t) {
        sc->ev[k] = sc->ev[k - 1];
        k--;
    }
    sc->ev[k].t = t;
    sc->ev[k].step_dt = s->cfg.plant.dt;
    sc->ev[k].step = sim_steps_of(t, s->cfg.plant.dt);
    sc->ev[k].line = sc->lines;
    strcpy(sc->ev[k].cmd, cmd);
    sc->ev[k].prep = prep;
    sc->count++;
    cmd_puts(out, "OK ");
    cmd_puts(out, line + (tok[0] - buf));
    cmd_puts(out, "\n");
    return 0;
}

int scenario_line(struct scenario *sc, struct sim *s, const char *line, const struct cmd_out *out)
{
    char buf[CMD_LINE_MAX + 1];
    char *tok[CMD_WORDS_MAX];
    sc->lines++;
    if (cmd_is_comment(line)) {
        return 0;
    }
    int n = cmd_split(line, buf, tok, CMD_WORDS_MAX);
    /* An overlong line or one with too many words: cmd_exec replies why. */
    int rc = n > 0 && strcmp(tok[0], "at") == 0 ? at_line(sc, s, line, n, tok, buf, out)
                                                : cmd_exec(s, line, out);
    if (rc) {
        sc->errors++;
    }
    return rc;
}

void scenario_run_start(struct scenario *sc, struct sim *s)
{
    sc->next = 0;
    sc->errors = 0;
    cmd_counters_reset(s);
}

void scenario_dispatch(struct scenario *sc, struct sim *s, const struct cmd_out *out)
{
    const float dt = s->consts.p.dt;
    while (sc->next < sc->count) {
        struct scenario_event *ev = &sc->ev[sc->next];
        if (ev->step_dt != dt) {
            ev->step_dt = dt; /* sim.dt changed after loading */
            ev->step = sim_steps_of(ev->t, dt);
        }
        if (ev->step > s->state.step) {
            break;
        }
        if (cmd_exec_prepared(s, &ev->prep, out) != 0) {
            sc->errors++;
        }
        sc->next++;
    }
}

int scenario_check(const struct scenario *sc, const struct sim *s, int *line,
                   const struct cmd_out *out)
{
    for (int i = 0; i < sc->count; i++) {
        const struct scenario_event *ev = &sc->ev[i];
        if (ev->prep.kind == CMD_PREP_FAULT && !ev->prep.u.fault.clear &&
            ev->prep.u.fault.output % 2u && !s->cfg.channel_b) {
            *line = ev->line;
            return cmd_error(out, ERR_STATE, "channel B is off (set tooth.channel_b 1)");
        }
    }
    return 0;
}
