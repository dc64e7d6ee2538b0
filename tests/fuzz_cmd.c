/* libFuzzer target: arbitrary bytes through the serial line assembler into the language the
 * links take (shell_input -> scenario_line: commands, `#` comments, `at T COMMAND`, `at`,
 * `at clear`) of a fresh struct sim and scenario, with model steps in between (the due
 * timed events run before each, as on every platform) so the running-state paths (live
 * sets, ERR 05, faults and stream changes during a run, prepared events) are reached.
 * Asserted for every line, besides no crash / no sanitizer report:
 *   - a blank or comment line gets no reply; any other line exactly one reply line ending in
 *     '\n' (`params`, `help` and `at` several, ending with an OK line), which starts with
 *     "OK" or "ERR NN ";
 *   - a line answered ERR changes nothing: the whole struct sim (configuration, model state,
 *     faults, stream rate, run flags) is byte for byte what it was before the line, and so
 *     are the timed events queued; when the sim is not, config_serialize of both tells
 *     whether the configuration itself changed;
 *   - a timed event refused when due replies one ERR line through the ERR-only sink.
 *     (Byte equality implies equal config_serialize text, so the text is only formatted on
 *     a failure: formatting every parameter per line would halve the executions.)
 * Input layout: byte 0 = chunk length (1..64 bytes per shell_input call), byte 1 = model
 * steps after each chunk that ended a line, while a run is going (0..15; at most
 * MAX_STEPS per input, so the model does not dominate the time); the rest is the byte
 * stream.
 *   make fuzz [FUZZ_SECONDS=600]   (tests/integration.mk; seed corpus tests/fuzz_corpus/) */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "firmware/link/scenario.h"
#include "firmware/link/shell.h"
#include "hal/hal_nvm.h"

#define MAX_STEPS 256

static struct sim s, before;
static struct scenario sc;
static struct scenario_event ev_before[SCENARIO_MAX_EVENTS];
static int count_before, next_before;
static struct shell sh;
static char line_seen[CMD_LINE_MAX + 2];
static int line_given;
static char reply[16384];
static size_t reply_len;
static char cfg_before[8192], cfg_after[8192];

static void capture(void *ctx, const char *text, size_t len)
{
    (void)ctx;
    if (reply_len + len < sizeof reply) {
        memcpy(reply + reply_len, text, len);
        reply_len += len;
        reply[reply_len] = '\0';
    } else {
        reply_len = sizeof reply; /* marks overflow: checked below */
    }
}

static const struct cmd_out out = {capture, NULL};

/* The line the shell passes on, kept to tell a comment (no reply) from a command. */
static int fuzz_exec(void *ctx, struct sim *sim, const char *line, const struct cmd_out *o)
{
    (void)ctx;
    snprintf(line_seen, sizeof line_seen, "%s", line);
    line_given = 1;
    return scenario_line(&sc, sim, line, o);
}

/* Timed events' replies: only errors arrive, each one whole line. */
static unsigned event_errors;
static void event_error(void *ctx, const char *text, size_t len)
{
    (void)ctx;
    if (len < 5 || text[len - 1] != '\n' || memcmp(text, "at:", 3) != 0) {
        fprintf(stderr, "fuzz_cmd: timed event reply not one 'at:... ERR' line: %.*s\n",
                (int)len, text);
        abort();
    }
    event_errors++;
}
static struct cmd_errors event_sink = {event_error, NULL, "at", 0};
static const struct cmd_out event_out = {cmd_errors_write, &event_sink};

static void fail(const char *what)
{
    fprintf(stderr, "fuzz_cmd: %s\nreply: %.*s\n", what, (int)(reply_len < sizeof reply ? reply_len : 200),
            reply);
    abort();
}

/* The reply to one line: lines ending in '\n', the last one OK... or ERR NN ... */
static int check_reply(void)
{
    if (reply_len == 0 || reply_len >= sizeof reply) fail("no reply, or an endless one");
    if (reply[reply_len - 1] != '\n') fail("reply does not end with a newline");
    size_t last = reply_len - 1;
    while (last > 0 && reply[last - 1] != '\n') last--;
    const char *r = reply + last;
    if (strncmp(r, "OK", 2) == 0) return 0;
    if (strncmp(r, "ERR ", 4) == 0 && r[4] >= '0' && r[4] <= '9' && r[5] >= '0' && r[5] <= '9' &&
        r[6] == ' ') {
        if (last != 0) fail("ERR after other reply lines");
        return 1;
    }
    fail("last reply line is neither OK nor ERR NN");
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 2) return 0;
    size_t chunk = 1u + data[0] % 64u;
    unsigned steps = data[1] % 16u;
    data += 2;
    size -= 2;
    sim_init(&s);
    scenario_init(&sc);
    shell_init(&sh);
    sh.exec = fuzz_exec;
    (void)hal_nvm_erase(); /* `load` sees only what this input saved */
    unsigned steps_left = MAX_STEPS;
    for (size_t off = 0; off < size; off += chunk) {
        size_t n = size - off < chunk ? size - off : chunk;
        int ended = 0;
        /* Feed byte by byte, so each line's reply and effect are seen alone. A line can only
         * end at CR or LF: take the snapshot just before those. */
        for (size_t i = 0; i < n; i++) {
            uint8_t b = data[off + i];
            int may_end = b == '\r' || b == '\n';
            if (may_end) {
                memcpy(&before, &s, sizeof s);
                memcpy(ev_before, sc.ev, sizeof ev_before);
                count_before = sc.count;
                next_before = sc.next;
            }
            reply_len = 0;
            line_given = 0;
            int was_running = s.running;
            int lines = shell_input(&sh, &s, &b, 1, &out);
            if (lines == 0) {
                if (reply_len != 0) fail("reply without a line");
                continue;
            }
            if (lines != 1 || !may_end) fail("a line ended on a byte that is not CR or LF");
            ended = 1;
            if (line_given && cmd_is_comment(line_seen)) {
                if (reply_len != 0) fail("a blank or comment line got a reply");
                continue;
            }
            int refused = check_reply();
            if (refused && (sc.count != count_before || sc.next != next_before ||
                            memcmp(ev_before, sc.ev, sizeof ev_before) != 0)) {
                fail("ERR line changed the timed events");
            }
            if (!was_running && s.running) {
                scenario_run_start(&sc, &s); /* as every platform's run */
            }
            if (refused && memcmp(&before, &s, sizeof s) != 0) {
                size_t lb = config_serialize(&before.cfg, cfg_before, sizeof cfg_before);
                size_t la = config_serialize(&s.cfg, cfg_after, sizeof cfg_after);
                if (lb == 0 || la == 0) fail("config_serialize failed");
                if (la != lb || memcmp(cfg_before, cfg_after, la) != 0) {
                    fail("ERR line changed the configuration");
                }
                fail("ERR line changed the sim state (not the configuration)");
            }
        }
        for (unsigned k = 0; ended && k < steps && steps_left && s.running; k++, steps_left--) {
            scenario_dispatch(&sc, &s, &event_out);
            sim_step(&s);
        }
    }
    return 0;
}
