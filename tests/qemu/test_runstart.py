#!/usr/bin/env python3
"""make runstart-test: drive-line edges that arrive asynchronously to the step, under QEMU
-icount (python3 stdlib).

The QEMU platform's line source (`selftest drive MASK HIGH_NS LOW_NS`, hal/hal_linesrc.h)
toggles drive lines on TIM2's emulated time whatever the firmware is doing, and services each
edge where the board's capture interrupt would first run after it (a critical section's entry
or exit, a read of the capture queue), stamped with its own time against the epoch in force
then. So edges arrive between runs, inside `run`'s start and while the step drains, as a real
unit's do. Under -icount shift=0,align=off,sleep=off every figure is an exact count.

1. Run start. Line 0 (valve 1's hold coil) chopped 4 us high, 2 us low (a held coil with
   PWM holding current: the valve decoder shows HOLD), on across RUNS runs of 10 ms. In every
   run: no drive-line event stamped more than two steps ahead of the model (events_ahead=0:
   a stale epoch or a stamp from before the latch wrapped to about 2^64 would be), none taken
   a step or more late (capture_late=0), and valve 1 shows HOLD in every telemetry line from
   1 ms on (t_on is 0.1 ms). Over the runs the source's edges did land in the run start's
   masked section (`clamped` > 0: made before the new epoch, serviced after it), so edges
   did arrive while the queue was flushed, the levels sampled and the epoch latched.
2. A chattering line on every input (all 8 lines toggling every CHATTER_NS: 40 edges per us)
   for half of a 0.1 s run: the step stays bounded (its worst step by TIM2 within
   CHATTER_STEP_BUDGET instructions, no overrun, no lost period), the run goes on to its end
   without a reset, the capture queue's limits were reached (capture_masked, capture_deferred)
   and every edge is accounted for: the source's edges = serviced + folded (made while the
   line's capture was off), serviced + capture_masked = capture_events + capture_dropped
   (each masked stretch ends with one event carrying the line's level, hal_capture.h), and
   the valve states at the end match the lines' last level. Then a whole run with every line
   toggling every 1 ns: still bounded. `selftest drive` refuses what it cannot do.
"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
import bench_fw  # noqa: E402  (FwLink, kv, parse_telemetry)
from test_realtime import check, expect, run_parts  # noqa: E402  (the QEMU tests' reporting)

RUNS = 8
HOLD_HIGH_NS, HOLD_LOW_NS = 4000, 2000   # 33 edges a step: fewer than the step takes (64)
CHATTER_NS = 200
# The worst step with every line chattering: 41,473 instructions when written (64 events
# taken, the source's own servicing included); one step period is 100,000. A drain that
# chased the edges would have no bound.
CHATTER_STEP_BUDGET = 60000
def tlm_fields(line):
    t = bench_fw.parse_telemetry(line)
    return t[1] if t else None


def test_run_start(a):
    print("== run start (icount): valve 1's hold line chopped across %d runs" % RUNS)
    link = bench_fw.FwLink(a.fw_elf, qemu=a.qemu, icount=True)
    try:
        check(link.wait_ready(30) is not None, "ready line")
        for line in ("set wsp off", "set sim.t_end 0.01", "stream 1000"):
            expect(link, line, "OK")
        expect(link, "selftest drive 1 %d %d" % (HOLD_HIGH_NS, HOLD_LOW_NS), "OK selftest drive")
        for k in range(RUNS):
            link.telemetry.clear()
            expect(link, "run", "OK run")
            fin = link.wait_finished(60)
            st = bench_fw.kv(expect(link, "status", "OK state=finished"))
            cpu = bench_fw.kv(expect(link, "cpu", "OK cpu"))
            rows = [f for f in map(tlm_fields, link.telemetry) if f]
            letters = "".join(f[-2][0] for f in rows)
            held = all(f[-2][0] == "H" for f in rows if int(f[2]) >= 1000)
            check(fin is not None and len(rows) >= 10 and held,
                  "run %d: valve 1 shows HOLD from 1 ms on: %s" % (k, letters))
            check(st.get("events_ahead") == "0" and cpu.get("events_ahead") == "0",
                  "run %d: no event stamped over 2 steps ahead of the model (events_ahead=%s)"
                  % (k, st.get("events_ahead")))
            check(cpu.get("capture_late") == "0" and cpu.get("capture_deferred") == "0",
                  "run %d: every event taken in the step after its own (late=%s, deferred=%s)"
                  % (k, cpu.get("capture_late"), cpu.get("capture_deferred")))
        src = bench_fw.kv(expect(link, "selftest drive", "OK selftest drive"))
        check(int(src.get("clamped", "0")) > 0,
              "coverage: the source's edges reached the run start's masked section: %s made "
              "before the epoch they were stamped against, at tick 0 (of %s serviced)" %
              (src.get("clamped"), src.get("serviced")))
    finally:
        link.close()


def test_chatter(a):
    print("== a chattering line on every input (icount): 8 lines toggling every %d ns" %
          CHATTER_NS)
    link = bench_fw.FwLink(a.fw_elf, qemu=a.qemu, icount=True)
    try:
        check(link.wait_ready(30) is not None, "ready line")
        for bad, code in (("0 1 1", "ERR 04"), ("256 1 1", "ERR 04"), ("1 0 1", "ERR 04"),
                          ("1 1 1000000001", "ERR 04"), ("x 1 1", "ERR 03"), ("1 1", "ERR 06"),
                          ("of", "ERR 06")):
            expect(link, "selftest drive " + bad, code)
        for line in ("set wsp off", "set sim.t_end 0.1", "stream 100"):
            expect(link, line, "OK")
        expect(link, "run", "OK run")
        expect(link, "selftest drive 255 %d %d" % (CHATTER_NS, CHATTER_NS), "OK selftest drive")
        half = link.wait_for(lambda l: int((tlm_fields(l) or [0, 0, -1])[2]) >= 50000, 60)
        check(half is not None, "the run reaches t = 50 ms with the lines chattering")
        src = bench_fw.kv(expect(link, "selftest drive off", "OK selftest drive"))
        fin = link.wait_finished(60)
        st = bench_fw.kv(expect(link, "status", "OK state=finished"))
        cpu = bench_fw.kv(expect(link, "cpu", "OK cpu"))
        n = {k: int(cpu.get(k, "-1")) for k in ("steps", "max", "period", "capture_events",
                                                  "capture_dropped", "capture_masked",
                                                  "capture_deferred", "overruns", "slips")}
        s = {k: int(src.get(k, "-1")) for k in ("edges", "serviced", "folded", "level")}
        check(fin is not None and st.get("t") == "0.09999999" and n["steps"] == 1000,
              "the run went on to its end: t=%s, %d steps" % (st.get("t"), n["steps"]))
        check(0 < n["max"] <= CHATTER_STEP_BUDGET and n["overruns"] == 0 and n["slips"] == 0,
              "the worst step %d instructions (TIM2): within %d; overruns %d, slips %d" %
              (n["max"], CHATTER_STEP_BUDGET, n["overruns"], n["slips"]))
        check(st.get("events_ahead") == "0" and cpu.get("capture_late") == "0",
              "no event stamped ahead of the model or taken a step late (events_ahead=%s, "
              "capture_late=%s)" % (st.get("events_ahead"), cpu.get("capture_late")))
        check(n["capture_masked"] > 0 and n["capture_deferred"] > 0,
              "more edges than the queue and the step take: lines turned off %d times, "
              "%d steps left events for the next" % (n["capture_masked"], n["capture_deferred"]))
        check(s["edges"] > 0 and s["edges"] == s["serviced"] + s["folded"],
              "the source's %d edges = %d serviced + %d folded (capture off)" %
              (s["edges"], s["serviced"], s["folded"]))
        check(s["serviced"] + n["capture_masked"] == n["capture_events"] + n["capture_dropped"],
              "every serviced edge counted: serviced %d + masked %d = events taken %d + "
              "capture_dropped %d" % (s["serviced"], n["capture_masked"], n["capture_events"],
                                      n["capture_dropped"]))
        last = tlm_fields(fin) if fin else None
        want = "VV" if s["level"] == 255 else "FF"
        check(last is not None and last[-2][:2] == want,
              "the valves at the end follow the lines' last level %d: %s" %
              (s["level"], last[-2] if last else None))
        # Edges 1 ns apart, far more than anything can service one by one: the lines' capture
        # goes off at once and the source folds the rest, so the firmware stays responsive.
        expect(link, "selftest drive 255 1 1", "OK selftest drive")
        expect(link, "status", "OK state=finished")
        expect(link, "run", "OK run")
        fin = link.wait_finished(60)
        st = bench_fw.kv(expect(link, "status", "OK state=finished"))
        cpu = bench_fw.kv(expect(link, "cpu", "OK cpu"))
        check(fin is not None and cpu.get("steps") == "1000" and cpu.get("slips") == "0" and
              int(cpu.get("max", "0")) <= CHATTER_STEP_BUDGET,
              "a run with every line toggling every 1 ns: %s steps, worst %s instructions, "
              "slips %s" % (cpu.get("steps"), cpu.get("max"), cpu.get("slips")))
        expect(link, "selftest drive off", "OK selftest drive mask=0")
        check(sum(1 for l in link.transcript if l.startswith("wsp-plant ready")) == 1,
              "no reset (one ready line)")
    finally:
        link.close()


if __name__ == "__main__":
    sys.exit(run_parts("runstart-test", (test_run_start, test_chatter)))
