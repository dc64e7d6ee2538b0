/* Host UART: two file descriptors. Writes are synchronous and complete (batch output must be
 * deterministic, so nothing is dropped unless the descriptor fails); reads poll. */
#include <errno.h>
#include <poll.h>
#include <unistd.h>

#include "hal/hal_status.h"
#include "hal/hal_uart.h"
#include "hal/host/hal_host.h"

static int rx_fd = 0;
static int tx_fd = 1;
static bool rx_eof;
static hal_uart_stats_t uart_stats;

void hal_host_uart_fds(int rx, int tx)
{
    rx_fd = rx;
    tx_fd = tx;
    rx_eof = rx < 0;
}

bool hal_host_uart_rx_eof(void) { return rx_eof; }

int hal_uart_init(uint32_t baud)
{
    uart_stats = (hal_uart_stats_t){ 0u, 0u, 0u, 0u };
    return baud == 0u ? HAL_ERR_PARAM : HAL_OK;
}

size_t hal_uart_write(const void *data, size_t n)
{
    const char *p = (const char *)data;
    size_t done = 0u;
    while (done < n) {
        ssize_t w = write(tx_fd, p + done, n - done);
        if (w < 0 && errno == EINTR) {
            continue;
        }
        if (w <= 0) {
            uart_stats.tx_dropped += (uint32_t)(n - done);
            break;
        }
        done += (size_t)w;
    }
    return done == n ? n : 0u;
}

size_t hal_uart_read(void *buf, size_t n)
{
    if (rx_eof || n == 0u) {
        return 0u;
    }
    struct pollfd pfd = { .fd = rx_fd, .events = POLLIN, .revents = 0 };
    if (poll(&pfd, 1, 0) <= 0 || !(pfd.revents & (POLLIN | POLLHUP))) {
        return 0u;
    }
    ssize_t r = read(rx_fd, buf, n);
    if (r == 0) {
        rx_eof = true;
        return 0u;
    }
    return r > 0 ? (size_t)r : 0u;
}

int hal_uart_set_baud(uint32_t baud) { return baud ? HAL_OK : HAL_ERR_PARAM; }
uint32_t hal_uart_baud_error_ppm(uint32_t baud) { return baud ? 0u : UINT32_MAX; }

/* A descriptor loses nothing. */
bool hal_uart_rx_gap(void) { return false; }

size_t hal_uart_tx_free(void) { return HAL_UART_TX_RING; }
int hal_uart_flush(uint32_t timeout_ms)
{
    (void)timeout_ms;
    return HAL_OK;
}
void hal_uart_stats(hal_uart_stats_t *out) { *out = uart_stats; }
