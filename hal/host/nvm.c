/* Host NVM: a file (same format as the board's sector, hal/common/nvmfmt.h), replaced
 * atomically (write "<path>.tmp", then rename), or memory if no path was set. The capacity
 * is the board's, so a blob that fits here fits on the board. */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hal/common/nvmfmt.h"
#include "hal/hal_nvm.h"
#include "hal/hal_status.h"
#include "hal/host/hal_host.h"

#define CAPACITY (128u * 1024u - NVMFMT_HEADER_SIZE)

static const char *nvm_path;
static uint8_t mem_image[NVMFMT_HEADER_SIZE + CAPACITY];
static size_t mem_len;

void hal_host_nvm_path(const char *path) { nvm_path = path; }

size_t hal_nvm_capacity(void) { return CAPACITY; }

int hal_nvm_erase(void)
{
    if (nvm_path == NULL) {
        mem_len = 0u;
        return HAL_OK;
    }
    return (remove(nvm_path) == 0 || errno == ENOENT) ? HAL_OK : HAL_ERR_IO;
}

int hal_nvm_save(const void *data, size_t len)
{
    if (len > CAPACITY) {
        return HAL_ERR_SIZE;
    }
    nvmfmt_header_t h;
    nvmfmt_make(&h, data, len);
    if (nvm_path == NULL) {
        memcpy(mem_image, &h, sizeof h);
        memcpy(mem_image + NVMFMT_HEADER_SIZE, data, len);
        mem_len = NVMFMT_HEADER_SIZE + len;
        return HAL_OK;
    }
    size_t plen = strlen(nvm_path);
    char *tmp = malloc(plen + 5u);
    if (tmp == NULL) {
        return HAL_ERR_IO;
    }
    memcpy(tmp, nvm_path, plen);
    memcpy(tmp + plen, ".tmp", 5u);
    FILE *f = fopen(tmp, "wb");
    bool ok = f != NULL && fwrite(&h, sizeof h, 1u, f) == 1u &&
              (len == 0u || fwrite(data, len, 1u, f) == 1u);
    ok = (f != NULL && fclose(f) == 0) && ok;
    ok = ok && rename(tmp, nvm_path) == 0;
    if (!ok) {
        remove(tmp);
    }
    free(tmp);
    return ok ? HAL_OK : HAL_ERR_IO;
}

int hal_nvm_load(void *data, size_t cap, size_t *len)
{
    static uint8_t image[NVMFMT_HEADER_SIZE + CAPACITY];
    size_t got = 0u;
    if (nvm_path == NULL) {
        memcpy(image, mem_image, mem_len);
        got = mem_len;
    } else {
        FILE *f = fopen(nvm_path, "rb");
        if (f == NULL) {
            return HAL_ERR_EMPTY;
        }
        got = fread(image, 1u, sizeof image, f);
        fclose(f);
    }
    if (got < NVMFMT_HEADER_SIZE) {
        return got == 0u ? HAL_ERR_EMPTY : HAL_ERR_CRC;
    }
    return nvmfmt_load(image, got - NVMFMT_HEADER_SIZE, data, cap, len);
}
