/* Status codes shared by every HAL service (0 = success, negative = error). */
#ifndef WSP_HAL_STATUS_H
#define WSP_HAL_STATUS_H

enum {
    HAL_OK = 0,
    HAL_ERR_PARAM = -1,    /* argument out of range */
    HAL_ERR_EMPTY = -2,    /* NVM: nothing stored (erased) */
    HAL_ERR_CRC = -3,      /* NVM: stored blob fails its CRC or header check */
    HAL_ERR_SIZE = -4,     /* blob larger than the NVM area or the caller's buffer */
    HAL_ERR_IO = -5,       /* flash programming / file error */
    HAL_ERR_TIMEOUT = -6,  /* a bounded hardware wait expired */
    HAL_ERR_CLOCK = -7,    /* the clock tree is not at its nominal rates (see hal_board.h) */
};

#endif
