/* Line assembly for the serial link (Betaflight cliProcess style): bytes in, complete lines
 * out. CR, LF or CRLF end a line; backspace/DEL remove the last character (never past the
 * start); tabs count as spaces; printable ASCII only. A line longer than CMD_LINE_MAX or with
 * any other byte is discarded whole at its end of line and reported, so a command is never
 * executed from a truncated or corrupted line. Where the link lost bytes (a receive buffer
 * overflow, a UART overrun, framing or noise error: shell_lost()), the line they fell in is
 * refused at once with one ERR and discarded up to its end, so no line spliced from two is
 * ever executed. Fixed buffer, O(1) per byte. */
#ifndef WSP_FIRMWARE_SHELL_H
#define WSP_FIRMWARE_SHELL_H

#include <stddef.h>
#include <stdint.h>

#include "firmware/link/cmd.h"

enum shell_event {
    SHELL_NONE = 0,   /* byte taken, no line yet */
    SHELL_LINE,       /* a complete, non-empty line is in sh->line */
    SHELL_TOO_LONG,   /* a line ended that was longer than CMD_LINE_MAX: discarded */
    SHELL_BAD_BYTE,   /* a line ended that held a non-printable byte: discarded */
};

/* What runs a complete line: cmd_exec's signature after the platform's own context
 * (shell.exec_ctx). 0 or the error code replied. */
typedef int (*shell_exec_fn)(void *ctx, struct sim *s, const char *line,
                             const struct cmd_out *out);

struct shell {
    char line[CMD_LINE_MAX + 1];
    size_t len;
    uint8_t too_long, bad_byte, after_cr;
    uint8_t lost;          /* bytes were lost in this line: refused, discarded to its end */
    shell_exec_fn exec;    /* shell_exec_cmd unless the platform dispatches lines itself */
    void *exec_ctx;        /* passed to exec */
    uint32_t lines_lost;   /* lines refused by shell_lost() (saturating) */
};

/* Empty, executing lines with shell_exec_cmd. */
void shell_init(struct shell *sh);
/* The default executor: cmd_exec (ctx unused). */
int shell_exec_cmd(void *ctx, struct sim *s, const char *line, const struct cmd_out *out);
enum shell_event shell_feed(struct shell *sh, uint8_t byte);

/* Feed bytes; every complete line is executed with sh->exec and its reply written to out;
 * discarded lines get their ERR reply. Returns the number of lines handled. */
int shell_input(struct shell *sh, struct sim *s, const uint8_t *bytes, size_t n,
                const struct cmd_out *out);

/* Bytes were lost between the bytes fed so far and the next ones: the line they fell in is
 * refused now with one ERR 06 (once per line, however many losses it has), and what follows
 * up to the next line end is discarded without a reply. The host resends what has no reply. */
void shell_lost(struct shell *sh, const struct cmd_out *out);

#endif
