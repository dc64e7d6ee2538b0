/* Serial link for the command language (USART2, 8N1, default 115200 baud).
 *
 * TX: hal_uart_write() copies into a TX ring and returns at once; the TXE interrupt drains it.
 * A write that does not fit entirely is dropped entirely (a telemetry line is never cut), and
 * its bytes are counted. Safe from any context (main loop and step interrupt).
 * RX: the RXNE interrupt fills an RX ring; bytes arriving with the ring full are dropped and
 * counted, as are hardware overruns and bytes received with a framing or noise error (not
 * delivered). Where bytes were lost the stream has a gap: hal_uart_read() stops before it and
 * hal_uart_rx_gap() reports it once, so the reader knows the line it falls in is damaged.
 * QEMU: the USART model has no TXE interrupt and takes every write at once; the platform
 * paces the ring's bytes out at the configured baud rate (hal/qemu/uart_pace.c), so the link
 * carries what the board's does.
 * Host: writes go synchronously to a file descriptor and are never dropped (batch output must
 * be deterministic); reads poll a descriptor (hal/host/hal_host.h). */
#ifndef WSP_HAL_UART_H
#define WSP_HAL_UART_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#define HAL_UART_BAUD_DEFAULT 115200u
#define HAL_UART_TX_RING 2048u   /* bytes; > 150 ms of output at 115200 baud */
#define HAL_UART_RX_RING 512u

typedef struct {
    uint32_t tx_dropped;     /* bytes refused by hal_uart_write() */
    uint32_t rx_dropped;     /* bytes lost: RX ring full */
    uint32_t rx_overrun;     /* hardware overruns (ORE: the interrupt came too late) */
    uint32_t rx_errors;      /* framing / noise / parity errors (the byte is not delivered) */
} hal_uart_stats_t;

/* (Re)configure the UART at baud (8N1); hal_init() already did it at 115200. Clears rings. */
int hal_uart_init(uint32_t baud);

/* Change the rate (8N1), keeping the rings and the counters. A byte on the line is cut:
 * hal_uart_flush() first. HAL_ERR_PARAM (nothing changed) if the divider cannot reach it. */
int hal_uart_set_baud(uint32_t baud);

/* How far the UART's divider at the board's bus clock misses baud, in ppm (either side), or
 * UINT32_MAX if the divider cannot reach it at all (host: 0). */
uint32_t hal_uart_baud_error_ppm(uint32_t baud);

/* Queue n bytes; returns n, or 0 (nothing queued, n counted as dropped) if they do not fit. */
size_t hal_uart_write(const void *data, size_t n);

/* Copy up to n received bytes into buf; returns how many (0 if none). Never blocks. Stops
 * before a gap (bytes lost there): see hal_uart_rx_gap(). */
size_t hal_uart_read(void *buf, size_t n);

/* True, once, if bytes were lost right after the last byte hal_uart_read() returned (ring
 * full, receiver overrun, a damaged byte); the next read continues after the gap. */
bool hal_uart_rx_gap(void);

/* Free space in the TX ring, in bytes. */
size_t hal_uart_tx_free(void);

/* Wait until the TX ring is empty, at most timeout_ms (for use outside the step, e.g. before a
 * reset). Returns HAL_OK or HAL_ERR_TIMEOUT. */
int hal_uart_flush(uint32_t timeout_ms);

void hal_uart_stats(hal_uart_stats_t *out);

#endif
