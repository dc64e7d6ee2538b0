/* The command language: one line in, one reply out (`OK ...` or `ERR <code> <reason>`), the
 * same on the serial link, in scenario files and from host-sim's flags.
 *   help | version | params | get NAME | set NAME VALUE | run | stop | reset | status
 * A rejected line changes nothing. */
#ifndef WSP_FIRMWARE_CMD_H
#define WSP_FIRMWARE_CMD_H

#include <stddef.h>

#include "firmware/sim.h"

#define CMD_LINE_MAX 120 /* longest accepted line, without its terminator */
#define WSP_VERSION "wsp-plant 0.1.0"

/* Where replies go. */
struct cmd_out {
    void (*write)(void *ctx, const char *text, size_t len);
    void *ctx;
};

/* Execute one line (without CR/LF). Returns 0 for OK or the enum wsp_err code replied. */
int cmd_exec(struct sim *s, const char *line, const struct cmd_out *out);

/* `set NAME VALUE` resolved ahead of its time (a scenario's timed events): the name and value
 * are parsed when the line is loaded, so running it inside a model step is a store, not a
 * parse (parsing a number and searching the registry cost thousands of instructions). */
struct cmd_set {
    struct param_value pv;
    char text[32]; /* the value as the reply shows it */
};
/* 0 and *p filled if line is a valid `set` of a known parameter with a valid value; -1
 * otherwise (run such a line with cmd_exec, which gives its error). */
int cmd_prepare_set(const char *line, struct cmd_set *p);
/* Exactly what cmd_exec does for that line now: ERR_BUSY for a parameter that cannot change
 * while running, else store and reply OK NAME VALUE. */
int cmd_exec_set(struct sim *s, const struct cmd_set *p, const struct cmd_out *out);

/* Write text / an error reply through out. An error reply is always one write of its whole
 * line, starting with "ERR", so a sink can pick errors out by their first three bytes. */
void cmd_puts(const struct cmd_out *out, const char *text);
int cmd_error(const struct cmd_out *out, int code, const char *reason);

#endif
