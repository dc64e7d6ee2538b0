# QEMU netduinoplus2 builds (included by the top-level Makefile). QEMU's flags are below,
# each with what it does on this machine.
#   make qemu-selftest  build/qemu/selftest.elf and run hal/qemu/run-selftest.sh: the HAL
#                       bring-up test (UART echo, step rate, cycles, critical sections,
#                       NVM, fault record, exit codes); exits 0 when every check passes
#   make qemu-unit      cross-build every test in tests/tests.mk (UNIT_TESTS, <name>_SRCS)
#                       with newlib rdimon and run each under QEMU; fails if any fails
#   make qemu-fw        build/qemu/wsp-plant.elf: the application on the QEMU HAL, with the
#                       virtual ASCU on the virtual pin bus (firmware/vascu/bench.c)
#   make qemu-run       run it, USART2 on this terminal
#   make qemu-hostsim   build/qemu/host-sim.elf: the batch runner host-sim/main.c cross-built
#                       with newlib rdimon (files and argv through semihosting)
#   make realtime-test  (in make test) tests/qemu/test_realtime.py: the step checked against
#                       TIM2 under -icount (slips, selftest stall)
#   make qemu-test      (in make test) tests/qemu/test_qemu.py: host-sim under QEMU bit-identical
#                       with the native one, a UART conversation with the firmware image,
#                       the firmware against host-sim, repeatable instruction counts
#   make budget-test    (in make test) tests/qemu/test_budget.py: no step above 2750
#                       instructions in the programme windows with the dearest coincidences
#   make runstart-test  (in make test) tests/qemu/test_runstart.py: drive-line edges from the
#                       platform's line source (hal/qemu/linesrc.c) asynchronous to the step:
#                       run starts, a chattering line on every input
#   make bench-fw       tools/bench_fw.py: instructions per model step of the firmware image
#                       over scenario (c) under -icount, and the board image's sizes; then
#                       the same keys with _recovery, of the worst of the programme runs in
#                       BENCH_FW_RECOVERY (every one with a track, recovery on), its worst step
#                       profiled by part; then _fault, the sensor-fault runs as they are,
#                       the worst one's worst step profiled by part too
#   make bench-fw-programme  the _recovery keys over every programme scenario with a track
#                       profile, recovery on (the worst one's figures, and each one's worst)
#   make bench-profile  the _recovery keys of BENCH_PROFILE (default 08c) with its worst step
#                       profiled by part on build/qemu/wsp-plant-prof.elf (fw_profile_*), and
#                       plant_step by inlined function, single-stepped (fw_plant_*)
include hal/stm32f4/cross.mk

QEMU ?= qemu-system-arm
QEMU_MACHINE := -M netduinoplus2
QEMU_SEMIHOST := -semihosting-config enable=on,target=native
# test images: semihosting console on stderr, USART1 on stdout, nothing on stdin
QEMU_TEST_CMD := $(QEMU) $(QEMU_MACHINE) -nographic $(QEMU_SEMIHOST)
# USART2 on stdio (1st -serial = USART1, 2nd = USART2)
QEMU_UART_CMD := $(QEMU) $(QEMU_MACHINE) -display none -monitor none -serial null \
                 -serial stdio $(QEMU_SEMIHOST)
# exact instruction counts (TIM2 CNT = 1 per instruction), idle time skipped
QEMU_ICOUNT := -icount shift=0,align=off,sleep=off
# A hang guard per QEMU unit-test image, not a speed limit: the longest (test_plant) ran into
# 120 s on a machine at load 8-13, so the guard leaves room for a loaded CI machine.
QEMU_UNIT_TIMEOUT ?= 300
QEMU_SELFTEST_TIMEOUT ?= 60

HAL_QEMU_SRCS := $(HAL_CORTEX_SRCS) hal/qemu/board.c hal/qemu/time.c hal/qemu/nvm.c \
                 hal/qemu/wdg.c hal/qemu/reset.c hal/qemu/semihost.c hal/qemu/fault_report.c hal/common/vpin.c \
                 hal/qemu/uart_pace.c hal/qemu/linesrc.c
# what a unit-test image needs besides its own sources: startup, fault report, semihosting
HAL_QEMU_TEST_SRCS := hal/stm32f4/startup.c hal/stm32f4/fault.c hal/qemu/fault_report.c hal/qemu/reset.c \
                      hal/qemu/semihost.c hal/common/crc32.c hal/common/fault_name.c hal/common/format.c
QEMU_LDSCRIPT := linker/qemu-netduinoplus2.ld
QEMU_DIR := $(BUILD)/qemu
# What a QEMU image's link depends on besides its objects.
QEMU_DEPS := $(LINKER_SCRIPTS) hal/qemu/family.mk hal/stm32f4/cross.mk
# QEMU's objects: build/obj/qemu/ (the images: ARM_CFLAGS), build/obj/qemu-test/ (the unit
# tests, which compute references in double, as natively: TEST_CFLAGS in the top Makefile).
QEMU_TEST_CFLAGS := -Wno-double-promotion -Wno-conversion
$(eval $(call obj_rule,qemu,$(ARM_CC),$(ARM_CFLAGS),hal/qemu/family.mk hal/stm32f4/cross.mk))
$(eval $(call obj_rule,qemu-test,$(ARM_CC),$(ARM_CFLAGS) $(QEMU_TEST_CFLAGS),hal/qemu/family.mk hal/stm32f4/cross.mk))

.PHONY: qemu-selftest qemu-unit qemu-fw qemu-run

# ---- bring-up selftest --------------------------------------------------------------------
SELFTEST_OBJS := $(call objs,qemu,hal/qemu/selftest.c $(HAL_QEMU_SRCS))
$(QEMU_DIR)/selftest.elf: $(SELFTEST_OBJS) $(QEMU_DEPS)
	@mkdir -p $(@D)
	$(ARM_CC) $(ARM_LDFLAGS) -T $(QEMU_LDSCRIPT) -Wl,-Map=$(@:.elf=.map) \
	  -o $@ $(SELFTEST_OBJS) $(ARM_LDLIBS)

qemu-selftest: $(QEMU_DIR)/selftest.elf
	$(call hal_size_report,$<)
	@QEMU_UART_CMD='$(QEMU_UART_CMD) $(QEMU_ICOUNT)' QEMU_TEST_CMD='$(QEMU_TEST_CMD) $(QEMU_ICOUNT)' \
	  TIMEOUT=$(QEMU_SELFTEST_TIMEOUT) sh hal/qemu/run-selftest.sh $< $(QEMU_DIR)/selftest-logs

# ---- unit tests from tests/tests.mk under QEMU ---------------------------------------------
# Recursive (=) and second expansion ($$): tests/tests.mk, which fills UNIT_TESTS, is included
# by the top Makefile after this file.
QEMU_UNIT_ELFS = $(addprefix $(QEMU_DIR)/tests/,$(addsuffix .elf,$(UNIT_TESTS)))

# The host NVM (a file, or a 128 KB memory image) is replaced by the QEMU one (4 KB of RAM):
# the same contract, and it fits the image.
qemu_test_srcs = $(patsubst hal/host/nvm.c,hal/qemu/nvm.c,$(filter-out $(HAL_QEMU_TEST_SRCS),$(1)))
qemu_test_objs = $(call objs,qemu-test,tests/$(1).c $(call qemu_test_srcs,$($(1)_SRCS)) $(HAL_QEMU_TEST_SRCS))

$(QEMU_DIR)/tests/%.elf: $$(call qemu_test_objs,$$*) $(QEMU_DEPS) tests/tests.mk
	@mkdir -p $(@D)
	$(ARM_CC) $(ARM_LDFLAGS_RDIMON) -T $(QEMU_LDSCRIPT) -Wl,-Map=$(@:.elf=.map) \
	  -o $@ $(call qemu_test_objs,$*) $(ARM_LDLIBS)

# Each test's main() return value is its exit status (newlib exit -> SYS_EXIT_EXTENDED).
# $(1): the images, $(2): label for the report lines (default qemu-unit).
define hal_qemu_run_tests
	@pass=0; fail=0; failed=""; \
	for elf in $(1); do \
	  name=$$(basename $$elf .elf); \
	  timeout $(QEMU_UNIT_TIMEOUT) $(QEMU_TEST_CMD) -kernel $$elf </dev/null; rc=$$?; \
	  if [ $$rc -eq 0 ]; then pass=$$((pass+1)); echo "$(or $(2),qemu-unit): $$name PASS"; \
	  elif [ $$rc -eq 124 ]; then fail=$$((fail+1)); failed="$$failed $$name"; \
	    echo "$(or $(2),qemu-unit): $$name TIMEOUT after $(QEMU_UNIT_TIMEOUT) s"; \
	  else fail=$$((fail+1)); failed="$$failed $$name"; echo "$(or $(2),qemu-unit): $$name FAIL (exit $$rc)"; fi; \
	done; \
	echo "$(or $(2),qemu-unit): $$pass passed, $$fail failed$${failed:+ (}$${failed# }$${failed:+)}"; \
	[ $$fail -eq 0 ]
endef

qemu-unit: $$(QEMU_UNIT_ELFS)
	$(if $(strip $(UNIT_TESTS)),$(call hal_qemu_run_tests,$(QEMU_UNIT_ELFS)),@echo "qemu-unit: UNIT_TESTS is empty")

# ---- the application on the QEMU HAL -----------------------------------------------------------
# The QEMU image's bench: the virtual ASCU on the virtual pin bus, as host-sim's (the board
# links hal/stm32f4/bench.c: the real unit is on the pins).
HAL_QEMU_APP_SRCS := $(HAL_QEMU_SRCS) firmware/vascu/bench.c firmware/vascu/vascu.c

# Recursive (=) and $$: the top Makefile defines MODEL_SRCS and FIRMWARE_SRCS after including
# this file, so the objects are named in the second phase (.SECONDEXPANSION).
QEMU_FW_OBJS = $(call objs,qemu,$(MODEL_SRCS) $(FIRMWARE_SRCS) $(HAL_QEMU_APP_SRCS))
$(QEMU_DIR)/wsp-plant.elf: $$(QEMU_FW_OBJS) $(QEMU_DEPS)
	@mkdir -p $(@D)
	$(ARM_CC) $(ARM_LDFLAGS) -T $(QEMU_LDSCRIPT) -Wl,-Map=$(@:.elf=.map) -o $@ \
	  $(QEMU_FW_OBJS) $(ARM_LDLIBS)

qemu-fw: $(QEMU_DIR)/wsp-plant.elf
	$(call hal_size_report,$<)

qemu-run: $(QEMU_DIR)/wsp-plant.elf
	$(QEMU_UART_CMD) -kernel $<

# ---- host-sim's batch runner under QEMU (semihosting: fopen, argv from -append) ------------------
# Everything the native build/host-sim links except what is POSIX: host-sim/serve.c (its entry
# points are stubbed, tests/qemu/serve_stub.c) and the host NVM (the QEMU one instead).
QEMU_HOSTSIM_SRCS = $(filter-out host-sim/serve.c,$(HOSTSIM_SRCS)) $(VASCU_SRCS) $(MODEL_SRCS) \
                    $(filter-out $(FW_APP_SRCS),$(FIRMWARE_SRCS)) hal/qemu/nvm.c hal/common/nvmfmt.c \
                    $(HOSTSIM_BUS_SRCS) \
                    $(if $(wildcard host-sim/serve.h),tests/qemu/serve_stub.c)

.PHONY: qemu-hostsim qemu-test bench-fw
qemu-hostsim: $(QEMU_DIR)/host-sim.elf

QEMU_HOSTSIM_OBJS = $(call objs,qemu,$(QEMU_HOSTSIM_SRCS) $(HAL_QEMU_TEST_SRCS))
$(QEMU_DIR)/host-sim.elf: $$(QEMU_HOSTSIM_OBJS) $(QEMU_DEPS)
	@mkdir -p $(@D)
	$(ARM_CC) $(ARM_LDFLAGS_RDIMON) -T $(QEMU_LDSCRIPT) -Wl,-Map=$(@:.elf=.map) \
	  -o $@ $(QEMU_HOSTSIM_OBJS) $(ARM_LDLIBS)

# ---- QEMU integration tests and the firmware instruction-count benchmark -------------------------
QEMU_TEST_TIMEOUT ?= 300
qemu-test: $(BUILD)/host-sim $(QEMU_DIR)/host-sim.elf $(QEMU_DIR)/wsp-plant.elf
	timeout $(QEMU_TEST_TIMEOUT) $(PYTHON) tests/qemu/test_qemu.py --qemu $(QEMU) \
	  --native $(BUILD)/host-sim --hostsim-elf $(QEMU_DIR)/host-sim.elf \
	  --fw-elf $(QEMU_DIR)/wsp-plant.elf --out $(QEMU_DIR)/test

# The _recovery keys: the worst of every programme run with a track profile, adhesion
# recovery on, its worst step profiled by part (fw_profile_*_recovery) and plant_step by
# inlined function (fw_plant_*_recovery); the _fault keys: the sensor-fault runs as the
# programme has them, the worst one's worst step profiled by part (fw_profile_*_fault).
# BENCH_FW_JOBS QEMU runs at once (the counts are exact whatever the
# load): about 10 minutes on an idle 2-core machine.
BENCH_FW_JOBS ?= 2
BENCH_FW_PROGRAMME = $(basename $(notdir $(shell grep -l '^track' host-sim/scenarios/programme/*.wsp)))
BENCH_FW_RECOVERY ?= $(BENCH_FW_PROGRAMME)
BENCH_FW_FAULT = $(basename $(notdir $(wildcard host-sim/scenarios/programme/08*_fault_*.wsp)))
bench_fw_runs = @$(PYTHON) tools/bench_fw.py --qemu $(QEMU) --fw-elf $(QEMU_DIR)/wsp-plant.elf \
	  --board-elf $(BUILD)/fw/wsp-plant.elf --jobs $(BENCH_FW_JOBS) \
	  $(foreach s,$(1),--scenario host-sim/scenarios/programme/$(s).wsp)
bench_fw_recovery = $(call bench_fw_runs,$(1)) --suffix _recovery --set adhesion.recovery=1
bench_fw_by_part = --profile-elf $(QEMU_DIR)/wsp-plant-prof.elf
bench_fw_profile = $(bench_fw_by_part) --plant-trace $(QEMU_DIR)/host-sim.elf
bench-fw: $(QEMU_DIR)/wsp-plant.elf $(QEMU_DIR)/wsp-plant-prof.elf $(QEMU_DIR)/host-sim.elf \
          $(BUILD)/fw/wsp-plant.elf
	@$(PYTHON) tools/bench_fw.py --qemu $(QEMU) --fw-elf $(QEMU_DIR)/wsp-plant.elf \
	  --board-elf $(BUILD)/fw/wsp-plant.elf
	$(call bench_fw_recovery,$(BENCH_FW_RECOVERY)) $(bench_fw_profile)
	$(call bench_fw_runs,$(BENCH_FW_FAULT)) --suffix _fault $(bench_fw_by_part)

# The profiling image (firmware/app/profile.c, tools/bench_fw.py --profile): the production
# objects relinked with --wrap on the step's cross-unit calls, so the code between the marks
# is the production image's; only profile.c is compiled apart (WSP_PROFILE).
PROF_WRAPS := app_step_irq pins_in scenario_dispatch sim_step adhesion_enter plant_step \
              brake_step tooth_step vdec_evaluate pins_out pins_bench cmd_cpu
$(eval $(call obj_rule,qemu-prof,$(ARM_CC),$(ARM_CFLAGS) -DWSP_PROFILE,hal/qemu/family.mk hal/stm32f4/cross.mk))
QEMU_PROF_OBJS = $(filter-out $(call objs,qemu,firmware/app/profile.c),$(QEMU_FW_OBJS)) \
                 $(call objs,qemu-prof,firmware/app/profile.c)
prof_comma := ,
$(QEMU_DIR)/wsp-plant-prof.elf: $$(QEMU_PROF_OBJS) $(QEMU_DEPS)
	@mkdir -p $(@D)
	$(ARM_CC) $(ARM_LDFLAGS) -T $(QEMU_LDSCRIPT) -Wl,-Map=$(@:.elf=.map) \
	  $(foreach f,$(PROF_WRAPS),-Wl$(prof_comma)--wrap=$(f)) -o $@ $(QEMU_PROF_OBJS) $(ARM_LDLIBS)

.PHONY: bench-fw-programme bench-profile
bench-fw-programme: $(QEMU_DIR)/wsp-plant.elf $(BUILD)/fw/wsp-plant.elf
	$(call bench_fw_recovery,$(BENCH_FW_PROGRAMME))

# The worst step of BENCH_PROFILE's runs (recovery on) profiled by part (fw_profile_* keys),
# and plant_step by inlined function over the first one's first steps (fw_plant_* keys).
BENCH_PROFILE ?= 08c_fault_jitter_006_120
bench-profile: $(QEMU_DIR)/wsp-plant.elf $(QEMU_DIR)/wsp-plant-prof.elf $(QEMU_DIR)/host-sim.elf \
               $(BUILD)/fw/wsp-plant.elf
	$(call bench_fw_recovery,$(BENCH_PROFILE)) $(bench_fw_profile)

# The step against QEMU's TIM2 under -icount (tests/qemu/test_realtime.py): slips counted
# and shown, a stalled step's lost periods, QEMU's WFI periods apart, a chattering line
# on every input bounded and counted (selftest loop fast); about 15 s.
.PHONY: realtime-test
realtime-test: $(QEMU_DIR)/wsp-plant.elf
	timeout $(QEMU_TEST_TIMEOUT) $(PYTHON) tests/qemu/test_realtime.py --qemu $(QEMU) --fw-elf $<

# Drive-line edges asynchronous to the step (tests/qemu/test_runstart.py, the platform's line
# source `selftest drive`): run starts with a line chopped across them, every input
# chattering; about 10 s.
.PHONY: runstart-test
runstart-test: $(QEMU_DIR)/wsp-plant.elf
	timeout $(QEMU_TEST_TIMEOUT) $(PYTHON) tests/qemu/test_runstart.py --qemu $(QEMU) --fw-elf $<

# The step's instruction budget (tests/qemu/test_budget.py): the two programme windows with
# the dearest coincidences of edges, cell entries and captures, recovery on, each step at most
# 3000 instructions; about 30 s.
.PHONY: budget-test
budget-test: $(QEMU_DIR)/wsp-plant.elf
	timeout $(QEMU_TEST_TIMEOUT) $(PYTHON) tests/qemu/test_budget.py --qemu $(QEMU) --fw-elf $<

TEST_TARGETS += qemu-test realtime-test runstart-test budget-test

# ---- HAL's own unit tests (hal/tests), natively and under QEMU -------------------------------
-include hal/tests/hal_tests.mk
-include hal/host/family.mk
