/* Integer text for every layer (model, firmware, HAL, host-sim): the project's one integer
 * formatter, beside format_float and the number parser in firmware/emu/config.h. */
#ifndef WSP_HAL_COMMON_FORMAT_H
#define WSP_HAL_COMMON_FORMAT_H

#include <stddef.h>
#include <stdint.h>

/* The one integer formatter: v in base 10 or 16 (upper-case digits), at least min_digits
 * (zero-padded, up to 24), written from buf[at] on. Returns the new length, counted on when
 * the text does not fit (as format_float; the text is then cut at cap - 1 and NUL-ended), so
 * a line built from several pieces is checked once at its end. */
size_t format_uint(char *buf, size_t cap, size_t at, uint64_t v, unsigned base,
                   unsigned min_digits);

#endif
