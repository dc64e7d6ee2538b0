#include "firmware/link/shell.h"

int shell_exec_cmd(void *ctx, struct sim *s, const char *line, const struct cmd_out *out)
{
    (void)ctx;
    return cmd_exec(s, line, out);
}

void shell_init(struct shell *sh)
{
    sh->len = 0;
    sh->too_long = 0;
    sh->bad_byte = 0;
    sh->after_cr = 0;
    sh->lost = 0;
    sh->exec = shell_exec_cmd;
    sh->exec_ctx = NULL;
    sh->lines_lost = 0;
    sh->line[0] = '\0';
}

static enum shell_event end_line(struct shell *sh)
{
    enum shell_event ev = SHELL_NONE;
    if (sh->too_long) {
        ev = SHELL_TOO_LONG;
    } else if (sh->bad_byte) {
        ev = SHELL_BAD_BYTE;
    } else if (sh->len > 0) {
        ev = SHELL_LINE;
    }
    sh->line[sh->len] = '\0';
    if (ev != SHELL_LINE) {
        sh->line[0] = '\0';
    }
    sh->len = 0;
    sh->too_long = 0;
    sh->bad_byte = 0;
    return ev;
}

enum shell_event shell_feed(struct shell *sh, uint8_t byte)
{
    int after_cr = sh->after_cr;
    sh->after_cr = byte == '\r';
    if (byte == '\n' && after_cr) {
        return SHELL_NONE; /* the LF of a CRLF */
    }
    if (byte == '\r' || byte == '\n') {
        if (sh->lost) {
            sh->lost = 0;                 /* already refused by shell_lost() */
            sh->too_long = 0;
            sh->bad_byte = 0;
            sh->len = 0;
            sh->line[0] = '\0';
            return SHELL_NONE;
        }
        return end_line(sh);
    }
    if (sh->lost) {
        return SHELL_NONE;
    }
    if (byte == 0x08 || byte == 0x7f) {
        if (sh->len > 0 && !sh->too_long) sh->len--;
        return SHELL_NONE;
    }
    if (byte == '\t') {
        byte = ' ';
    }
    if (byte < 0x20 || byte > 0x7e) {
        sh->bad_byte = 1;
        return SHELL_NONE;
    }
    if (sh->len >= CMD_LINE_MAX) {
        sh->too_long = 1;
        return SHELL_NONE;
    }
    sh->line[sh->len++] = (char)byte;
    return SHELL_NONE;
}

int shell_input(struct shell *sh, struct sim *s, const uint8_t *bytes, size_t n,
                const struct cmd_out *out)
{
    int lines = 0;
    for (size_t i = 0; i < n; i++) {
        switch (shell_feed(sh, bytes[i])) {
        case SHELL_LINE:
            sh->exec(sh->exec_ctx, s, sh->line, out);
            lines++;
            break;
        case SHELL_TOO_LONG:
            cmd_error(out, ERR_SYNTAX, "line too long");
            lines++;
            break;
        case SHELL_BAD_BYTE:
            cmd_error(out, ERR_SYNTAX, "non-printable character");
            lines++;
            break;
        case SHELL_NONE:
            break;
        }
    }
    return lines;
}

void shell_lost(struct shell *sh, const struct cmd_out *out)
{
    /* A byte after the loss is never the LF of a CR before it: the CRLF state starts over. */
    sh->after_cr = 0;
    if (sh->lost) {
        return;
    }
    sh->lost = 1;
    if (sh->lines_lost < UINT32_MAX) {
        sh->lines_lost++;
    }
    cmd_error(out, ERR_SYNTAX, "bytes lost in reception (receive overflow or line error):"
                               " line refused; resend what has no reply");
}
