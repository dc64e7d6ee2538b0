/* Non-volatile storage for one configuration blob.
 *
 * The HAL stores the blob behind a 16-byte header (magic, length, CRC-32 of the data, header
 * check) and verifies both on load, so a torn or corrupted save reads as HAL_ERR_CRC and an
 * erased area as HAL_ERR_EMPTY; the header is written last, so a save interrupted by a reset
 * reads as empty, never as a wrong blob.
 * Board: flash sector 11 (128 KB at 0x080E0000, excluded from the firmware image by the
 * linker script). Erasing it stalls the CPU for about 1-2 s (RM0090 / datasheet tERASE128KB):
 * save and erase run with interrupts masked from a RAM routine that keeps the watchdog fed,
 * so call them only while the step is stopped; pulse outputs hold their level meanwhile.
 * QEMU: the flash interface is not modeled; a RAM area in .noinit (4 KB) stands in. It
 * survives hal_reset() but not the end of the QEMU process.
 * Host: a file (hal_host_nvm_path(), hal/host/hal_host.h), replaced atomically on save. */
#ifndef WSP_HAL_NVM_H
#define WSP_HAL_NVM_H

#include <stddef.h>

/* Largest blob that fits, in bytes. */
size_t hal_nvm_capacity(void);

/* Replace the stored blob with len bytes of data. HAL_OK, HAL_ERR_SIZE, HAL_ERR_IO. */
int hal_nvm_save(const void *data, size_t len);

/* Copy the stored blob into data (capacity cap); *len gets its length. HAL_OK, HAL_ERR_EMPTY,
 * HAL_ERR_CRC, HAL_ERR_SIZE (cap too small: nothing copied, *len set), HAL_ERR_IO. */
int hal_nvm_load(void *data, size_t cap, size_t *len);

/* Forget the stored blob. HAL_OK or HAL_ERR_IO. */
int hal_nvm_erase(void);

#endif
