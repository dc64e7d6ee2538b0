/* Reply lines out (firmware/link/lineout.h): whatever the pieces, the holds and a sink that
 * refuses lines, every line the sink gets is one line written, whole and in order, and
 * lines written = lines sent + lines counted as dropped. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "firmware/link/lineout.h"
#include "tests/check.h"

#define MAX_GOT 16     /* lines kept by the sink for the fixed cases */
#define RUN_LINES 150  /* lines per random run */
#define LINE_ROOM 320  /* random lines are at most 301 bytes */

static char got[MAX_GOT][LINEOUT_CAP + 1];
static int n_got;
static unsigned refuse_every; /* the sink refuses every k-th line offered (0: never) */
static unsigned offered;
/* random runs: the lines written, and how far the lines received have matched them */
static char written[RUN_LINES][LINE_ROOM];
static int n_written, matched, bad;
static int matching;

static bool sink(void *ctx, const char *line, size_t n)
{
    (void)ctx;
    offered++;
    if (refuse_every && offered % refuse_every == 0) return false;
    if (matching) {
        /* a received line must be one written after the last matched, whole */
        while (matched < n_written && !(strlen(written[matched]) == n &&
                                         memcmp(written[matched], line, n) == 0)) {
            matched++;
        }
        if (matched == n_written) bad++;
        else matched++;
    } else if (n_got < MAX_GOT && n <= LINEOUT_CAP) {
        memcpy(got[n_got], line, n);
        got[n_got][n] = '\0';
    }
    n_got++;
    return true;
}

static struct lineout lo;
static uint32_t drops;

static void reset(unsigned refuse)
{
    n_got = 0;
    offered = 0;
    refuse_every = refuse;
    drops = 0;
    lineout_init(&lo, sink, NULL, &drops);
}

static void put(const char *s) { lineout_write(&lo, s, strlen(s)); }

int main(void)
{
    /* pieces make one line; nothing goes out before its '\n' */
    reset(0);
    put("OK ");
    put("train.v0");
    CHECK(n_got == 0);
    put(" 100\nOK x");
    CHECK(n_got == 1 && strcmp(got[0], "OK train.v0 100\n") == 0);
    put("\n");
    CHECK(n_got == 2 && strcmp(got[1], "OK x\n") == 0 && drops == 0);

    /* a refused line is counted, the next one goes */
    reset(1);
    put("OK a\n");
    refuse_every = 0;
    put("OK b\n");
    CHECK(drops == 1 && n_got == 1 && strcmp(got[0], "OK b\n") == 0);

    /* held: lines wait, in order; release sends them */
    reset(0);
    lineout_hold(&lo);
    put("OK one\nOK two\n");
    CHECK(n_got == 0);
    lineout_release(&lo);
    CHECK(n_got == 2 && strcmp(got[0], "OK one\n") == 0 && strcmp(got[1], "OK two\n") == 0);

    /* held and full: the line that does not fit is dropped whole, the next held ones fit */
    reset(0);
    lineout_hold(&lo);
    char line[100];
    memset(line, 'x', 98);
    line[98] = '\n';
    line[99] = '\0';
    const int fit = (int)(LINEOUT_CAP / 99u); /* lines of 99 bytes a held reply takes */
    for (int i = 0; i <= fit; i++) put(line);  /* the last one does not fit */
    put("OK end\n");
    lineout_release(&lo);
    CHECK(drops == 1 && n_got == fit + 1 && strcmp(got[fit], "OK end\n") == 0);
    for (int i = 0; i < fit; i++) CHECK(strcmp(got[i], line) == 0);

    /* a line longer than the buffer: dropped whole, also when not held */
    reset(0);
    put("OK ");
    for (int i = 0; i <= (int)(LINEOUT_CAP / 98u); i++) lineout_write(&lo, line, 98);
    put("\nOK after\n");
    CHECK(drops == 1 && n_got == 1 && strcmp(got[0], "OK after\n") == 0);

    /* discard: a held reply withdrawn, nothing counted */
    reset(0);
    lineout_hold(&lo);
    put("OK run\n");
    lineout_discard(&lo);
    lineout_release(&lo);
    put("ERR 07 no\n");
    CHECK(n_got == 1 && strcmp(got[0], "ERR 07 no\n") == 0 && drops == 0);

    /* random: lines of 1..300 bytes written in random pieces, random holds, a sink refusing
     * every 7th: received lines are the written ones in order less the dropped ones, whole */
    srand(12345);
    matching = 1;
    long total_written = 0, total_dropped = 0;
    for (int run = 0; run < 100; run++) {
        reset(7);
        n_written = matched = bad = 0;
        for (int k = 0; k < RUN_LINES; k++) {
            int len = 1 + rand() % 300;
            char *w = written[n_written++];
            snprintf(w, 12, "%05d:", k);
            for (int i = 6; i < len; i++) w[i] = (char)('a' + rand() % 26);
            w[len] = '\0';
            size_t wl = strlen(w);
            w[wl] = '\n';
            w[wl + 1] = '\0';
            if (rand() % 10 == 0) lineout_hold(&lo);
            for (size_t at = 0; at <= wl;) {
                size_t piece = 1 + (size_t)rand() % 40;
                if (at + piece > wl + 1) piece = wl + 1 - at;
                lineout_write(&lo, w + at, piece);
                at += piece;
            }
            if (rand() % 3 == 0) lineout_release(&lo);
        }
        lineout_release(&lo);
        CHECK(bad == 0);
        CHECK((long)n_got + (long)drops == n_written);
        total_written += n_written;
        total_dropped += drops;
    }
    printf("random: %ld lines written in pieces, %ld dropped whole and counted, none cut\n",
           total_written, total_dropped);
    CHECK(total_dropped > 0);
    return check_report("test_lineout");
}
