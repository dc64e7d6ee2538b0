#include "firmware/cmd.h"

#include <string.h>

#define MAX_TOKENS 4

void cmd_puts(const struct cmd_out *out, const char *text)
{
    out->write(out->ctx, text, strlen(text));
}

int cmd_error(const struct cmd_out *out, int code, const char *reason)
{
    char buf[96];
    size_t n = 0;
    const char *head = "ERR ";
    while (*head) buf[n++] = *head++;
    buf[n++] = (char)('0' + code / 10 % 10);
    buf[n++] = (char)('0' + code % 10);
    buf[n++] = ' ';
    while (*reason && n < sizeof buf - 2) buf[n++] = *reason++;
    buf[n++] = '\n';
    out->write(out->ctx, buf, n);
    return code;
}

/* Split on blanks into at most MAX_TOKENS; returns the count, or -1 for too many. */
static int tokenize(char *line, char **tok)
{
    int n = 0;
    char *p = line;
    for (;;) {
        while (*p == ' ' || *p == '\t') p++;
        if (!*p) return n;
        if (n == MAX_TOKENS) return -1;
        tok[n++] = p;
        while (*p && *p != ' ' && *p != '\t') p++;
        if (*p) *p++ = '\0';
    }
}

static void cmd_params(const struct sim *s, const struct cmd_out *out)
{
    struct wsp_config def;
    config_defaults(&def);
    char line[256], val[32], dv[32], lo[32], hi[32];
    for (size_t i = 0; i < param_count(); i++) {
        const struct param_desc *d = param_at(i);
        param_format(&s->cfg, d, val, sizeof val);
        param_format(&def, d, dv, sizeof dv);
        size_t n = 0;
        const char *parts[16];
        int np = 0;
        parts[np++] = d->name;
        parts[np++] = " ";
        parts[np++] = val;
        parts[np++] = " ";
        parts[np++] = d->unit;
        if (d->type == PARAM_ENUM) {
            parts[np++] = " choices=";
            /* choices joined by | */
            char *c = lo;
            size_t cl = 0;
            for (int k = 0; d->choices[k]; k++) {
                const char *q = d->choices[k];
                if (k && cl + 1 < sizeof lo) c[cl++] = '|';
                while (*q && cl + 1 < sizeof lo) c[cl++] = *q++;
            }
            c[cl] = '\0';
            parts[np++] = lo;
        } else {
            format_float(d->min, lo, sizeof lo);
            format_float(d->max, hi, sizeof hi);
            parts[np++] = " min=";
            parts[np++] = lo;
            parts[np++] = " max=";
            parts[np++] = hi;
        }
        parts[np++] = " default=";
        parts[np++] = dv;
        parts[np++] = d->flags & PARAM_LIVE ? " live" : "";
        parts[np++] = " # ";
        parts[np++] = d->desc;
        for (int k = 0; k < np; k++) {
            for (const char *q = parts[k]; *q && n + 2 < sizeof line; q++) line[n++] = *q;
        }
        line[n++] = '\n';
        out->write(out->ctx, line, n);
    }
}

static void cmd_status(const struct sim *s, const struct cmd_out *out)
{
    char buf[160], t[24], v[24];
    format_float(sim_time_s(s), t, sizeof t);
    format_float(s->state.v_body * 3.6f, v, sizeof v);
    const char *st = s->running ? "running" : (s->finished ? "finished" : "idle");
    size_t n = 0;
    const char *parts[] = {"OK state=", st, " t=", t, " v_kmh=", v, "\n"};
    for (size_t k = 0; k < sizeof parts / sizeof parts[0]; k++) {
        for (const char *q = parts[k]; *q && n + 1 < sizeof buf; q++) buf[n++] = *q;
    }
    out->write(out->ctx, buf, n);
}

int cmd_exec(struct sim *s, const char *line, const struct cmd_out *out)
{
    size_t len = strlen(line);
    if (len > CMD_LINE_MAX) {
        return cmd_error(out, ERR_SYNTAX, "line too long");
    }
    for (size_t i = 0; i < len; i++) {
        unsigned char ch = (unsigned char)line[i];
        if ((ch < 0x20 && ch != '\t') || ch > 0x7e) {
            return cmd_error(out, ERR_SYNTAX, "non-printable character");
        }
    }
    char buf[CMD_LINE_MAX + 1];
    memcpy(buf, line, len + 1);
    char *tok[MAX_TOKENS];
    int n = tokenize(buf, tok);
    if (n < 0) {
        return cmd_error(out, ERR_SYNTAX, "too many arguments");
    }
    if (n == 0) {
        return cmd_error(out, ERR_SYNTAX, "empty line");
    }
    const char *c = tok[0];
    if (strcmp(c, "set") == 0) {
        if (n != 3) return cmd_error(out, ERR_SYNTAX, "usage: set NAME VALUE");
        const char *why = "";
        int rc = param_set(&s->cfg, tok[1], tok[2], s->running, &why);
        if (rc) return cmd_error(out, rc, why);
        char val[32];
        param_format(&s->cfg, param_find(tok[1]), val, sizeof val);
        cmd_puts(out, "OK ");
        cmd_puts(out, tok[1]);
        cmd_puts(out, " ");
        cmd_puts(out, val);
        cmd_puts(out, "\n");
        return 0;
    }
    if (strcmp(c, "get") == 0) {
        if (n != 2) return cmd_error(out, ERR_SYNTAX, "usage: get NAME");
        const struct param_desc *d = param_find(tok[1]);
        if (!d) return cmd_error(out, ERR_UNKNOWN_PARAM, "unknown parameter");
        char val[32];
        param_format(&s->cfg, d, val, sizeof val);
        cmd_puts(out, "OK ");
        cmd_puts(out, d->name);
        cmd_puts(out, " ");
        cmd_puts(out, val);
        cmd_puts(out, " ");
        cmd_puts(out, d->unit);
        cmd_puts(out, "\n");
        return 0;
    }
    static const char *const no_arg[] = {"params", "run", "stop", "reset", "status", "version",
                                         "help", NULL};
    int known = 0;
    for (int i = 0; no_arg[i]; i++) known |= strcmp(c, no_arg[i]) == 0;
    if (!known) {
        return cmd_error(out, ERR_UNKNOWN_COMMAND, "unknown command (try help)");
    }
    if (n != 1) {
        return cmd_error(out, ERR_SYNTAX, "this command takes no arguments");
    }
    if (strcmp(c, "params") == 0) {
        cmd_params(s, out);
        cmd_puts(out, "OK params\n");
        return 0;
    }
    if (strcmp(c, "run") == 0) {
        if (s->running) return cmd_error(out, ERR_STATE, "already running");
        const char *why = "";
        int rc = sim_start(s, &why);
        if (rc) return cmd_error(out, rc, why);
        cmd_puts(out, "OK run\n");
        return 0;
    }
    if (strcmp(c, "stop") == 0) {
        sim_stop(s);
        cmd_puts(out, "OK stop\n");
        return 0;
    }
    if (strcmp(c, "reset") == 0) {
        /* Back to t = 0 at train.v0, not running; the configuration stays. */
        const char *why = "";
        int rc = sim_start(s, &why);
        if (rc) return cmd_error(out, rc, why);
        sim_stop(s);
        cmd_puts(out, "OK reset\n");
        return 0;
    }
    if (strcmp(c, "status") == 0) {
        cmd_status(s, out);
        return 0;
    }
    if (strcmp(c, "version") == 0) {
        cmd_puts(out, "OK " WSP_VERSION "\n");
        return 0;
    }
    if (strcmp(c, "help") == 0) {
        cmd_puts(out, "commands: help | version | params | get NAME | set NAME VALUE | run | stop"
                      " | reset | status; scenario files also: at T COMMAND\n");
        cmd_puts(out, "OK help\n");
        return 0;
    }
    return cmd_error(out, ERR_UNKNOWN_COMMAND, "unknown command (try help)");
}
