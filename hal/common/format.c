#include "hal/common/format.h"

size_t format_uint(char *buf, size_t cap, size_t at, uint64_t v, unsigned base,
                   unsigned min_digits)
{
    static const char dig[] = "0123456789ABCDEF";
    char tmp[24];
    unsigned n = 0;
    if (min_digits > sizeof tmp) min_digits = sizeof tmp;
    /* Digits above 32 bits with 64-bit division (a library call on the M4), the rest with
     * the 32-bit hardware divide, by a constant for base 10 (a multiply): nearly every
     * number printed fits in 32 bits, and telemetry prints 30 a line. */
    while (v > 0xFFFFFFFFu) {
        tmp[n++] = dig[v % base];
        v /= base;
    }
    uint32_t u = (uint32_t)v;
    if (base == 10u) {
        do {
            uint32_t q = u / 10u;
            tmp[n++] = (char)('0' + (u - q * 10u));
            u = q;
        } while (u);
    } else {
        do {
            tmp[n++] = dig[u % base];
            u /= base;
        } while (u);
    }
    while (n < min_digits) tmp[n++] = '0';
    if (at + n < cap) {
        do {
            buf[at++] = tmp[--n];
        } while (n);
        buf[at] = '\0';
        return at;
    }
    while (n) {
        if (at + 1 < cap) buf[at] = tmp[n - 1];
        at++;
        n--;
    }
    if (cap) buf[at < cap ? at : cap - 1] = '\0';
    return at;
}
