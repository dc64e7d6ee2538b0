/* ARM semihosting (ARM DUI 0471 / "Semihosting for AArch32 and AArch64"): BKPT 0xAB with the
 * operation in r0 and a parameter block in r1. QEMU implements it when started with
 * -semihosting-config enable=on. Shared by the QEMU platform and the QEMU unit-test images
 * (those also have newlib's rdimon, which uses the same calls). */
#include <stdint.h>

#include "hal/hal_semihost.h"
#include "hal/hal_status.h"

#define SYS_WRITE0 0x04
#define SYS_GET_CMDLINE 0x15
#define SYS_EXIT 0x18
#define SYS_EXIT_EXTENDED 0x20
#define ADP_STOPPED_APPLICATION_EXIT 0x20026u

static int semihost_call(int op, const void *arg)
{
    register int r0 __asm__("r0") = op;
    register const void *r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

void hal_semihost_write0(const char *text) { (void)semihost_call(SYS_WRITE0, text); }

void hal_semihost_exit(int status)
{
    const uint32_t block[2] = { ADP_STOPPED_APPLICATION_EXIT, (uint32_t)status };
    (void)semihost_call(SYS_EXIT_EXTENDED, block);
    /* Only reached if the host lacks EXIT_EXTENDED: plain exit keeps success/failure. */
    (void)semihost_call(SYS_EXIT, (const void *)(uintptr_t)(status == 0
                                                                 ? ADP_STOPPED_APPLICATION_EXIT
                                                                 : 0x20023u));
    for (;;) {
    }
}

int hal_semihost_cmdline(char *buf, size_t size)
{
    if (size == 0u) {
        return HAL_ERR_PARAM;
    }
    struct {
        char *buf;
        int len;
    } block = { buf, (int)size };
    if (semihost_call(SYS_GET_CMDLINE, &block) != 0) {
        buf[0] = '\0';
        return HAL_ERR_IO;
    }
    /* QEMU passes "<kernel file> <-append text>": drop the program name. */
    int i = 0;
    while (i < block.len && buf[i] != ' ' && buf[i] != '\0') {
        i++;
    }
    while (i < block.len && buf[i] == ' ') {
        i++;
    }
    int n = 0;
    while (i + n < block.len && buf[i + n] != '\0') {
        buf[n] = buf[i + n];
        n++;
    }
    buf[n] = '\0';
    return n;
}
