/* UART output: replies, the application's own lines, the reply sink.
 *
 * The UART carries complete lines only: replies are written a line at a time and telemetry
 * a line at a time, each with one all-or-nothing hal_uart_write(), so they never interleave
 * inside a line. Lines starting with '#' are information (boot report, run stopped by the
 * overrun guard, a timed event refused); a client can ignore them.
 */
#include <string.h>

#include "firmware/app/app.h"

/* ---- output ------------------------------------------------------------------------------- */

/* One whole line to the UART, waiting (main loop, outside any critical section) for room.
 * Returns false if the UART refused it (all or nothing; the HAL counts the bytes). The room
 * is checked and taken under the lock, so nothing the step writes can take it in between. */
bool uart_put(const char *p, size_t n)
{
    uint32_t t0 = hal_cycles();
    uint32_t limit = hal_cycles_hz() / 1000u * APP_TX_WAIT_MS;
    do {
        hal_crit_t c = hal_lock_enter();
        if (hal_uart_tx_free() >= n) {
            bool ok = hal_uart_write(p, n) == n;
            hal_lock_exit(c);
            return ok;
        }
        hal_lock_exit(c);
        /* Sleep until an interrupt (the board's TXE, the step, the idle tick: each may have
         * made room), checked with every interrupt masked so none is missed in between; the
         * receive interrupt meanwhile keeps taking bytes. */
        c = hal_crit_enter();
        if (hal_uart_tx_free() < n) {
            hal_idle();
        }
        hal_crit_exit(c);
        hal_wdg_kick();
    } while (hal_cycles() - t0 < limit);
    return hal_uart_write(p, n) == n;    /* the transmitter is stuck: refused and counted */
}

/* Information lines of the step (a timed event refused): the step cannot wait for the UART,
 * so they wait here and the main loop sends them (send_info(), before each reply and in
 * every pass of the loop; never before `OK run`). One that finds the queue full is counted
 * in info_drops. */
#define INFO_LINES 4u
static char info_text[INFO_LINES][APP_INFO_MAX];
static size_t info_len[INFO_LINES];
static volatile uint32_t info_head, info_tail;
uint32_t info_drops;

void info_put(const char *p, size_t n)
{
    if (info_head - info_tail >= INFO_LINES) {
        info_drops = info_drops + 1u;
        return;
    }
    uint32_t i = info_head % INFO_LINES;
    n = n < APP_INFO_MAX ? n : APP_INFO_MAX;
    memcpy(info_text[i], p, n);
    if (info_text[i][n - 1u] != '\n') {
        info_text[i][n - 1u] = '\n';   /* a line cut to the slot still ends as one */
    }
    info_len[i] = n;
    __asm__ volatile("" ::: "memory");  /* the slot before the index that publishes it */
    info_head = info_head + 1u;
}

void send_info(void)
{
    while (info_tail != info_head) {
        uint32_t i = info_tail % INFO_LINES;
        if (!uart_put(info_text[i], info_len[i])) {
            info_drops = info_drops + 1u;
        }
        __asm__ volatile("" ::: "memory");
        info_tail = info_tail + 1u;
    }
}

bool tlm_after_reply;   /* `run`: its OK goes out before the t = 0 telemetry line */

/* A reply line (lineout.h's sink); a telemetry line already due goes first, so lines keep
 * their order. False if the UART did not take it whole: lineout counts it as dropped. */
bool uart_line(void *ctx, const char *p, size_t n)
{
    (void)ctx;
    if (!tlm_after_reply) {
        send_telemetry();
    }
    return uart_put(p, n);
}

/* Replies: whole lines only, held back while a command runs masked (sim.reply_drops counts
 * the lines that could not go out). */
struct lineout reply;

static void reply_write(void *ctx, const char *text, size_t n)
{
    (void)ctx;
    lineout_write(&reply, text, n);
}

const struct cmd_out uart_out = {reply_write, NULL};

void reply_hold(void) { lineout_hold(&reply); }

void reply_release(void) { lineout_release(&reply); }

void put_str(struct line *l, const char *s)
{
    while (*s && l->n + 1u < sizeof l->buf) {
        l->buf[l->n++] = *s++;
    }
}

/* v in base (10 or 16) with at least `digits` digits, cut where the line is full. */
static void put_num(struct line *l, uint64_t v, unsigned base, unsigned digits)
{
    l->n = format_uint(l->buf, sizeof l->buf, l->n, v, base, digits);
    if (l->n + 1u > sizeof l->buf) {
        l->n = sizeof l->buf - 1u;        /* room for the '\n' of line_send */
    }
}

void put_u64(struct line *l, uint64_t v)
{
    put_num(l, v, 10u, 1u);
}

void put_kv(struct line *l, const char *key, uint64_t v)
{
    put_str(l, key);
    put_u64(l, v);
}

/* v / div with two decimals, rounded. */
void put_ratio(struct line *l, const char *key, uint64_t v, uint64_t div)
{
    uint64_t x100 = div ? (v * 100u + div / 2u) / div : 0u;
    put_kv(l, key, x100 / 100u);
    put_str(l, ".");
    put_num(l, x100 % 100u, 10u, 2u);
}

void put_hex(struct line *l, const char *key, uint32_t v)
{
    put_str(l, key);
    put_str(l, "0x");
    put_num(l, v, 16u, 8u);
}

void line_send(struct line *l)
{
    l->buf[l->n++] = '\n';
    reply_write(NULL, l->buf, l->n);
    l->n = 0u;
}

void say(const char *text)
{
    reply_write(NULL, text, strlen(text));
}
