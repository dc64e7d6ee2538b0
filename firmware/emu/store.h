/* Stored configuration (save / load): the registry's text form (config_serialize) kept in the
 * platform's NVM (hal/hal_nvm.h), so it stays readable and survives parameters being added.
 * Apart from the registry (firmware/emu/config.c), so what uses only the registry links no
 * store. load validates every line on a copy and changes nothing unless all are accepted.
 * Return 0 or a negative ERR_* code of model/status.h (with *why for load). */
#ifndef WSP_FIRMWARE_STORE_H
#define WSP_FIRMWARE_STORE_H

#include "firmware/emu/config.h"

int config_store_save(const struct wsp_config *cfg);
int config_store_load(struct wsp_config *cfg, const char **why);

#endif
