/* The emulator application's parts, and what they share (firmware/app/: main.c boot, command
 * dispatch and main loop; step.c the step interrupt and the telemetry snapshot handover;
 * out.c the UART output and line builders; run.c run control; cpu.c the
 * `cpu` figures; selftest.c the board self-tests).
 *
 * Two contexts share struct sim:
 *   step interrupt (app_step_irq, lowest priority, sim.dt period): drive-line events in,
 *     one model step, its pulse edges out, the virtual ASCU (QEMU), cycle statistics, and
 *     when telemetry is due a snapshot of struct sim for the main loop. It never waits:
 *     every HAL call it makes is bounded.
 *   main loop: UART bytes -> command lines -> cmd_exec, replies, telemetry lines formatted
 *     from the snapshot, run start and stop, watchdog, idle.
 */
#ifndef FIRMWARE_APP_APP_H
#define FIRMWARE_APP_APP_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "firmware/link/cmd.h"
#include "firmware/emu/config.h"
#include "firmware/emu/pins.h"
#include "firmware/link/lineout.h"
#include "firmware/app/loopcheck.h"
#include "firmware/link/scenario.h"
#include "firmware/link/shell.h"
#include "firmware/emu/sim.h"
#include "firmware/link/telemetry.h"
#include "firmware/signal/tooth.h"
#include "hal/hal_bench.h"
#include "hal/hal_board.h"
#include "hal/hal_capture.h"
#include "hal/hal_crit.h"
#include "hal/hal_fault.h"
#include "hal/hal_pulse.h"
#include "hal/hal_status.h"
#include "hal/hal_time.h"
#include "hal/hal_uart.h"
#include "hal/hal_wdg.h"

/* The main loop kicks at least every few ms (its waits for UART space kick too, and a
 * flash erase feeds the watchdog itself): 500 ms leaves the LSI's 0.7x tolerance a wide
 * margin. */
#define APP_WDG_TIMEOUT_MS 500u
/* A reply line waits this long for UART space before it is dropped (cannot happen unless
 * the transmitter is stuck: 2 KB drain in 180 ms at 115200 baud). */
#define APP_TX_WAIT_MS 300u
#define APP_REPLY_CAP 1024u

extern struct sim sim;
extern struct shell shell;         /* the link's line assembly (main.c) */
extern struct scenario events;     /* `at T COMMAND`: run by the step, at every run */

/* ---- step statistics: written by the step, read by the main loop with interrupts masked -- */
struct step_stats {
    uint32_t steps;        /* steps measured (running steps of this run) */
    uint64_t sum;          /* hal_cycles() counts of the step work: drive-line events in,
                              timed events, model, edges out; the bench and telemetry excluded */
    uint32_t max;
    uint32_t max_step;     /* model step number of the longest one */
    uint64_t bench_sum;    /* counts of hal_bench_step(): the virtual ASCU under QEMU (on the
                              board the unit under test is outside the chip: nothing runs) */
    uint32_t bench_max;
    uint32_t tlm_lines;    /* telemetry lines formatted */
    uint64_t tlm_sum;      /* counts spent formatting and queueing them */
    uint32_t tlm_max;
    struct pins_counts pins;  /* pulse edges refused, drive-line events in, refused, deferred */
};

extern struct step_stats stats;
extern uint32_t tlm_seq;
extern uint32_t step_rate_hz;
extern bool overrun_streak;      /* the last steps overran back to back ... */
extern uint64_t streak_t0;       /* ... since this hal_uptime_us() */
extern volatile bool guard_stopped;
extern bool stepping;             /* main loop: the step interrupt is started */
extern uint32_t open_want; /* open-circuit state computed by the last step, bit per output */
extern uint32_t open_now;  /* as applied to the pins */
extern volatile bool snap_full;        /* set by the step, cleared by the main loop */
extern uint32_t drops_step;            /* lines not handed over: snapshot still busy */
extern volatile uint32_t drops_link;   /* lines the UART refused (main loop) */
/* The run's last line found the snapshot busy: the main loop takes it once the run ended. */
extern volatile bool final_due;
/* The capture and UART counters at `run` (the pulse counters restart with hal_pulse_reset). */
extern hal_capture_stats_t cap_base;
extern hal_uart_stats_t uart_base;

static inline bool run_active(void) { return *(volatile int *)&sim.running != 0; }

/* ---- step.c: the step and the telemetry snapshot handover ---------------------------------- */
/* The pulse output of tooth-engine output o (2k = axle k channel A, 2k+1 = channel B). */
/* Every pulse output's statistics in one: counts summed, arm_ticks_max the largest. */
hal_pulse_stats_t pulse_totals(void);
/* The drivers' loss counters since the capture and UART counters were c0 and u0 (the pulse
 * counters restart with hal_pulse_reset). */
struct sim_losses losses_since(const hal_capture_stats_t *c0, const hal_uart_stats_t *u0);
/* This run's losses into s->losses (for status, cpu, TLM_IO_LOSS). */
void losses_update(struct sim *s);
/* A telemetry line due: the snapshot of s handed to the main loop (or the drop counted). */
void telemetry(struct sim *s);
/* The telemetry line of the step's snapshot, if one is waiting; then the run's last line if
 * the step found the snapshot busy. */
void send_telemetry(void);
/* `selftest stall N`: the next step busy-waits N step periods (selftest.c sets it). */
#define APP_STALL_MAX 100u
extern volatile uint32_t stall_periods;
/* `selftest loop` in the step (selftest.c sets it up). */
extern struct loopcheck loop;
extern volatile bool loop_active;
extern uint64_t loop_steps;
extern uint32_t loop_refused;
extern uint32_t loop_step_max;    /* hal_cycles() of the longest loop step, the bench excluded */

/* ---- out.c: UART output, replies, line builders -------------------------------------------- */
/* One whole line to the UART, waiting (main loop, outside any critical section) for room.
 * Returns false if the UART refused it (all or nothing; the HAL counts the bytes). */
bool uart_put(const char *p, size_t n);
/* An information line from the step ('#', ending in '\n'): queued for the main loop, which
 * sends it with send_info(); counted in info_drops if the queue is full. */
#define APP_INFO_MAX (CMD_LINE_MAX + 16u)
void info_put(const char *p, size_t n);
void send_info(void);
extern uint32_t info_drops;
/* The serial link's rate in use (main.c: link.baud once its reply went out, or 115200 when
 * the boot window kept it). */
uint32_t app_link_baud(void);
extern bool tlm_after_reply;   /* `run`: its OK goes out before the t = 0 telemetry line */
/* A reply line (lineout.h's sink); a telemetry line already due goes first, so lines keep
 * their order. False if the UART did not take it whole: lineout counts it as dropped. */
bool uart_line(void *ctx, const char *p, size_t n);
/* Replies: whole lines only, held back while a command runs masked (sim.reply_drops counts
 * the lines that could not go out). */
extern struct lineout reply;
extern const struct cmd_out uart_out;
void reply_hold(void);
void reply_release(void);

/* A line builder for the application's own lines (no printf in the image). */
struct line {
    char buf[LINEOUT_CAP]; /* one reply line: lineout drops a longer one whole */
    size_t n;
};

void put_str(struct line *l, const char *s);
void put_u64(struct line *l, uint64_t v);
void put_kv(struct line *l, const char *key, uint64_t v);
/* v / div with two decimals, rounded. */
void put_ratio(struct line *l, const char *key, uint64_t v, uint64_t div);
void put_hex(struct line *l, const char *key, uint32_t v);
void line_send(struct line *l);
void say(const char *text);

/* ---- the commands of the platform (main.c dispatches them) -------------------------------- */
void cmd_cpu(void);                 /* cpu.c */
void stop_stepping(void);           /* run.c */
/* Outside runs: each output as its fault says (open, stuck high or low), else at the level it
 * held when the last run stopped (run.c). */
void idle_pins(void);
void cmd_pins(bool recent);         /* run.c: `pins`, `pins recent` */
void cmd_run(const char *line);     /* run.c */
void cmd_selftest(const char *line); /* selftest.c */

#endif
