# The plant as an FMI 2.0 Co-Simulation FMU (host-sim/fmu/README.md), included by the Makefile.
#   make fmu        build/fmu/wsp-plant.fmu: modelDescription.xml, binaries/linux64/wsp_plant.so,
#                   binaries/win64/wsp_plant.dll (Debian's mingw-w64), documentation/index.html
#   make fmu-test   tests/test_fmu.py (part of make test)
# The binaries are built from the same model/, firmware/signal and firmware/emu sources as
# host-sim: its step (firmware/emu/sim.c) without the pins, link or bench.
.PHONY: fmu fmu-test fmu-deps

FMU_DIR  := $(BUILD)/fmu
FMU_PKG  := $(FMU_DIR)/pkg
FMU_FILE := $(FMU_DIR)/wsp-plant.fmu
FMU_DEPS := gcc-mingw-w64-x86-64 binutils-mingw-w64-x86-64 zip
FMU_MINGW ?= x86_64-w64-mingw32-gcc

FMU_CORE_SRCS := host-sim/fmu/fmu.c host-sim/fmu/vars.c $(MODEL_SRCS) \
                 $(sort $(wildcard firmware/signal/*.c)) firmware/emu/config.c \
                 firmware/emu/sim.c firmware/emu/stats.c hal/common/format.c
FMU_GEN_SRCS  := host-sim/fmu/gen.c host-sim/fmu/vars.c firmware/emu/config.c \
                 $(MODEL_SRCS) hal/common/format.c
FMU_VASCU_SRCS := host-sim/fmu/vascu_lib.c firmware/vascu/vascu.c

# Only the fmi2 functions leave the library (FMI2_EXPORT in fmi2.h): -fvisibility=hidden.
FMU_CFLAGS := $(HOST_CFLAGS) -fPIC -fvisibility=hidden
FMU_WIN_CFLAGS := $(CSTD) -O2 $(FP_FLAGS) $(WARN) $(INC) -D__USE_MINGW_ANSI_STDIO=1
$(eval $(call obj_rule,fmu-linux64,$(CC),$(FMU_CFLAGS),Makefile host-sim/fmu/fmu.mk))
$(eval $(call obj_rule,fmu-win64,$(FMU_MINGW),$(FMU_WIN_CFLAGS),Makefile host-sim/fmu/fmu.mk | fmu-deps))

fmu-deps:
	@sh tools/setup-deps.sh $(FMU_DEPS)

$(FMU_DIR)/wsp_plant.so: $(call objs,fmu-linux64,$(FMU_CORE_SRCS))
	@mkdir -p $(@D)
	$(CC) -shared -o $@ $^ $(HOST_LDLIBS)

# Windows: libgcc linked in, so the DLL needs nothing beyond the C runtime every Windows has.
$(FMU_DIR)/wsp_plant.dll: $(call objs,fmu-win64,$(FMU_CORE_SRCS))
	@mkdir -p $(@D)
	$(FMU_MINGW) -shared -static-libgcc -o $@ $^

$(FMU_DIR)/gen: $(call objs,host-sim,$(FMU_GEN_SRCS))
	@mkdir -p $(@D)
	$(CC) $(HOSTSIM_CFLAGS) -o $@ $^ $(HOST_LDLIBS)

# The virtual ASCU as a controller outside the FMU (tests and the README's example).
$(FMU_DIR)/libvascu.so: $(call objs,fmu-linux64,$(FMU_VASCU_SRCS))
	@mkdir -p $(@D)
	$(CC) -shared -o $@ $^ $(HOST_LDLIBS)

$(FMU_FILE): $(FMU_DIR)/wsp_plant.so $(FMU_DIR)/wsp_plant.dll $(FMU_DIR)/gen | fmu-deps
	@rm -rf $(FMU_PKG) $@
	@mkdir -p $(FMU_PKG)/binaries/linux64 $(FMU_PKG)/binaries/win64 $(FMU_PKG)/documentation
	$(FMU_DIR)/gen xml > $(FMU_PKG)/modelDescription.xml
	$(FMU_DIR)/gen html > $(FMU_PKG)/documentation/index.html
	cp $(FMU_DIR)/wsp_plant.so $(FMU_PKG)/binaries/linux64/
	cp $(FMU_DIR)/wsp_plant.dll $(FMU_PKG)/binaries/win64/
	cd $(FMU_PKG) && zip -q -X -D -r ../$(notdir $@) modelDescription.xml binaries documentation

fmu: $(FMU_FILE)

TEST_TARGETS += fmu-test
fmu-test: $(FMU_FILE) $(FMU_DIR)/libvascu.so $(BUILD)/host-sim
	$(PYTHON) tests/test_fmu.py --fmu $(FMU_FILE) --vascu $(FMU_DIR)/libvascu.so \
	  --host-sim $(BUILD)/host-sim
