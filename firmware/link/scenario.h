/* Scenario files and the link's own lines: command-language lines, plus timed events
 * `at T COMMAND` (T in seconds of run time) run during every run from its start. `#` starts
 * a comment line. The same lines are taken from a file (host-sim), over the serial link (the
 * board, the QEMU image) and over host-sim --serve's link, through scenario_line().
 * Events are kept in time order (file order for equal times) in a fixed table. */
#ifndef WSP_FIRMWARE_SCENARIO_H
#define WSP_FIRMWARE_SCENARIO_H

#include "firmware/link/cmd.h"

#define SCENARIO_MAX_EVENTS 64
#define SCENARIO_T_MAX 1e6f /* s: latest time of a timed event */

struct scenario_event {
    float t;
    /* t as the step it runs before (sim_steps_of(t, step_dt)): worked out when loaded, again
     * only if the run's sim.dt differs; compared with the step count, exact in any run. */
    uint64_t step;
    float step_dt;
    int line;           /* its line in the scenario (counted by scenario_line) */
    char cmd[CMD_LINE_MAX + 1]; /* the COMMAND as given, for the listing */
    struct cmd_prepared prep;   /* ... parsed when loaded (cmd_prepare) */
};

struct scenario {
    struct scenario_event ev[SCENARIO_MAX_EVENTS];
    int count, next;
    int errors; /* lines rejected while loading, events refused while running */
    int lines;  /* lines given to scenario_line so far */
};

void scenario_init(struct scenario *sc);
/* One line of the command language as a scenario file or a link has it:
 *   blank or `# ...`   nothing (no reply)
 *   `at T COMMAND`     checked and parsed now (cmd_prepare: a line that would be refused at
 *                      its time is refused now) and queued; OK at T COMMAND
 *   `at`               lists the events (`at T COMMAND` lines), then OK at N
 *   `at clear`         forgets them; OK at clear
 *   anything else      cmd_exec
 * The `at` forms that change the queue are refused during a run (ERR 07: the step runs the
 * queue). Returns 0 or the error code replied (the line then changes nothing). */
int scenario_line(struct scenario *sc, struct sim *s, const char *line, const struct cmd_out *out);
/* Checks what depends on the configuration a run starts with (call once it is final): a
 * fault on a channel B output needs tooth.channel_b 1. 0, or the error code replied with
 * the event's line in *line. */
int scenario_check(const struct scenario *sc, const struct sim *s, int *line,
                   const struct cmd_out *out);
/* What every run starts from, on every platform (the board's and QEMU image's `run`,
 * host-sim's batch run, host-sim --serve), once sim_start succeeded: the timed events from
 * the first again, their error count and the run's counters (cmd_counters_reset) at zero.
 * The caller restarts its telemetry sequence at 0 with it. */
void scenario_run_start(struct scenario *sc, struct sim *s);
/* Run the events due at the sim's current step (call before each step): an event at T runs
 * before step T / sim.dt rounded to the nearest step. */
void scenario_dispatch(struct scenario *sc, struct sim *s, const struct cmd_out *out);

#endif
