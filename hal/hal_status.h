/* Status codes of every HAL service: HAL_OK (0) and the negative HAL_ERR_* codes, in the one
 * error convention of every layer (model/status.h). */
#ifndef WSP_HAL_STATUS_H
#define WSP_HAL_STATUS_H

#include "model/status.h"

#endif
