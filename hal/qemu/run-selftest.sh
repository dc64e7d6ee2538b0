#!/bin/sh
# Run the QEMU HAL selftest (hal/qemu/selftest.c) in its five modes and check each outcome.
# usage: QEMU_UART_CMD=... QEMU_TEST_CMD=... TIMEOUT=s run-selftest.sh selftest.elf logdir
#   QEMU_UART_CMD  qemu command line with USART2 on stdio (make passes the notes' flags)
#   QEMU_TEST_CMD  qemu command line for runs that do not use the UART (-nographic)
# Logs of every run are kept in logdir (semihosting console = QEMU's stderr).
set -u
elf=$1
logs=$2
timeout=${TIMEOUT:-60}
mkdir -p "$logs"
failures=0

report() { # name expected actual detail
    if [ "$2" = "$3" ]; then
        echo "qemu-selftest: $1: ok (exit $3)$4"
    else
        echo "qemu-selftest: $1: FAILED (exit $3, expected $2)$4; log: $logs/$1.err"
        sed 's/^/    /' "$logs/$1.err"
        failures=$((failures + 1))
    fi
}

grep_or_fail() { # name file pattern
    if ! grep -q "$3" "$2"; then
        echo "qemu-selftest: $1: missing \"$3\" in $2"
        failures=$((failures + 1))
    fi
}

# 1. Everything, with the UART echo: QEMU reads stdin from a FIFO that this script writes
#    once the firmware says it is ready (bytes sent before the USART is enabled are lost).
fifo="$logs/uart.fifo"
rm -f "$fifo"
mkfifo "$fifo"
# shellcheck disable=SC2086
timeout "$timeout" $QEMU_UART_CMD -kernel "$elf" -append all <"$fifo" \
    >"$logs/all.out" 2>"$logs/all.err" &
qpid=$!
exec 3>"$fifo"
i=0
while ! grep -q "SELFTEST READY" "$logs/all.out" 2>/dev/null; do
    i=$((i + 1))
    if [ $i -gt $((timeout * 20)) ] || ! kill -0 $qpid 2>/dev/null; then
        break
    fi
    sleep 0.05
done
printf 'ping 12345\r' >&3
wait $qpid
rc=$?
exec 3>&-
rm -f "$fifo"
report all 0 $rc ""
grep_or_fail all "$logs/all.out" "ECHO:ping 12345"
grep_or_fail all "$logs/all.err" "after reset"
grep -E "^  (rate [0-9]|spin|clock bring-up)|passed," "$logs/all.err" | sed 's/^/    /'

# 2. Deliberate UsageFault: the handler reports and exits HAL_FAULT_EXIT_BASE + 6.
# shellcheck disable=SC2086
timeout "$timeout" $QEMU_TEST_CMD -kernel "$elf" -append fault </dev/null \
    >"$logs/fault.out" 2>"$logs/fault.err"
rc=$?
report fault 70 $rc ": $(grep FAULT "$logs/fault.err")"
grep_or_fail fault "$logs/fault.err" "FAULT UsageFault vector=0x00000006"
grep_or_fail fault "$logs/fault.err" "cfsr=0x00010000"

# 3. Division by zero trapped (CCR.DIV_0_TRP): UsageFault with DIVBYZERO (CFSR bit 25).
# shellcheck disable=SC2086
timeout "$timeout" $QEMU_TEST_CMD -kernel "$elf" -append div0 </dev/null \
    >"$logs/div0.out" 2>"$logs/div0.err"
rc=$?
report div0 70 $rc ": $(grep FAULT "$logs/div0.err")"
grep_or_fail div0 "$logs/div0.err" "cfsr=0x02000000"

# 4. UsageFault with the board's policy (reset): the record must survive the reset.
# shellcheck disable=SC2086
timeout "$timeout" $QEMU_TEST_CMD -kernel "$elf" -append fault-reset </dev/null \
    >"$logs/fault-reset.out" 2>"$logs/fault-reset.err"
rc=$?
report fault-reset 0 $rc ""
grep -E "^  pc" "$logs/fault-reset.err" | sed 's/^/    /'

# 5. Exit status passes through semihosting SYS_EXIT_EXTENDED.
# shellcheck disable=SC2086
timeout "$timeout" $QEMU_TEST_CMD -kernel "$elf" -append exit=42 </dev/null \
    >"$logs/exit.out" 2>"$logs/exit.err"
rc=$?
report exit=42 42 $rc ""

if [ $failures -ne 0 ]; then
    echo "qemu-selftest: $failures failure(s)"
    exit 1
fi
echo "qemu-selftest: all runs passed"
