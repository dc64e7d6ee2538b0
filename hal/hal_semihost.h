/* Semihosting for test images under QEMU (-semihosting-config enable=on,target=native).
 * QEMU: the ARM semihosting calls (BKPT 0xAB). Console text goes to QEMU's stderr; exit uses
 * SYS_EXIT_EXTENDED with {ADP_Stopped_ApplicationExit, status}, so status (mod 256) becomes
 * QEMU's exit status. Without -semihosting-config QEMU aborts (status 134) at the first call.
 * Board (no debugger host): console text is discarded, exit halts (outputs high-Z, interrupts
 * masked, spinning: the watchdog resets it if it was started).
 * Host: stderr and exit(). */
#ifndef WSP_HAL_SEMIHOST_H
#define WSP_HAL_SEMIHOST_H

#include <stddef.h>

void hal_semihost_write0(const char *text);

void hal_semihost_exit(int status) __attribute__((noreturn));

/* The text given with -append (QEMU), without the program name; "" if none. Returns its
 * length, or HAL_ERR_PARAM (size 0) or HAL_ERR_IO (no semihosting: the board, the host). */
int hal_semihost_cmdline(char *buf, size_t size);

#endif
