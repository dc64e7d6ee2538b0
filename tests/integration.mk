# Serial-link integration tests and the command-language fuzzer (included by the Makefile).
#   make serial-test   host-sim --serve (pty, tcp, stdio) driven by tools/wsp_client.py,
#                      socat and a raw pty: tests/test_serial.py (part of make test)
#   make flood-test    the firmware image under QEMU: 10000 commands sent without reading,
#                      every reply whole and counted, OK run before telemetry
#                      (tests/qemu/test_flood.py, part of make test)
#   make linkload-test the firmware image under QEMU -icount with the link full: the FINISHED
#                      line at stream 500, refused timed events' lines arrived or counted,
#                      OK run first on a slow CPU, params answered whole while refused
#                      events take room (tests/qemu/test_linkload.py, part of make test)
#   make fuzz          build tests/fuzz_cmd.c with clang's libFuzzer and run it for
#                      FUZZ_SECONDS (default 600); seed corpus tests/fuzz_corpus/, new
#                      inputs and the log in build/fuzz/ (not part of make test)
.PHONY: serial-test flood-test linkload-test fuzz

TEST_TARGETS += serial-test flood-test linkload-test

SERIAL_TEST_DEPS := socat gnuplot-nox

serial-test: $(BUILD)/host-sim
	@sh tools/setup-deps.sh $(SERIAL_TEST_DEPS)
	$(PYTHON) tests/test_serial.py

flood-test: $(QEMU_DIR)/wsp-plant.elf
	$(PYTHON) tests/qemu/test_flood.py --qemu $(QEMU) --fw-elf $<

linkload-test: $(QEMU_DIR)/wsp-plant.elf
	$(PYTHON) tests/qemu/test_linkload.py --qemu $(QEMU) --fw-elf $<

FUZZ_SECONDS ?= 600
FUZZ_CC ?= clang
FUZZ_DIR := $(BUILD)/fuzz
FUZZ_SRCS := firmware/link/shell.c firmware/link/scenario.c $(sort $(CMD_CORE_SRCS) $(HOSTSIM_HAL_SRCS))
# The project's flags (float semantics, warnings) without -Werror: clang warns about other
# things than gcc, and a warning must not stop a fuzzing run.
# Objects in build/obj/fuzz/ (instrumented for the fuzzer: fuzzer-no-link), linked with
# libFuzzer's main.
FUZZ_CFLAGS := $(CSTD) -O1 -g $(FP_FLAGS) $(filter-out -Werror,$(WARN)) $(INC) \
               $(HAL_HOST_CPPFLAGS) -fsanitize=fuzzer-no-link,address,undefined \
               -fno-sanitize-recover=all -fno-omit-frame-pointer
$(eval $(call obj_rule,fuzz,$(FUZZ_CC),$(FUZZ_CFLAGS),tests/integration.mk | fuzz-cc))
FUZZ_OBJS := $(call objs,fuzz,tests/fuzz_cmd.c $(FUZZ_SRCS))

.PHONY: fuzz-cc
fuzz-cc:
	@sh tools/setup-deps.sh clang

$(FUZZ_DIR)/fuzz_cmd: $(FUZZ_OBJS)
	@mkdir -p $(@D)
	$(FUZZ_CC) -fsanitize=fuzzer,address,undefined -o $@ $(FUZZ_OBJS) -lm

# A libFuzzer dictionary: the command words and every parameter name (from the registry).
FUZZ_WORDS := set get run stop reset status params help version stream off fault clear save \
              load defaults track none open high low missing jitter teeth 1a 4b nan 1e9 -1 1e-4 \
              at
$(FUZZ_DIR)/cmd.dict: $(BUILD)/host-sim
	@mkdir -p $(@D)
	@{ for w in $(FUZZ_WORDS); do echo "\"$$w \""; done; \
	   $(BUILD)/host-sim --params | awk '{print "\"" $$1 " \""}'; \
	   printf '"# "\n"\\x0a"\n"\\x0d"\n"\\x0d\\x0a"\n'; } > $@

# New corpus entries go to build/fuzz/corpus (the first directory); the committed seeds are
# only read. Exit status: libFuzzer's (non-zero when it found a crash; the input is saved as
# build/fuzz/crash-*).
fuzz: $(FUZZ_DIR)/fuzz_cmd $(FUZZ_DIR)/cmd.dict
	@mkdir -p $(FUZZ_DIR)/corpus
	@echo "fuzz: running $(FUZZ_SECONDS) s, log in $(FUZZ_DIR)/fuzz.log"
	@cd $(FUZZ_DIR) && ./fuzz_cmd -max_total_time=$(FUZZ_SECONDS) -print_final_stats=1 \
	  -timeout=10 -rss_limit_mb=2048 -dict=cmd.dict corpus $(CURDIR)/tests/fuzz_corpus \
	  > fuzz.log 2>&1; rc=$$?; \
	  grep -E "^stat::|^SUMMARY|^==[0-9]+==ERROR|^fuzz_cmd:|Done [0-9]+ runs" fuzz.log; \
	  execs=$$(sed -n 's/^stat::number_of_executed_units: *//p' fuzz.log); \
	  echo "fuzz: $${execs:-?} executions in $(FUZZ_SECONDS) s, exit $$rc$$( [ $$rc -eq 0 ] && echo ', nothing found')"; \
	  exit $$rc
