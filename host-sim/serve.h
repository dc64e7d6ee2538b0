/* host-sim --serve: the command language and telemetry in real time over one connection.
 *
 *   stdio                 commands on stdin, replies and telemetry on stdout; ends at EOF
 *   pty                   a new pseudo-terminal (raw mode); its name goes to stderr as
 *                         `serving on /dev/pts/N`; clients (picocom, tools/wsp_client.py)
 *                         open that name; serving goes on across clients until killed
 *   tcp:127.0.0.1:PORT    a TCP listener on a loopback address only (PORT 0: any free port,
 *                         printed as `serving on tcp:127.0.0.1:N`); one client at a time, a
 *                         second one gets `ERR 07 busy` and is closed; a new client is
 *                         accepted after the current one disconnects
 *
 * The model steps at sim.dt paced by CLOCK_MONOTONIC (times `speed`: 10 = ten times faster
 * than real time), in batches of at most about a millisecond of wall time; a step executed
 * more than SERVE_SLACK_S after its due time counts in sim->overruns (TLM_OVERRUN), and a
 * backlog over SERVE_CATCHUP_S is not caught up at full speed but re-anchored (after counting
 * it), so simulated time stays within that of the clock. No I/O call blocks the model loop:
 * replies and telemetry go through an output queue written with non-blocking writes; a
 * telemetry line that would not fit in the queue's telemetry share is dropped and counted in
 * sim->tx_drops (TLM_TX_DROP). Both counters restart at each `run` and `reset`. Replies may
 * fill the whole queue; a reply line that does not fit is dropped whole and counted in
 * sim->reply_drops (TLM_REPLY_DROP), from zero for each client. Without a connected client
 * telemetry is discarded (and not counted as a drop; sequence numbers go on). */
#ifndef WSP_HOSTSIM_SERVE_H
#define WSP_HOSTSIM_SERVE_H

#include "firmware/link/scenario.h"
#include "firmware/emu/sim.h"

#define SERVE_SLACK_S 0.005   /* wall-clock lateness a step may have before it is an overrun */
#define SERVE_CATCHUP_S 0.100 /* backlog (wall time) above which the schedule is re-anchored */

/* host-sim's error lines (struct cmd_errors' emit): to stderr as "host-sim: " and the line
 * (host-sim/main.c; the batch run's and --serve's). */
void hostsim_stderr(void *ctx, const char *text, size_t len);

struct serve_opts {
    const char *spec;     /* stdio | pty | tcp:ADDR:PORT */
    double speed;         /* simulated seconds per wall second, > 0 (1 = real time) */
    const char *vcd_path; /* NULL, or a VCD of the pins: rewritten at each run, complete
                             (flushed, closed, ended at the run's end time) when it ends */
    uint64_t vcd_timescale_ps;
    const char *nvm_path; /* NULL, or the file behind save / load (hal/host/hal_host.h) */
};

/* Parse a --serve argument; 0 if valid (a tcp address must be loopback), else -1 with a
 * message on stderr. */
int serve_check_spec(const char *spec);

/* Serve until killed (SIGINT/SIGTERM) or, in stdio mode, EOF on stdin. The sim holds the
 * configuration (scenario immediate lines and --set flags applied); `sc`'s timed events run
 * during every run, from its start. Returns the process exit status (0, or 1 when the
 * connection could not be set up). */
int serve_run(struct sim *s, struct scenario *sc, const struct serve_opts *o);

#endif
