#include "firmware/emu/store.h"

#include "hal/hal_nvm.h"

int config_store_save(const struct wsp_config *cfg)
{
    static char blob[4000]; /* fits the smallest NVM (QEMU: 4 KB less the header) */
    size_t n = config_serialize(cfg, blob, sizeof blob);
    if (n == 0 || n > hal_nvm_capacity()) return ERR_STATE;
    return hal_nvm_save(blob, n) == 0 ? 0 : ERR_STATE;
}

int config_store_load(struct wsp_config *cfg, const char **why)
{
    static char blob[4000];
    size_t len = 0;
    int rc = hal_nvm_load(blob, sizeof blob, &len);
    if (rc != 0) {
        *why = "no valid stored configuration (never saved, or corrupted)";
        return ERR_STATE;
    }
    return config_deserialize(cfg, blob, len, why);
}
