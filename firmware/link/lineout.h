/* Reply lines out: the command language writes a reply in pieces (cmd_puts); these are
 * collected here and handed on one whole line at a time, so a line is sent whole or dropped
 * whole, never cut. The sink says whether it took a line; a line it refuses, or one longer
 * than the buffer, is dropped and counted in *drops. While held (a command running with the
 * step masked) complete lines wait in the buffer; a line that no longer fits is dropped and
 * counted. The same on the board, under QEMU and in host-sim --serve. */
#ifndef WSP_FIRMWARE_LINEOUT_H
#define WSP_FIRMWARE_LINEOUT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#define LINEOUT_CAP 1024u /* longest line (cpu: about 700), and what a held reply may hold */

struct lineout {
    char buf[LINEOUT_CAP];
    size_t len;        /* bytes held */
    size_t line_start; /* where the line being collected starts */
    bool over;         /* that line did not fit: dropped at its end */
    bool hold;
    /* the sink: true if it took the whole line (n bytes, ending in '\n') */
    bool (*send)(void *ctx, const char *line, size_t n);
    void *ctx;
    uint32_t *drops; /* lines dropped, counted here (saturating) */
};

void lineout_init(struct lineout *lo, bool (*send)(void *, const char *, size_t), void *ctx,
                  uint32_t *drops);
/* A piece of reply text (a cmd_out write). */
void lineout_write(struct lineout *lo, const char *text, size_t n);
/* Hold complete lines back / send what is held. */
void lineout_hold(struct lineout *lo);
void lineout_release(struct lineout *lo);
/* Forget everything held (a reply that must not go out after all), nothing counted. */
void lineout_discard(struct lineout *lo);

#endif
