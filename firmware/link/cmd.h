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

/* Timed events' commands resolved ahead of their time: `set NAME VALUE` and `fault ...` are
 * parsed when the line is loaded, so running one inside a model step is a store and a reply,
 * not a parse (tokenizing, searching the registry and parsing numbers cost thousands of
 * instructions). */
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
enum cmd_prep_kind { CMD_PREP_SET, CMD_PREP_FAULT };
struct cmd_prepared {
    enum cmd_prep_kind kind;
    union {
        struct cmd_set set;
        struct cmd_fault fault;
    } u;
};
/* Checks a timed event's COMMAND as far as it can be checked before the run: `set` of a
 * known live parameter with a valid value, `stream RATE|off`, `fault ...` (syntax and
 * numbers), `stop`. 0 (nothing written), or the error code replied. */
int cmd_check_timed(const char *line, const struct cmd_out *out);
/* 0 and *p filled if line is a valid `set` of a known parameter with a valid value, or a
 * valid `fault` line; -1 otherwise (run such a line with cmd_exec, which gives its error). */
int cmd_prepare(const char *line, struct cmd_prepared *p);
/* Exactly what cmd_exec does for that line now: for a set, ERR_BUSY for a parameter that
 * cannot change while running, else store and reply OK NAME VALUE; for a fault, its
 * application and reply (or refusal: channel B off, tooth engine). */
int cmd_exec_prepared(struct sim *s, const struct cmd_prepared *p, const struct cmd_out *out);

/* Write text / an error reply through out. An error reply is always one write of its whole
 * line, starting with "ERR", so a sink can pick errors out by their first three bytes. */
void cmd_puts(const struct cmd_out *out, const char *text);
int cmd_error(const struct cmd_out *out, int code, const char *reason);

#endif
