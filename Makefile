# wsp-plant top-level build.
#   make          build host-sim and the unit tests
#   make run      run the seed's scenarios and print their summaries
#   make test     every test (native unit tests, integration tests, QEMU tests)
# Platform specifics live in hal/<platform>/family.mk (one fragment per HAL).

BUILD   := build
CC      ?= cc
PYTHON  ?= python3

# Every target: float32 semantics identical on host and MCU (no contraction, no fast-math).
FP_FLAGS := -ffp-contract=off -fno-fast-math -fno-math-errno
WARN     := -Wall -Wextra -Werror -Wdouble-promotion -Wconversion -Wshadow -fno-common
CSTD     := -std=c11
INC      := -I.

HOST_CFLAGS := $(CSTD) -O2 -g $(FP_FLAGS) $(WARN) $(INC) -ffunction-sections -fdata-sections
SAN_FLAGS   := -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all
# host-sim (and the FMU's generator, which links its objects) is link-time optimised: the
# emulator's step calls across files (sim, tooth engine, pin bus, bench) every step, and
# -ffp-contract=off keeps every float operation as written whatever is inlined (make bench:
# native_rtf), with GCC's points-to analysis over the whole program (-fipa-pta: fewer reloads
# through the state's pointers) ...
# ... and compiled with GCC's profile feedback (HOSTSIM_PGO=1, the default with GCC; 0:
# without, after make clean): GCC lays out branches and inlines by the counts of a training
# run of an instrumented build, below (about 1.1 times native_rtf). Profile feedback decides
# layout, not arithmetic: every output is the same, bit for bit (tests/test_seed_ref.py pins
# them). With clang (CC=clang, or a cc that is clang) neither: its profiles are another format.
ifeq ($(findstring clang,$(shell $(CC) --version 2>/dev/null)),)
HOSTSIM_CFLAGS := $(HOST_CFLAGS) -flto=auto -fipa-pta
HOSTSIM_PGO ?= 1
else
HOSTSIM_CFLAGS := $(HOST_CFLAGS) -flto=auto
HOSTSIM_PGO ?= 0
endif
HOSTSIM_GEN_FLAGS := -fprofile-generate -fprofile-update=single
ifeq ($(HOSTSIM_PGO),1)
HOSTSIM_PROFILE   := $(BUILD)/obj/host-sim/profile.stamp
HOSTSIM_USE_FLAGS := -fprofile-use -fprofile-correction -Wno-missing-profile
endif
# Tests compute references in double: the float-only warnings guard production code.
TEST_CFLAGS := $(SAN_FLAGS) -Wno-double-promotion -Wno-conversion
HOST_LDLIBS := -lm

.SECONDEXPANSION:
.DEFAULT_GOAL := all

# Objects, one per source and target: build/obj/<target>/<source>.o, each with the dependency
# file the compiler writes (-MMD: every header it included, -MP: a header that goes away breaks
# nothing), so a touched header rebuilds exactly the objects that include it, and a source
# compiles once per target however many images link it. Every build (native, board, QEMU)
# compiles through obj_rule: $(call obj_rule,TARGET,COMPILER,FLAGS,PREREQUISITES) is the rule
# of build/obj/TARGET/ (the prerequisites: the makefiles that set its flags), and
# $(call objs,TARGET,SOURCES) names the objects of SOURCES there, in their order.
DEP_FLAGS := -MMD -MP
define obj_rule
$(BUILD)/obj/$(1)/%.o: %.c $(4)
	@mkdir -p $$(@D)
	$(2) $(3) $(DEP_FLAGS) -c -o $$@ $$<
.PRECIOUS: $(BUILD)/obj/$(1)/%.o
endef
objs = $(patsubst %.c,$(BUILD)/obj/$(1)/%.o,$(2))

# Platform fragments first: the board and QEMU builds (hal/qemu/family.mk brings in
# hal/host/family.mk, the host HAL and its tests). host-sim links HOSTSIM_HAL_SRCS below.
include hal/stm32f4/family.mk
include hal/qemu/family.mk
.PHONY: all run test unit-test integration-test deps test-deps bench clean

# ---- production sources ---------------------------------------------------------------
MODEL_SRCS    := $(sort $(wildcard model/*.c))
# firmware/, top down: signal/ (tooth engine, valve decoder), emu/ (parameter registry, step,
# statistics), link/ (command language, shell, scenarios, telemetry, reply lines), app/ (the MCU
# application); vascu/ (the virtual ASCU) beside them, for host-sim and the QEMU image's bench.
FIRMWARE_SRCS := $(sort $(wildcard firmware/signal/*.c firmware/emu/*.c firmware/link/*.c firmware/app/*.c))
FW_APP_SRCS   := $(sort $(wildcard firmware/app/*.c))
VASCU_SRCS    := $(sort $(wildcard firmware/vascu/*.c))
HOSTSIM_SRCS  := $(sort $(wildcard host-sim/*.c))

all: $(BUILD)/host-sim unit-build

# host-sim runs the firmware's emulator and link (firmware/ without app/) on its own bench: of
# the host HAL it links only the stored configuration's NVM (a file), with the CRC and blob
# format it uses; its pins are the virtual pin bus the QEMU image's are (HOSTSIM_BUS_SRCS),
# with the virtual bench (VASCU_SRCS) on them.
HOSTSIM_HAL_SRCS := hal/host/nvm.c hal/common/crc32.c hal/common/nvmfmt.c hal/common/format.c
HOSTSIM_BUS_SRCS := hal/common/vpin.c
NATIVE_SRCS := $(HOSTSIM_SRCS) $(VASCU_SRCS) $(MODEL_SRCS) $(filter-out $(FW_APP_SRCS),$(FIRMWARE_SRCS)) \
               $(HOSTSIM_HAL_SRCS) $(HOSTSIM_BUS_SRCS)

# Native targets: host-sim (HAL_HOST_CPPFLAGS) and the unit tests (sanitizers, TEST_CFLAGS).
$(eval $(call obj_rule,host-sim,$(CC),$(HOSTSIM_CFLAGS) $(HOSTSIM_USE_FLAGS) $(HAL_HOST_CPPFLAGS),Makefile $(HOSTSIM_PROFILE)))
$(eval $(call obj_rule,host-sim-gen,$(CC),$(HOSTSIM_CFLAGS) $(HOSTSIM_GEN_FLAGS) $(HAL_HOST_CPPFLAGS),Makefile))
$(eval $(call obj_rule,test,$(CC),$(HOST_CFLAGS) $(TEST_CFLAGS),Makefile))
HOSTSIM_OBJS := $(call objs,host-sim,$(NATIVE_SRCS))

$(BUILD)/host-sim: $(HOSTSIM_OBJS)
	@mkdir -p $(@D)
	$(CC) $(HOSTSIM_CFLAGS) -o $@ $^ $(HOST_LDLIBS)

# The profile: the instrumented build (build/obj/host-sim-gen/) runs scenario (c) as make bench
# times it and a programme run on the programme's physics (Polach, own contact, multi-rate
# step, recovery on: the step's other copy); each object's counts (.gcda, beside it) then go
# beside host-sim's object of the same source, where -fprofile-use reads them. Any source
# change rebuilds the instrumented build, reruns the training and recompiles host-sim.
HOSTSIM_TRAIN := host-sim/scenarios/c_emergency_low_adhesion_wsp.wsp \
                 host-sim/scenarios/programme/02a_low_006_200_emergency.wsp
$(BUILD)/host-sim-gen: $(call objs,host-sim-gen,$(NATIVE_SRCS))
	@mkdir -p $(@D)
	$(CC) $(HOSTSIM_CFLAGS) $(HOSTSIM_GEN_FLAGS) -o $@ $^ $(HOST_LDLIBS)

$(BUILD)/obj/host-sim/profile.stamp: $(BUILD)/host-sim-gen $(HOSTSIM_TRAIN)
	@mkdir -p $(@D)
	@find $(BUILD)/obj/host-sim-gen -name '*.gcda' -delete
	$(BUILD)/host-sim-gen $(word 1,$(HOSTSIM_TRAIN)) --set sim.dt=1e-4 > /dev/null
	$(BUILD)/host-sim-gen $(word 1,$(HOSTSIM_TRAIN)) --csv $(BUILD)/obj/host-sim-gen/train.csv \
	  --telemetry $(BUILD)/obj/host-sim-gen/train.tlm > /dev/null
	$(BUILD)/host-sim-gen $(word 2,$(HOSTSIM_TRAIN)) --set adhesion.recovery=1 \
	  --set sim.t_end=10 > /dev/null
	@find $(BUILD)/obj/host-sim -name '*.gcda' -delete
	@cd $(BUILD)/obj/host-sim-gen && find . -name '*.gcda' | while read -r f; do \
	  mkdir -p "../host-sim/$${f%/*}" && cp "$$f" "../host-sim/$$f" || exit 1; done
	@touch $@

# ---- unit tests: one binary per module, each listing exactly the production files it links
include tests/tests.mk
-include tests/integration.mk
-include tests/console.mk
include host-sim/fmu/fmu.mk

UNIT_BINS := $(addprefix $(BUILD)/tests/,$(UNIT_TESTS))

# The objects of unit test $(1): its own and those of the production files it lists.
unit_objs = $(call objs,test,tests/$(1).c $($(1)_SRCS))

$(BUILD)/tests/%: $$(call unit_objs,$$*) tests/tests.mk
	@mkdir -p $(@D)
	$(CC) $(HOST_CFLAGS) $(TEST_CFLAGS) -o $@ $(call unit_objs,$*) $(HOST_LDLIBS)

.PHONY: unit-build
unit-build: $(UNIT_BINS)

unit-test: $(UNIT_BINS)
	@fail=0; for t in $(UNIT_BINS); do $$t || fail=1; done; exit $$fail

# ---- set-up: the Debian packages the native build and tests need ---------------------
HOST_DEPS := gcc make python3 $(if $(findstring clang,$(CC)),clang)
# make test also cross-builds for the Cortex-M4F and runs the images under QEMU.
TEST_DEPS := $(HOST_DEPS) gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm
deps:
	@sh tools/setup-deps.sh $(HOST_DEPS)
test-deps:
	@sh tools/setup-deps.sh $(TEST_DEPS)

# ---- the seed's scenarios --------------------------------------------------------------
SCENARIOS := host-sim/scenarios
RUN_SCENARIOS := $(SCENARIOS)/b_emergency_low_adhesion.wsp $(SCENARIOS)/c_emergency_low_adhesion_wsp.wsp

run: deps $(BUILD)/host-sim
	@mkdir -p $(BUILD)/run
	@for s in $(RUN_SCENARIOS); do n=$$(basename $$s .wsp); echo "== $$n"; \
	  $(BUILD)/host-sim $$s > $(BUILD)/run/$$n.txt || exit 1; cat $(BUILD)/run/$$n.txt; echo; done
	@$(PYTHON) tools/summary_table.py $(foreach s,$(RUN_SCENARIOS),$(BUILD)/run/$(basename $(notdir $(s))).txt)

# ---- the type-test programme: host-sim/scenarios/programme/ against the virtual ASCU ---------
# make report: every scenario against the unit under test, each defective wsp.variant and
# wsp off, with the ideal-brake and clean-rail twins, on every core (GNU parallel) ->
# build/report/index.html (the matrix first) and results.csv (tools/programme.py, reference in
# tools/README.md; `programme.py bench` runs it over the serial link).
.PHONY: report programme-test programme-qemu-test
REPORT_DEPS := parallel gnuplot-nox
report: deps $(BUILD)/host-sim
	@sh tools/setup-deps.sh $(REPORT_DEPS)
	@rm -rf $(BUILD)/report
	$(PYTHON) tools/programme.py run --out $(BUILD)/report

TEST_TARGETS += programme-test
programme-test: $(BUILD)/host-sim
	@sh tools/setup-deps.sh $(REPORT_DEPS)
	$(PYTHON) tests/test_programme.py

# The same programme over the serial link against the QEMU firmware image (about 2 min).
programme-qemu-test: test-deps $(BUILD)/host-sim $(QEMU_DIR)/wsp-plant.elf
	@sh tools/setup-deps.sh $(REPORT_DEPS)
	$(PYTHON) tests/test_programme_qemu.py

# The documentation: every README's links resolve, the commands it shows exist.
TEST_TARGETS += docs-test
.PHONY: docs-test
docs-test:
	$(PYTHON) tests/test_docs.py

integration-test: $(BUILD)/host-sim
	$(PYTHON) tests/test_scenarios.py
	$(PYTHON) tests/test_seed_ref.py
	$(PYTHON) tests/test_slow_div.py
	$(PYTHON) tests/test_ideal.py
	$(PYTHON) tests/test_bench.py
	$(PYTHON) tests/test_refusals.py
	$(PYTHON) tests/test_tools.py

# Native real-time factor (BENCH_AGAINST=OTHER_HOST_SIM: run for run beside another build),
# then the firmware's exact instruction counts under QEMU.
# Only the figures on stdout: the builds it needs go to build/bench-build.log (shown if one
# fails), progress goes to stderr.
bench: test-deps
	@mkdir -p $(BUILD)
	@$(MAKE) --no-print-directory -s $(BUILD)/host-sim $(QEMU_DIR)/wsp-plant.elf \
	  $(QEMU_DIR)/wsp-plant-prof.elf $(BUILD)/fw/wsp-plant.elf > $(BUILD)/bench-build.log 2>&1 || \
	  { cat $(BUILD)/bench-build.log; exit 1; }
	@$(PYTHON) tools/bench.py $(BUILD)/host-sim $(if $(BENCH_AGAINST),--against $(BENCH_AGAINST))
	@$(MAKE) --no-print-directory -s bench-fw
	@$(MAKE) --no-print-directory -s console-bench

# Every image and binary make test builds: touching a header rebuilds exactly the objects whose
# source includes it (tests/test_deps.py, against its own reading of the #include lines).
DEPS_GOALS = $(BUILD)/host-sim $(UNIT_BINS) $(QEMU_UNIT_ELFS) $(QEMU_DIR)/wsp-plant.elf \
             $(QEMU_DIR)/host-sim.elf $(QEMU_DIR)/selftest.elf $(FW_ELF) $(HAL_TEST_NATIVE_BINS) \
             $(HAL_TEST_QEMU_ELFS) $(PULSE_QEMU_ELF) $(CLOCK_QEMU_ELF) $(HAL_HOST_OBJS)
.PHONY: deps-test
deps-test: $$(DEPS_GOALS)
	$(PYTHON) tests/test_deps.py --make "$(MAKE)" $(DEPS_GOALS)

# Fragments add their own test targets to TEST_TARGETS (tests/integration.mk, hal/*/family.mk).
TEST_TARGETS += unit-test integration-test hal-test qemu-selftest qemu-unit deps-test
# Every suite runs (make -k); tests/summary.py ends the output with one line `N passed, M
# failed` over all of them and exits non-zero on any failure.
test: test-deps
	@$(PYTHON) tests/summary.py $(MAKE) --no-print-directory -k $(TEST_TARGETS)


clean:
	rm -rf $(BUILD)

# What each object included when it was last compiled (none yet: it is built anyway).
-include $(shell find $(BUILD)/obj -name '*.d' 2>/dev/null)
# Objects are kept (never removed as intermediates: .PRECIOUS in obj_rule), so the next build
# recompiles only what changed. Not `.SECONDARY:` without prerequisites: that makes every
# file secondary, and a missing secondary file (another board's stamp, its objects) does not
# make the image that needs it out of date (`make fw BOARD=X` after another board kept the
# other board's image; make board-test's hal/tests/test_board_switch.py).
