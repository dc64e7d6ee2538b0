/* NVM blob format (hal/common/nvmfmt.h, crc32.h): the standard CRC-32 check value, CRC
 * chaining, erased areas read as empty, any single flipped bit in header or data is caught. */
#include <string.h>

#include "hal/common/crc32.h"
#include "hal/common/nvmfmt.h"
#include "hal/hal_status.h"
#include "tests/check.h"

int main(void)
{
    CHECK(hal_crc32(0u, "123456789", 9u) == 0xCBF43926u);
    CHECK(hal_crc32(hal_crc32(0u, "1234", 4u), "56789", 5u) == 0xCBF43926u);
    CHECK(hal_crc32(0u, "", 0u) == 0u);

    uint8_t data[100];
    for (unsigned i = 0; i < sizeof data; i++) {
        data[i] = (uint8_t)(i * 13u);
    }
    nvmfmt_header_t h;
    nvmfmt_make(&h, data, sizeof data);
    CHECK(h.magic == NVMFMT_MAGIC && h.length == 100u);
    CHECK(nvmfmt_check_header(&h, 1000u) == HAL_OK);
    CHECK(nvmfmt_check_data(&h, data) == HAL_OK);
    CHECK(nvmfmt_check_header(&h, 99u) == HAL_ERR_CRC);       /* longer than the area */

    nvmfmt_header_t erased;
    memset(&erased, 0xFF, sizeof erased);
    CHECK(nvmfmt_check_header(&erased, 1000u) == HAL_ERR_EMPTY);
    memset(&erased, 0, sizeof erased);
    CHECK(nvmfmt_check_header(&erased, 1000u) == HAL_ERR_EMPTY);

    unsigned missed = 0u;
    for (unsigned bit = 0; bit < 8u * sizeof h; bit++) {
        nvmfmt_header_t x = h;
        ((uint8_t *)&x)[bit / 8u] ^= (uint8_t)(1u << (bit % 8u));
        if (nvmfmt_check_header(&x, 1000u) == HAL_OK && nvmfmt_check_data(&x, data) == HAL_OK) {
            missed++;
        }
    }
    CHECK(missed == 0u);
    for (unsigned bit = 0; bit < 8u * sizeof data; bit++) {
        data[bit / 8u] ^= (uint8_t)(1u << (bit % 8u));
        if (nvmfmt_check_data(&h, data) == HAL_OK) {
            missed++;
        }
        data[bit / 8u] ^= (uint8_t)(1u << (bit % 8u));
    }
    CHECK(missed == 0u);
    nvmfmt_make(&h, data, 0u);
    CHECK(nvmfmt_check_header(&h, 10u) == HAL_OK && nvmfmt_check_data(&h, data) == HAL_OK);
    return check_report("test_hal_nvmfmt");
}
