/* The command language: one line in, one reply out (`OK ...` or `ERR <code> <reason>`), the
 * same on the serial link, in scenario files and from host-sim's flags.
 *   help | version | params | get NAME | set NAME VALUE | run | stop | reset | status
 *   | stream RATE|off | fault OUT KIND [ARGS] | fault clear | track [X0 X1 MU [PERIOD ON]]
 *   | track clear | save | load | defaults
 * (`help` replies with this list; scenario files add `at T COMMAND`, firmware/link/scenario.h.)
 * A rejected line changes nothing. */
#ifndef WSP_FIRMWARE_CMD_H
#define WSP_FIRMWARE_CMD_H

#include <stddef.h>
#include <stdint.h>

#include "firmware/emu/sim.h"

#define CMD_LINE_MAX 120 /* longest accepted line, without its terminator */
#define WSP_VERSION "wsp-plant 0.1.0"

/* Where replies go. */
struct cmd_out {
    void (*write)(void *ctx, const char *text, size_t len);
    void *ctx;
};

/* Execute one line (without CR/LF). Returns 0 for OK or the ERR_* code replied (negative,
 * model/status.h). */
int cmd_exec(struct sim *s, const char *line, const struct cmd_out *out);

/* Splits line on blanks (spaces, tabs) into a copy in buf (CMD_LINE_MAX + 1 bytes): up to
 * max words, tok[k] each NUL-ended (tok[k] - buf is the word's offset in line). Returns the
 * word count, or -1 for a line longer than CMD_LINE_MAX or with more than max words. The one
 * tokenizer of the command language (commands, `at` lines, the platform's dispatch). */
#define CMD_WORDS_MAX 8
int cmd_split(const char *line, char *buf, char **tok, int max);
/* A blank line or a comment (`#` first after any blanks): nothing to do, no reply. */
int cmd_is_comment(const char *line);

/* Timed events' commands resolved when loaded: `set NAME VALUE`, `stream RATE|off`,
 * `fault ...` and `stop` are parsed when the line is loaded, so running one inside a model
 * step is a store and a reply, not a parse (tokenizing, searching the registry and parsing
 * numbers in software doubles cost hundreds to thousands of instructions). */
struct cmd_set {
    struct param_value pv;
    char text[32]; /* the value as the reply shows it */
};
/* A parsed `fault` line: applied when it runs onto the output's fault in force then, as
 * kinds combine. */
struct cmd_fault {
    uint8_t clear;    /* `fault clear` */
    uint8_t output;   /* 2k = axle k+1 channel A, 2k+1 = channel B */
    uint8_t kind;     /* none, open, high, low, missing, jitter, teeth */
    uint8_t has_seed; /* jitter with a SEED */
    uint32_t a, b;    /* the kind's numbers, in the order of the line */
    char name[3];     /* "1a".."4b", for the reply */
};
struct cmd_stream {
    float hz;      /* 0: off */
    char text[24]; /* the argument as given, for the reply */
};
enum cmd_prep_kind { CMD_PREP_SET, CMD_PREP_FAULT, CMD_PREP_STREAM, CMD_PREP_STOP };
struct cmd_prepared {
    enum cmd_prep_kind kind;
    union {
        struct cmd_set set;
        struct cmd_fault fault;
        struct cmd_stream stream;
    } u;
};
/* A timed event's COMMAND checked as far as it can be before the run and parsed into *p:
 * `set` of a known live parameter with a valid value, `stream RATE|off`, `fault ...`
 * (outputs, kinds and numbers), `stop`. 0 (nothing written), or the error code replied. */
int cmd_prepare(const char *line, struct cmd_prepared *p, const struct cmd_out *out);
/* Exactly what cmd_exec does for that line now: for a set, the combined checks, store and
 * OK NAME VALUE; for a fault, its application and reply (or refusal: channel B off, tooth
 * engine); for stream, the rate and OK stream RATE; for stop, as `stop`. */
int cmd_exec_prepared(struct sim *s, const struct cmd_prepared *p, const struct cmd_out *out);

/* The run's counters at zero (overruns, telemetry and link losses): at `reset` and at the
 * start of every run (scenario_run_start). */
void cmd_counters_reset(struct sim *s);

/* The one sink for replies nobody waits for (scenario files, host-sim's flags, timed
 * events): OK replies are dropped; each error reply (one write starting with ERR) goes to
 * emit as one line "PREFIX:LINE: ERR ..." (":LINE" only when line > 0). A cmd_out with
 * write = cmd_errors_write and ctx = &a struct cmd_errors. */
struct cmd_errors {
    void (*emit)(void *ctx, const char *text, size_t len);
    void *ctx;
    const char *prefix;
    int line;
};
void cmd_errors_write(void *errors, const char *text, size_t len);

/* Write text / an error reply through out. An error reply is always one write of its whole
 * line, starting with "ERR", so a sink can pick errors out by their first three bytes. */
void cmd_puts(const struct cmd_out *out, const char *text);
int cmd_error(const struct cmd_out *out, int code, const char *reason);

#endif
