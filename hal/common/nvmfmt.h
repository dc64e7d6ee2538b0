/* On-storage format of the NVM blob, the same on every platform:
 *   header (16 bytes, little-endian words): magic "WSPN", length, CRC-32 of the data,
 *   check = ~(magic ^ length ^ crc); then the data.
 * An erased area (all 0xFF on flash, all 0 in fresh RAM) reads as empty. */
#ifndef WSP_HAL_COMMON_NVMFMT_H
#define WSP_HAL_COMMON_NVMFMT_H

#include <stddef.h>
#include <stdint.h>

#define NVMFMT_MAGIC 0x4E505357u     /* "WSPN" */
#define NVMFMT_HEADER_SIZE 16u

typedef struct {
    uint32_t magic;
    uint32_t length;
    uint32_t crc;
    uint32_t check;
} nvmfmt_header_t;

void nvmfmt_make(nvmfmt_header_t *h, const void *data, size_t len);

/* HAL_OK if the header is intact and its length fits max_len; HAL_ERR_EMPTY for an erased
 * header; HAL_ERR_CRC otherwise. */
int nvmfmt_check_header(const nvmfmt_header_t *h, size_t max_len);

/* HAL_OK if data (h->length bytes) matches the header's CRC, else HAL_ERR_CRC. */
int nvmfmt_check_data(const nvmfmt_header_t *h, const void *data);

/* Read a stored image (header then data, at most max_len data bytes behind it) into data:
 * what hal_nvm_load() does on every platform. Sets *len to the stored length once the header
 * is intact; returns HAL_OK, HAL_ERR_EMPTY, HAL_ERR_CRC, or HAL_ERR_SIZE (longer than cap). */
int nvmfmt_load(const uint8_t *image, size_t max_len, void *data, size_t cap, size_t *len);

#endif
