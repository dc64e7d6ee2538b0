#include "firmware/link/lineout.h"

#include <string.h>

void lineout_init(struct lineout *lo, bool (*send)(void *, const char *, size_t), void *ctx,
                  uint32_t *drops)
{
    lo->len = 0u;
    lo->line_start = 0u;
    lo->over = false;
    lo->hold = false;
    lo->send = send;
    lo->ctx = ctx;
    lo->drops = drops;
}

static void count_drop(struct lineout *lo)
{
    if (*lo->drops < UINT32_MAX) {
        *lo->drops = *lo->drops + 1u;
    }
}

/* Every complete line held goes to the sink; a partial one moves to the front. */
static void flush_lines(struct lineout *lo)
{
    size_t start = 0u;
    for (size_t i = 0; i < lo->line_start; i++) {
        if (lo->buf[i] == '\n') {
            if (!lo->send(lo->ctx, lo->buf + start, i + 1u - start)) {
                count_drop(lo);
            }
            start = i + 1u;
        }
    }
    memmove(lo->buf, lo->buf + start, lo->len - start);
    lo->len -= start;
    lo->line_start -= start;
}

void lineout_write(struct lineout *lo, const char *text, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        if (lo->len == LINEOUT_CAP && !lo->over) {
            if (!lo->hold && lo->line_start > 0u) {
                flush_lines(lo);        /* room for the line being collected */
            }
            if (lo->len == LINEOUT_CAP) {
                lo->len = lo->line_start; /* it does not fit: dropped at its end */
                lo->over = true;
            }
        }
        if (!lo->over) {
            lo->buf[lo->len++] = text[i];
        }
        if (text[i] == '\n') {
            if (lo->over) {
                count_drop(lo);
                lo->over = false;
            }
            lo->line_start = lo->len;
            if (!lo->hold) {
                flush_lines(lo);
            }
        }
    }
}

void lineout_hold(struct lineout *lo) { lo->hold = true; }

void lineout_release(struct lineout *lo)
{
    lo->hold = false;
    flush_lines(lo);
}

void lineout_discard(struct lineout *lo)
{
    lo->len = 0u;
    lo->line_start = 0u;
    lo->over = false;
}
