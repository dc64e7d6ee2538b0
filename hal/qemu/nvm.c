/* QEMU NVM: QEMU does not model the flash interface, so a 4 KB .noinit RAM area stands in,
 * with the same format and checks as the board (hal/common/nvmfmt.h). It survives
 * hal_reset() (QEMU's system reset reloads the image into flash but leaves RAM alone); it
 * starts empty in every new QEMU process (RAM starts zeroed). */
#include <string.h>

#include "hal/common/nvmfmt.h"
#include "hal/hal_nvm.h"
#include "hal/hal_status.h"
#include "hal/qemu/hal_qemu.h"

#define AREA_SIZE 4096u

__attribute__((section(".noinit"), aligned(4))) static uint8_t nvm_area[AREA_SIZE];

size_t hal_nvm_capacity(void) { return AREA_SIZE - NVMFMT_HEADER_SIZE; }

uint8_t *hal_qemu_nvm_area(size_t *size)
{
    *size = AREA_SIZE;
    return nvm_area;
}

int hal_nvm_erase(void)
{
    memset(nvm_area, 0xFF, sizeof nvm_area);     /* like erased flash */
    return HAL_OK;
}

int hal_nvm_save(const void *data, size_t len)
{
    if (len > hal_nvm_capacity()) {
        return HAL_ERR_SIZE;
    }
    nvmfmt_header_t h;
    nvmfmt_make(&h, data, len);
    (void)hal_nvm_erase();
    memcpy(nvm_area + NVMFMT_HEADER_SIZE, data, len);
    memcpy(nvm_area, &h, sizeof h);              /* header last, as on flash */
    return HAL_OK;
}

int hal_nvm_load(void *data, size_t cap, size_t *len)
{
    return nvmfmt_load(nvm_area, hal_nvm_capacity(), data, cap, len);
}
