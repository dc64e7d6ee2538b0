# Host (native, POSIX) HAL: the HAL interface over POSIX, built and tested on its own
# (hal/tests/hal_tests.mk links $(HAL_HOST_SRCS) into test_hal_host), and a compile check.
#   make hal-host   compile every host HAL file with the host flags (build/obj/hal-host/)
# host-sim links only the NVM of these (hal/host/nvm.c, with hal/common/crc32.c and nvmfmt.c:
# HOSTSIM_HAL_SRCS in the Makefile), compiled with $(HAL_HOST_CPPFLAGS); its bench, time and
# link are its own (host-sim/).
ifndef HAL_HOST_FAMILY_MK
HAL_HOST_FAMILY_MK := 1

HAL_HOST_SRCS := hal/host/board.c hal/host/time.c hal/host/uart.c hal/host/nvm.c \
                 hal/host/misc.c hal/common/vpin.c hal/common/crc32.c hal/common/nvmfmt.c \
                 hal/common/fault_name.c
HAL_HOST_CPPFLAGS := -D_POSIX_C_SOURCE=200809L
HAL_HOST_CC ?= $(CC)
HAL_HOST_FLAGS := -std=c11 $(HAL_HOST_CPPFLAGS) -O2 -g -Wall -Wextra -Werror -Wconversion \
                  -Wdouble-promotion -Wshadow -fno-common -ffp-contract=off -fno-fast-math \
                  -fno-math-errno -I.

$(eval $(call obj_rule,hal-host,$(HAL_HOST_CC),$(HAL_HOST_FLAGS),hal/host/family.mk))
HAL_HOST_OBJS := $(call objs,hal-host,$(HAL_HOST_SRCS))

.PHONY: hal-host
hal-host: $(HAL_HOST_OBJS)
	@echo "hal-host: $(words $(HAL_HOST_OBJS)) host HAL files compile cleanly"

endif
