# Unit test table: each test binary tests/<name>.c links exactly the sources listed here.
# The same table is cross-built for QEMU by hal/qemu/family.mk.
UNIT_TESTS :=

UNIT_TESTS += test_tooth
test_tooth_SRCS := firmware/tooth.c

UNIT_TESTS += test_valve
test_valve_SRCS := firmware/valve.c

UNIT_TESTS += test_fmath
test_fmath_SRCS := model/fmath.c

UNIT_TESTS += test_contact
test_contact_SRCS := model/contact.c model/fmath.c

UNIT_TESTS += test_brake
test_brake_SRCS := model/brake.c model/hanvit200.c model/contact.c model/fmath.c

UNIT_TESTS += test_plant
test_plant_SRCS := model/plant.c model/brake.c model/contact.c model/fmath.c model/hanvit200.c

UNIT_TESTS += test_cmd
test_cmd_SRCS := firmware/cmd.c firmware/config.c firmware/sim.c firmware/stats.c firmware/telemetry.c \
                 firmware/scenario.c firmware/tooth.c firmware/valve.c model/plant.c model/adhesion.c \
                 model/brake.c model/contact.c model/fmath.c \
                 model/hanvit200.c $(HOSTSIM_HAL_SRCS)

# Serial link: line assembly in front of the command language, telemetry lines.
# The NVM is a stub inside each test (the host HAL's file store does not fit QEMU's RAM).
CMD_CORE_SRCS := firmware/cmd.c firmware/config.c firmware/sim.c firmware/stats.c \
                 firmware/telemetry.c firmware/tooth.c firmware/valve.c model/plant.c model/adhesion.c \
                 model/brake.c model/contact.c model/fmath.c model/hanvit200.c

# The virtual ASCU against scripted wheels.
UNIT_TESTS += test_vascu
test_vascu_SRCS := host-sim/vascu.c

UNIT_TESTS += test_lineout
test_lineout_SRCS := firmware/lineout.c

UNIT_TESTS += test_shell
test_shell_SRCS := firmware/shell.c $(CMD_CORE_SRCS)

UNIT_TESTS += test_telemetry
test_telemetry_SRCS := firmware/telemetry.c firmware/sim.c firmware/config.c firmware/stats.c \
                       firmware/tooth.c firmware/valve.c model/plant.c model/adhesion.c model/brake.c \
                       model/contact.c model/fmath.c model/hanvit200.c

UNIT_TESTS += test_loopcheck
test_loopcheck_SRCS := firmware/loopcheck.c

UNIT_TESTS += test_adhesion
test_adhesion_SRCS := model/adhesion.c model/hanvit200.c model/contact.c model/fmath.c
