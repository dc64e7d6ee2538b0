/* Line assembly for the serial link (Betaflight cliProcess style): bytes in, complete lines
 * out. CR, LF or CRLF end a line; backspace/DEL remove the last character (never past the
 * start); tabs count as spaces; printable ASCII only. A line longer than CMD_LINE_MAX or with
 * any other byte is discarded whole at its end of line and reported, so a command is never
 * executed from a truncated or corrupted line. Fixed buffer, O(1) per byte. */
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

struct shell {
    char line[CMD_LINE_MAX + 1];
    size_t len;
    uint8_t too_long, bad_byte, after_cr;
};

void shell_init(struct shell *sh);
enum shell_event shell_feed(struct shell *sh, uint8_t byte);

/* Feed bytes; every complete line is handed to exec(ctx, line, out) (cmd_exec, or
 * scenario_line for the language with `at` and comments), discarded lines get their ERR
 * reply on out. Returns the number of lines handled. */
int shell_input_to(struct shell *sh, const uint8_t *bytes, size_t n,
                   int (*exec)(void *ctx, const char *line, const struct cmd_out *out),
                   void *ctx, const struct cmd_out *out);
/* shell_input_to with cmd_exec on s. */
int shell_input(struct shell *sh, struct sim *s, const uint8_t *bytes, size_t n,
                const struct cmd_out *out);

#endif
