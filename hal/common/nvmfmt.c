#include "hal/common/nvmfmt.h"

#include <string.h>

#include "hal/common/crc32.h"
#include "hal/hal_status.h"

void nvmfmt_make(nvmfmt_header_t *h, const void *data, size_t len)
{
    h->magic = NVMFMT_MAGIC;
    h->length = (uint32_t)len;
    h->crc = hal_crc32(0u, data, len);
    h->check = ~(h->magic ^ h->length ^ h->crc);
}

int nvmfmt_check_header(const nvmfmt_header_t *h, size_t max_len)
{
    if ((h->magic == 0xFFFFFFFFu && h->length == 0xFFFFFFFFu) ||
        (h->magic == 0u && h->length == 0u && h->crc == 0u && h->check == 0u)) {
        return HAL_ERR_EMPTY;
    }
    if (h->magic != NVMFMT_MAGIC || h->check != ~(h->magic ^ h->length ^ h->crc) ||
        h->length > max_len) {
        return HAL_ERR_CRC;
    }
    return HAL_OK;
}

int nvmfmt_check_data(const nvmfmt_header_t *h, const void *data)
{
    return hal_crc32(0u, data, h->length) == h->crc ? HAL_OK : HAL_ERR_CRC;
}

int nvmfmt_load(const uint8_t *image, size_t max_len, void *data, size_t cap, size_t *len)
{
    nvmfmt_header_t h;
    memcpy(&h, image, sizeof h); /* the image need not be word-aligned */
    int rc = nvmfmt_check_header(&h, max_len);
    if (rc != HAL_OK) {
        return rc;
    }
    *len = h.length;
    if (h.length > cap) {
        return HAL_ERR_SIZE;
    }
    if (nvmfmt_check_data(&h, image + NVMFMT_HEADER_SIZE) != HAL_OK) {
        return HAL_ERR_CRC;
    }
    memcpy(data, image + NVMFMT_HEADER_SIZE, h.length);
    return HAL_OK;
}
