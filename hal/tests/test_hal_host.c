/* Host HAL (hal/host): UART over a pipe (bytes through in order, EOF seen), NVM in a file
 * (round trip, survives "reboot" = reopening, corrupt file detected, erase) and in memory,
 * the caller-driven step (app_step_irq called once per hal_host_step, model time = steps x
 * period). Native only. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "hal/hal_board.h"
#include "hal/hal_nvm.h"
#include "hal/hal_status.h"
#include "hal/hal_time.h"
#include "hal/hal_uart.h"
#include "hal/host/hal_host.h"
#include "tests/check.h"

static unsigned steps_seen;
void app_step_irq(void) { steps_seen++; }

int main(void)
{
    CHECK(hal_init() == HAL_OK && strcmp(hal_platform(), "host") == 0);

    int p[2];
    CHECK(pipe(p) == 0);
    hal_host_uart_fds(p[0], p[1]);
    char buf[64];
    CHECK(hal_uart_read(buf, sizeof buf) == 0u);               /* nothing yet: no block */
    CHECK(hal_uart_write("set x 1\r\n", 9u) == 9u);
    CHECK(hal_uart_read(buf, sizeof buf) == 9u && memcmp(buf, "set x 1\r\n", 9u) == 0);
    close(p[1]);
    CHECK(hal_uart_read(buf, sizeof buf) == 0u && hal_host_uart_rx_eof());
    close(p[0]);

    char path[] = "/tmp/wsp-hal-test-XXXXXX";
    int fd = mkstemp(path);
    CHECK(fd >= 0);
    close(fd);
    hal_host_nvm_path(path);
    uint8_t blob[1000], back[1000];
    size_t len = 0u;
    for (unsigned i = 0; i < sizeof blob; i++) {
        blob[i] = (uint8_t)(i ^ 0x5Au);
    }
    CHECK(hal_nvm_load(back, sizeof back, &len) == HAL_ERR_EMPTY);   /* empty file */
    CHECK(hal_nvm_save(blob, sizeof blob) == HAL_OK);
    CHECK(hal_nvm_load(back, sizeof back, &len) == HAL_OK && len == sizeof blob &&
          memcmp(back, blob, sizeof blob) == 0);
    FILE *f = fopen(path, "r+b");
    CHECK(f != NULL);
    if (f != NULL) {
        fseek(f, 16 + 500, SEEK_SET);
        fputc(0x00, f);
        fclose(f);
    }
    CHECK(hal_nvm_load(back, sizeof back, &len) == HAL_ERR_CRC);
    CHECK(hal_nvm_save(blob, 10u) == HAL_OK);
    CHECK(hal_nvm_load(back, 5u, &len) == HAL_ERR_SIZE && len == 10u);
    CHECK(hal_nvm_erase() == HAL_OK && hal_nvm_erase() == HAL_OK);   /* twice: no file is fine */
    CHECK(hal_nvm_load(back, sizeof back, &len) == HAL_ERR_EMPTY);
    CHECK(hal_nvm_save(blob, hal_nvm_capacity() + 1u) == HAL_ERR_SIZE);
    remove(path);

    hal_host_nvm_path(NULL);
    CHECK(hal_nvm_load(back, sizeof back, &len) == HAL_ERR_EMPTY);
    CHECK(hal_nvm_save(blob, 77u) == HAL_OK);
    CHECK(hal_nvm_load(back, sizeof back, &len) == HAL_OK && len == 77u);

    CHECK(!hal_host_step());                       /* not started */
    CHECK(hal_step_start(9000u) == HAL_ERR_PARAM);
    CHECK(hal_step_start(10000u) == HAL_OK && hal_step_period_ticks() == 8400u);
    for (unsigned i = 0; i < 25u; i++) {
        CHECK(hal_host_step());
    }
    CHECK(steps_seen == 25u && hal_step_count() == 25u && hal_ticks_now() == 25u * 8400u);
    hal_step_stop();
    CHECK(!hal_host_step() && steps_seen == 25u);
    uint32_t c0 = hal_cycles();
    struct timespec nap = { 0, 2000000L };
    nanosleep(&nap, NULL);
    CHECK(hal_cycles() - c0 >= 2000000u && hal_cycles_hz() == 1000000000u);
    return check_report("test_hal_host");
}
