/* Pulse outputs: the tooth-wheel signals (up to 8: one per axle, plus an optional 90-degree
 * second channel per axle).
 *
 * The application pushes edges: (output, model tick, new level), in non-decreasing tick order
 * per output. The HAL emits each edge at exactly
 *         model tick + hal_pulse_latency_ticks()        (in the hal_time.h time base)
 * where the latency is HAL_PULSE_LATENCY_STEPS step periods (2 x 8400 ticks = 200 us at
 * 10 kHz). Two steps because step k computes edges in [kP, (k+1)P) while running at about
 * (k+1)P, and each edge must be queued before it is due: the second period is the margin for
 * the step's own run time. Edges are therefore hardware-timed to one tick whatever the
 * interrupt jitter, as long as steps do not overrun.
 *
 * Board: channels of the 32-bit TIM2 and TIM5 (which output on which channel: the pinout),
 * output compare set-active / set-inactive on match, the level of each edge taken from its
 * queue entry, so a compare that is missed can never invert the train; each output has a ring
 * of pending (compare, level) entries and its CC interrupt arms the next one. An edge found
 * already due when it is armed (a late step, or two edges on one output closer than about
 * 1 us) goes out HAL_PULSE_LATE_MARGIN ticks later and is counted as late: never lost. An edge
 * whose compare the counter passed before the write landed is forced by software at once
 * (late and forced). A push with the level the output already has (or is already scheduled
 * to have) changes nothing and is counted as redundant.
 * QEMU and host: there are no usable timers; the edges go to the virtual pin bus (hal_vpin.h)
 * stamped with the same emission time, so the application code is identical.
 *
 * Fault state: on any fault exception every pulse output is cut off before the fault record
 * is written (board: its connect line low, which opens the series switch on the interface,
 * and the pin high-Z with its pull-down): to the WSP unit this is an open-circuit sensor,
 * which it must detect; nothing is driven while the MCU resets, and from reset until
 * hal_init() the connect lines float, which the interface's pull-downs read as open. */
#ifndef WSP_HAL_PULSE_H
#define WSP_HAL_PULSE_H

#include <stdbool.h>
#include <stdint.h>

#define HAL_PULSE_MAX 8u
/* Which output carries which sensor signal, on every platform: outputs 0-3 are channel A of
 * axles 1-4 (all on TIM2 on the board), outputs 4-7 channel B (TIM5). So the four A channels
 * exist on every pinout, and the LQFP64 pinout (6 outputs) loses only B of axles 3 and 4. */
#define HAL_PULSE_CHANNEL_A(axle) (axle)          /* axle 0..3 */
#define HAL_PULSE_CHANNEL_B(axle) (4u + (axle))
/* The output of sensor signal 2 x axle + channel (0: A, 1: B), the numbering of the tooth
 * engine's outputs (firmware/signal/tooth.h): channel B is channel A plus a fixed offset, so
 * no branch. */
#define HAL_PULSE_OF_SIGNAL(s)                                                                   \
    (HAL_PULSE_CHANNEL_A((s) / 2u) + ((s) % 2u) * (HAL_PULSE_CHANNEL_B(0u) - HAL_PULSE_CHANNEL_A(0u)))
_Static_assert(HAL_PULSE_CHANNEL_B(3u) - HAL_PULSE_CHANNEL_A(3u) ==
                       HAL_PULSE_CHANNEL_B(0u) - HAL_PULSE_CHANNEL_A(0u) &&
                   HAL_PULSE_CHANNEL_A(3u) - HAL_PULSE_CHANNEL_A(0u) == 3u,
               "HAL_PULSE_OF_SIGNAL: channel A is the axle, channel B a fixed offset from it");
#define HAL_PULSE_QUEUE 32u           /* pending edges per output (power of two) */
#define HAL_PULSE_LATENCY_STEPS 2u
/* Ticks: earliest a late edge can still be armed. The arming path of the board image (counter
 * read, compare computed, CCR written) is 8 instructions in hal_pulse_push and 7 in the CC
 * interrupt (arm-none-eabi-objdump of build/fw/wsp-plant.elf, from the ldr of TIMx_CNT to the
 * str of TIMx_CCRy): at most about 40 core cycles = 20 ticks even with flash wait states and
 * the APB1 read and write (4 core cycles per APB1 cycle), so 64 ticks (0.76 us) is 3x that.
 * hal/tests/test_pulse_qemu.c counts the path under QEMU -icount: 8 instructions from the
 * CNT read to the CNT read after the CCR write (and builds the driver with a shorter margin
 * to reach the forced path); hal_pulse_stats' arm_ticks_max measures it on the board. */
#ifndef HAL_PULSE_LATE_MARGIN
#define HAL_PULSE_LATE_MARGIN 64u
#endif

typedef struct {
    uint32_t pushed;      /* edges accepted (excluding redundant ones) */
    uint32_t dropped;     /* refused: queue full or bad output index */
    uint32_t late;        /* emitted after their due time (board only) */
    uint32_t redundant;   /* pushes that did not change the level */
    uint32_t forced;      /* of the late ones: compare written after the counter passed it, level
                             forced by software (board only) */
    uint32_t arm_ticks_max; /* longest counter read -> compare write -> counter read, ticks
                               (board only: the measured arming path, see HAL_PULSE_LATE_MARGIN) */
} hal_pulse_stats_t;

/* Outputs available with this platform and pinout (8; 6 with the LQFP64 pinout: 0-5). */
unsigned hal_pulse_count(void);

/* Schedule output out to take level at model tick + latency. tick must not be more than 2^30
 * ticks (12 s) ahead of model time now. Returns false if refused (queue full, bad index). */
bool hal_pulse_push(unsigned out, uint64_t tick, bool level);

/* One edge of a step for hal_pulse_push_edges(), laid out as the tooth engine's struct
 * tooth_edge (firmware/emu/pins.c asserts it), so a step's edges go out as the engine wrote
 * them. may_alias: the batch reads the engine's records through this type, which the
 * aliasing rules of C allow only for a type declared so. */
typedef struct __attribute__((may_alias)) {
    uint64_t tick;  /* model tick, as hal_pulse_push's */
    uint8_t signal; /* sensor signal: the edge goes to output HAL_PULSE_OF_SIGNAL(signal) */
    uint8_t level;  /* new level: bit 0 */
} hal_pulse_edge_t;

/* hal_pulse_push() of edges[0], edges[1], ... edges[n - 1] in turn, the latency read once:
 * the same queues, refusals (a signal of 8 or more, an output not on this pinout, a full
 * queue) and statistics, in the same order. Returns how many were refused. The board takes
 * up to HAL_PULSE_BATCH_CRIT edges per critical section. */
unsigned hal_pulse_push_edges(const hal_pulse_edge_t *edges, unsigned n);
#define HAL_PULSE_BATCH_CRIT 8u

/* Open-circuit fault: open = true cuts the output off (board: connect line low, pin high-Z
 * and pulled down), false drives it and connects it again. The edge schedule keeps running
 * while open, so the level is right when the pin is driven again. */
void hal_pulse_set_open(unsigned out, bool open);
bool hal_pulse_is_open(unsigned out);

/* Boot and self-tests: drop every pending edge, drive every output low, clear open states,
 * statistics and pin records. */
void hal_pulse_reset(void);

/* What an output's pin shows (README "Outputs outside a run"). level: the level emitted last
 * (board: the compare output's; kept while the pin is open); edges: level changes emitted
 * since hal_pulse_begin() (queued edges once their compare matched, hal_pulse_set_level
 * changes); last_tick: emission time of the last of them, in model ticks of the run (the
 * hal_time.h time base; 0 if none). The virtual pin bus counts a queued edge from its push,
 * stamped with its emission time, and a stop takes back those not due: after
 * hal_pulse_flush() both platforms give the same figures. */
typedef struct {
    uint8_t level;
    uint8_t open;
    uint32_t edges;
    uint64_t last_tick;
} hal_pulse_pin_t;

void hal_pulse_pin(unsigned out, hal_pulse_pin_t *pin);

/* The emission ticks of output out's last level changes in this run, oldest first, at most
 * max of them; returns how many. Each change flips the level, the newest one to
 * hal_pulse_pin's level. The virtual pin bus keeps the last 2 x HAL_PULSE_QUEUE (a scope's view
 * of a stop and a start); the board keeps none (0). */
unsigned hal_pulse_recent(unsigned out, uint64_t *ticks, unsigned max);

/* Stop: every edge not emitted by now (hal_ticks_now()) is dropped, so nothing more changes
 * on the pins; each output keeps the level it shows and its open state. Call with the step
 * stopped. */
void hal_pulse_flush(void);

/* The output takes `level` at once (a queued edge of it is dropped first): the stop state,
 * a stuck fault outside runs, the priming at run start. Counted as an edge if it changes. */
void hal_pulse_set_level(unsigned out, bool level);

/* Start of a run: pending edges dropped, statistics and pin records cleared; every output
 * keeps its level and open state (the run primes them with hal_pulse_set_level). */
void hal_pulse_begin(void);

/* HAL_PULSE_LATENCY_STEPS x hal_step_period_ticks(). */
uint32_t hal_pulse_latency_ticks(void);

/* Edges queued and not yet emitted on output out. */
unsigned hal_pulse_pending(unsigned out);

void hal_pulse_stats(unsigned out, hal_pulse_stats_t *stats);

#endif
