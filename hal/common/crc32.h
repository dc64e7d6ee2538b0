/* CRC-32 (IEEE 802.3, reflected, polynomial 0xEDB88320, init and final xor 0xFFFFFFFF):
 * crc32("123456789") = 0xCBF43926. */
#ifndef WSP_HAL_COMMON_CRC32_H
#define WSP_HAL_COMMON_CRC32_H

#include <stddef.h>
#include <stdint.h>

/* Continue a CRC: start with crc = 0, feed chunks, the result is the CRC of all of them. */
uint32_t hal_crc32(uint32_t crc, const void *data, size_t len);

#endif
