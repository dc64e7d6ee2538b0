/* Scenario files: command-language lines run before the run starts, plus timed events
 * `at T COMMAND` (T in seconds of run time) run during it. `#` starts a comment line.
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
    char cmd[CMD_LINE_MAX + 1];
    int prepared;       /* cmd is a valid `set` or `fault`, resolved into `prep` when loaded */
    struct cmd_prepared prep;
};

struct scenario {
    struct scenario_event ev[SCENARIO_MAX_EVENTS];
    int count, next;
    int errors; /* lines rejected while loading or running */
    int lines;  /* lines given to scenario_line so far */
};

void scenario_init(struct scenario *sc);
/* One line of a scenario file: an immediate command is executed at once, an `at` line is
 * checked (cmd_check_timed: a line that would be refused at its time is refused now) and
 * queued. Returns 0 or the error code replied (the line is then ignored). */
int scenario_line(struct scenario *sc, struct sim *s, const char *line, const struct cmd_out *out);
/* Checks what depends on the configuration a run starts with (call once it is final): a
 * fault on a channel B output needs tooth.channel_b 1. 0, or the error code replied with
 * the event's line in *line. */
int scenario_check(const struct scenario *sc, const struct sim *s, int *line,
                   const struct cmd_out *out);
/* Run the events due at the sim's current step (call before each step): an event at T runs
 * before step T / sim.dt rounded to the nearest step. */
void scenario_dispatch(struct scenario *sc, struct sim *s, const struct cmd_out *out);

#endif
