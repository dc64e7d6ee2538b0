/* Shared by the command-language tests: a cmd_out that collects replies in outbuf. */
#ifndef WSP_TESTS_CAPTURE_H
#define WSP_TESTS_CAPTURE_H

#include <string.h>

#include "firmware/link/cmd.h"

static char outbuf[16384];
static size_t outlen;

static void capture(void *ctx, const char *text, size_t len)
{
    (void)ctx;
    if (outlen + len < sizeof outbuf) {
        memcpy(outbuf + outlen, text, len);
        outlen += len;
        outbuf[outlen] = '\0';
    }
}

static const struct cmd_out out = {capture, NULL};

#endif
