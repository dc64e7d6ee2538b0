# Unit test table: each test binary tests/<name>.c links exactly the sources listed here.
# The same table is cross-built for QEMU by hal/qemu/family.mk.
UNIT_TESTS :=

UNIT_TESTS += test_tooth
test_tooth_SRCS := firmware/signal/tooth.c

UNIT_TESTS += test_valve
test_valve_SRCS := firmware/signal/valve.c

UNIT_TESTS += test_fmath
test_fmath_SRCS := model/fmath.c

UNIT_TESTS += test_contact
test_contact_SRCS := model/contact.c model/fmath.c

UNIT_TESTS += test_brake
test_brake_SRCS := model/brake.c model/hanvit200.c model/contact.c model/fmath.c

UNIT_TESTS += test_plant
test_plant_SRCS := model/plant.c model/brake.c model/contact.c model/fmath.c model/hanvit200.c

UNIT_TESTS += test_cmd
test_cmd_SRCS := firmware/link/cmd.c firmware/emu/config.c firmware/emu/store.c firmware/emu/sim.c firmware/emu/stats.c firmware/link/telemetry.c \
                 firmware/link/scenario.c firmware/signal/tooth.c firmware/signal/valve.c model/plant.c model/adhesion.c \
                 model/brake.c model/contact.c model/fmath.c \
                 model/hanvit200.c $(HOSTSIM_HAL_SRCS)

# Serial link: line assembly in front of the command language, telemetry lines.
# The NVM behind save/load (firmware/emu/store.c) is a stub inside the test (the host HAL's
# file store does not fit QEMU's RAM); telemetry links the registry without the store.
CMD_CORE_SRCS := firmware/link/cmd.c firmware/emu/config.c firmware/emu/store.c firmware/emu/sim.c firmware/emu/stats.c \
                 firmware/link/telemetry.c firmware/signal/tooth.c firmware/signal/valve.c model/plant.c model/adhesion.c \
                 model/brake.c model/contact.c model/fmath.c model/hanvit200.c hal/common/format.c

# The virtual ASCU against scripted wheels.
UNIT_TESTS += test_vascu
test_vascu_SRCS := firmware/vascu/vascu.c

UNIT_TESTS += test_lineout
test_lineout_SRCS := firmware/link/lineout.c

UNIT_TESTS += test_shell
test_shell_SRCS := firmware/link/shell.c $(CMD_CORE_SRCS)

UNIT_TESTS += test_telemetry
test_telemetry_SRCS := firmware/link/telemetry.c firmware/emu/sim.c firmware/emu/config.c firmware/emu/stats.c \
                       firmware/signal/tooth.c firmware/signal/valve.c model/plant.c model/adhesion.c model/brake.c \
                       model/contact.c model/fmath.c model/hanvit200.c hal/common/format.c

UNIT_TESTS += test_loopcheck
test_loopcheck_SRCS := firmware/app/loopcheck.c

UNIT_TESTS += test_adhesion
test_adhesion_SRCS := model/adhesion.c model/hanvit200.c model/contact.c model/fmath.c

# The virtual bench (the QEMU image's and host-sim's) on the virtual pin bus.
UNIT_TESTS += test_vbench
test_vbench_SRCS := firmware/vascu/bench.c firmware/vascu/vascu.c hal/common/vpin.c

# The step's drive-line input (pins_in) on the virtual pin bus, into the sim's valve decoder.
UNIT_TESTS += test_pins
test_pins_SRCS := firmware/emu/pins.c firmware/emu/sim.c firmware/emu/config.c \
                  firmware/emu/stats.c firmware/signal/tooth.c firmware/signal/valve.c \
                  model/plant.c model/adhesion.c model/brake.c model/contact.c model/fmath.c \
                  model/hanvit200.c hal/common/format.c firmware/vascu/bench.c \
                  firmware/vascu/vascu.c hal/common/vpin.c

# The step guard's speed ranges on the target (natively and under QEMU: the M4's halfword test).
UNIT_TESTS += test_guard
test_guard_SRCS := firmware/emu/sim.c firmware/emu/config.c firmware/emu/stats.c \
                   firmware/signal/tooth.c firmware/signal/valve.c model/plant.c model/adhesion.c \
                   model/brake.c model/contact.c model/fmath.c model/hanvit200.c hal/common/format.c

# Every parameter at its limits (tests/test_limits.c): native only (about 10^6 model steps, too
# many for QEMU), with UBSan's float-cast-overflow on top of the sanitizers (GCC's
# -fsanitize=undefined leaves it out): a float-to-int overflow anywhere fails the run.
test_limits_SRCS := firmware/emu/config.c firmware/emu/sim.c firmware/emu/stats.c firmware/link/telemetry.c \
                    firmware/signal/tooth.c firmware/signal/valve.c model/plant.c model/adhesion.c \
                    model/brake.c model/contact.c model/fmath.c model/hanvit200.c hal/common/format.c
LIMITS_CFLAGS = $(HOST_CFLAGS) $(TEST_CFLAGS) -fsanitize=float-cast-overflow
$(eval $(call obj_rule,limits,$(CC),$(LIMITS_CFLAGS),tests/tests.mk))
LIMITS_OBJS := $(call objs,limits,tests/test_limits.c $(test_limits_SRCS))
$(BUILD)/tests-native/test_limits: $(LIMITS_OBJS)
	@mkdir -p $(@D)
	$(CC) $(LIMITS_CFLAGS) -o $@ $(LIMITS_OBJS) $(HOST_LDLIBS)
.PHONY: limits-test
TEST_TARGETS += limits-test
limits-test: $(BUILD)/tests-native/test_limits
	$<

# The step guard on a NaN or inf put into each state value, and the valves' statistics
# (tests/test_sim.c): native, under ASan and UBSan but for signed overflow, since the plant's
# float-to-int of an infinite speed is the target's (the M4F's VCVT saturates; on x86 it gives
# INT_MIN, and the floor's decrement after it overflows) before the guard ends the step.
test_sim_SRCS := firmware/emu/sim.c firmware/emu/config.c firmware/emu/stats.c firmware/signal/tooth.c \
                 firmware/signal/valve.c model/plant.c model/adhesion.c model/brake.c model/contact.c \
                 model/fmath.c model/hanvit200.c hal/common/format.c
SIMTEST_CFLAGS = $(HOST_CFLAGS) $(TEST_CFLAGS) -fno-sanitize=signed-integer-overflow
$(eval $(call obj_rule,simtest,$(CC),$(SIMTEST_CFLAGS),tests/tests.mk))
SIMTEST_OBJS := $(call objs,simtest,tests/test_sim.c $(test_sim_SRCS))
$(BUILD)/tests-native/test_sim: $(SIMTEST_OBJS)
	@mkdir -p $(@D)
	$(CC) $(SIMTEST_CFLAGS) -o $@ $(SIMTEST_OBJS) $(HOST_LDLIBS)
.PHONY: sim-test
TEST_TARGETS += sim-test
sim-test: $(BUILD)/tests-native/test_sim
	$<

# Polach's law against CONTACT's curves for Polach's Eurosprinter case (tests/test_polach_published.c).
UNIT_TESTS += test_polach_published
test_polach_published_SRCS := model/contact.c model/fmath.c
