# Cross toolchain settings shared by hal/stm32f4/family.mk and hal/qemu/family.mk.
ifndef HAL_CROSS_MK
HAL_CROSS_MK := 1

ARM_PREFIX  ?= arm-none-eabi-
ARM_CC      := $(ARM_PREFIX)gcc
ARM_OBJCOPY := $(ARM_PREFIX)objcopy
ARM_SIZE    := $(ARM_PREFIX)size
ARM_NM      := $(ARM_PREFIX)nm

ARM_ARCH   := -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16
# -O3 unrolls the model's short fixed loops (four wheelsets, six connector groups) and
# -fno-schedule-insns keeps the register allocator from spilling on the M4's 16 core
# registers: together 10 % fewer instructions per model step than -O2 (make bench-fw). Neither
# changes float results (no fast-math, no contraction): QEMU and native stay bit-identical.
ARM_OPT    := -O3 -fno-schedule-insns
ARM_CFLAGS := -std=c11 $(ARM_ARCH) $(ARM_OPT) -g -ffp-contract=off -fno-fast-math -fno-math-errno \
              -Wall -Wextra -Werror -Wdouble-promotion -Wconversion -Wshadow -fno-common \
              -ffunction-sections -fdata-sections -I.
# Images with our own startup and no C library start-up code (firmware, bring-up, selftest).
ARM_LDFLAGS := $(ARM_ARCH) -nostartfiles --specs=nano.specs --specs=nosys.specs \
               -Wl,--gc-sections -Wl,--no-warn-rwx-segments -Llinker
# Unit-test images: newlib's rdimon (semihosting printf, argv, exit status), our startup.
ARM_LDFLAGS_RDIMON := $(ARM_ARCH) --specs=rdimon.specs -Wl,--gc-sections \
                      -Wl,--no-warn-rwx-segments -Llinker
ARM_LDLIBS := -lm

HAL_IMAGE_FLASH_KB := 896
LINKER_SCRIPTS := $(wildcard linker/*.ld)

# Shared chip-level pieces: what both the board and QEMU's STM32F405 model run.
HAL_CORTEX_SRCS := hal/stm32f4/startup.c hal/stm32f4/clock.c hal/stm32f4/crit.c \
                   hal/stm32f4/step.c hal/stm32f4/fault.c hal/stm32f4/uart.c \
                   hal/common/crc32.c hal/common/nvmfmt.c hal/common/fault_name.c hal/common/format.c

# "size" of an image, then a one-line summary against the chip (HAL_IMAGE_FLASH_KB of flash
# for code, 896 KB on 1 MB parts and QEMU, a board build's flash below its NVM sector; 128 KB
# RAM; the stack in RAM unless the image puts it in the CCM), then the same as
# key=value lines: flash_bytes (code, constants, .data's load image), ram_bytes (.data + .bss
# + .noinit, without the stack), stack_bytes and stack_top (the initial SP).
define hal_size_report
	@$(ARM_SIZE) -A -d $(1) | awk '$$1 ~ /^\.(vectors|text|rodata|ARM\.ex|preinit|init_array|fini_array|data|bss|noinit|ccmram)/'
	@$(ARM_SIZE) $(1)
	@{ $(ARM_NM) -t d $(1) | awk '$$3 == "__stack_size" || $$3 == "_estack" { print "sym", $$3, $$1 }'; \
	   $(ARM_SIZE) -A -d $(1); } | awk ' \
	  $$1 == "sym" { v[$$2] = $$3 + 0 } \
	  $$1 ~ /^\.(vectors|text|rodata|ARM\.ex|preinit_array|init_array|fini_array)/ { flash += $$2 } \
	  $$1 == ".data" { flash += $$2; ram += $$2 } \
	  $$1 ~ /^\.(bss|noinit)$$/ { ram += $$2 } \
	  END { st = v["__stack_size"]; top = v["_estack"]; ccm = top < 536870912; \
	        printf "$(notdir $(1)): flash %d B (%.1f%% of $(HAL_IMAGE_FLASH_KB) KB), static RAM %d B + %d B stack %s (%.1f%% of 128 KB)\n", \
	        flash, 100 * flash / ($(HAL_IMAGE_FLASH_KB) * 1024), ram, st, ccm ? "in CCM" : "in RAM", 100 * (ram + (ccm ? 0 : st)) / 131072; \
	        printf "flash_bytes=%d\nram_bytes=%d\nstack_bytes=%d\nstack_top=0x%08x\n", flash, ram, st, top }'
endef

endif
