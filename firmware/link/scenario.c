#include "firmware/link/scenario.h"

#include <string.h>

void scenario_init(struct scenario *sc)
{
    sc->count = 0;
    sc->next = 0;
    sc->errors = 0;
    sc->lines = 0;
}

int scenario_line(struct scenario *sc, struct sim *s, const char *line, const struct cmd_out *out)
{
    const char *p = line;
    sc->lines++;
    while (*p == ' ' || *p == '\t') p++;
    if (*p == '\0' || *p == '#') {
        return 0;
    }
    if (strncmp(p, "at", 2) == 0 && (p[2] == ' ' || p[2] == '\t')) {
        p += 3;
        while (*p == ' ' || *p == '\t') p++;
        char num[32];
        size_t n = 0;
        while (*p && *p != ' ' && *p != '\t' && n < sizeof num - 1) num[n++] = *p++;
        num[n] = '\0';
        while (*p == ' ' || *p == '\t') p++;
        float t;
        int rc = parse_float(num, &t);
        if (rc != NUM_OK) {
            sc->errors++;
            return cmd_error(out, ERR_BAD_VALUE, num_error(rc));
        }
        if (!(t >= 0.0f && t <= SCENARIO_T_MAX)) {
            sc->errors++;
            return cmd_error(out, ERR_RANGE, "at: T 0..1000000 s");
        }
        if (*p == '\0') {
            sc->errors++;
            return cmd_error(out, ERR_SYNTAX, "at: missing command");
        }
        if (strlen(p) > CMD_LINE_MAX) {
            sc->errors++;
            return cmd_error(out, ERR_SYNTAX, "line too long");
        }
        rc = cmd_check_timed(p, out);
        if (rc) {
            sc->errors++;
            return rc;
        }
        if (sc->count == SCENARIO_MAX_EVENTS) {
            sc->errors++;
            return cmd_error(out, ERR_STATE, "too many timed events");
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
        strcpy(sc->ev[k].cmd, p);
        sc->ev[k].prepared = cmd_prepare(p, &sc->ev[k].prep) == 0;
        sc->count++;
        return 0;
    }
    int rc = cmd_exec(s, p, out);
    if (rc) {
        sc->errors++;
    }
    return rc;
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
        int rc = ev->prepared ? cmd_exec_prepared(s, &ev->prep, out) : cmd_exec(s, ev->cmd, out);
        if (rc != 0) {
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
        if (ev->prepared && ev->prep.kind == CMD_PREP_FAULT && !ev->prep.u.fault.clear &&
            ev->prep.u.fault.output % 2u && !s->cfg.channel_b) {
            *line = ev->line;
            return cmd_error(out, ERR_STATE, "channel B is off (set tooth.channel_b 1)");
        }
    }
    return 0;
}
