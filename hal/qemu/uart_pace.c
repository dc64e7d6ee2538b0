/* The QEMU platform's transmitter at the configured baud rate. QEMU 7.2's USART takes every
 * DR write at once and raises no TXE interrupt, so left alone the link would be infinitely
 * fast and a test could never meet the board's back-pressure. Here a byte leaves the TX ring
 * only once the previous byte's frame (10 bits: start, 8 data, stop, at pclk / BRR baud) has
 * passed on TIM2, which QEMU counts in emulated ns (exact under -icount, host time without).
 * The ring is drained by polling: at each write, while a writer waits for room
 * (hal_uart_tx_free), in hal_uart_flush and in every SysTick interrupt (step or 100 Hz idle
 * tick). Bytes leave back to back on the frame grid while the ring holds any, so the
 * throughput is the line's whatever the polling interval; the ring frees later than on the
 * board by at most one polling interval (a step period during runs). */
#include <stdbool.h>
#include <stdint.h>

#include "hal/stm32f4/regs.h"
#include "hal/stm32f4/stm32f4.h"

#define QEMU_NS_PER_S 1000000000u
/* Bytes due longer ago than this leave at the line rate from now (polls are at most 20 ms
 * apart: the idle tick, which WFI under -icount merges in pairs). */
#define QEMU_LAG_MAX_NS 50000000u

static uint32_t frame_ns;        /* whole ns of one frame */
static uint32_t frame_rem;       /* and its fraction, in 1/pclk ns */
static uint32_t frame_den;       /* pclk */
static uint32_t acc;             /* fractions carried, < frame_den */
static uint32_t t_free;          /* TIM2 ns at which the line takes the next byte */

void stm32f4_uart_tx_rate(uint32_t brr, uint32_t pclk)
{
    uint64_t num = 10u * (uint64_t)brr * QEMU_NS_PER_S;   /* a frame is 10 x brr / pclk s */
    frame_ns = (uint32_t)(num / pclk);
    frame_rem = (uint32_t)(num % pclk);
    frame_den = pclk;
    acc = 0u;
    t_free = TIM2->CNT;
}

/* The line is busy while t_free lies ahead of now, at most one frame (TIM2 wraps every
 * 4.3 s: "ahead" is only ever that close). */
static bool busy(uint32_t now) { return t_free - now - 1u < frame_ns + 1u; }

/* A write into an empty ring: a line idle since t_free starts the first byte now. */
void stm32f4_uart_tx_wake(void)
{
    uint32_t now = TIM2->CNT;
    if (!busy(now)) {
        t_free = now;
        acc = 0u;
    }
}

bool stm32f4_uart_tx_slot(void)
{
    uint32_t now = TIM2->CNT;
    if (busy(now)) {
        return false;                    /* the previous byte is still on the line */
    }
    if (now - t_free > QEMU_LAG_MAX_NS) {
        t_free = now;                    /* not polled for long (interrupts masked): no burst */
        acc = 0u;
    }
    t_free += frame_ns;
    acc += frame_rem;
    if (acc >= frame_den) {
        acc -= frame_den;
        t_free++;
    }
    return true;
}

/* Writes, waits for room and the tick all poll (uart.c, wdg.c). */
void stm32f4_uart_tx_start(void) { stm32f4_uart_tx_poll(); }
