/* host-sim --serve under QEMU: the serial server (host-sim/serve.c) is POSIX (sockets, ptys,
 * CLOCK_MONOTONIC), so the semihosting build of host-sim links these instead; the batch
 * runner is what the QEMU tests need. The firmware image (make qemu-fw) is the QEMU
 * counterpart of --serve. */
#include <stdio.h>

#include "host-sim/serve.h"

int serve_check_spec(const char *spec)
{
    fprintf(stderr, "host-sim: --serve %s: not available in the QEMU build (run build/qemu/wsp-plant.elf)\n",
            spec);
    return -1;
}

int serve_run(struct sim *s, struct scenario *sc, const struct serve_opts *o)
{
    (void)s;
    (void)sc;
    (void)o;
    return 2;
}
