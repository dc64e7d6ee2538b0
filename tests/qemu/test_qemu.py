#!/usr/bin/env python3
"""make qemu-test: the QEMU integration tests (python3 stdlib, qemu-system-arm 7.2).

1. host-sim bit-identical: the batch runner host-sim/main.c cross-built for the Cortex-M4F
   (build/qemu/host-sim.elf, newlib rdimon: files and argv through semihosting) and the native
   build/host-sim run scenarios (a), (b), (c) with --telemetry: the telemetry files must be
   byte-identical and the summaries identical except wall_time_s and realtime_factor.
2. UART conversation with the firmware image (build/qemu/wsp-plant.elf), as a user runs it
   (no icount): ready line, version, set/get, params, refused commands change nothing, a
   2.5 s run with the virtual ASCU and a stream (CRC and sequence of every telemetry line,
   the ASCU vents), status, cpu, save/defaults/load.
3. Boot report: a fault record and a stored configuration planted in RAM before boot
   (-device loader) are reported and loaded.
4. Firmware against host-sim: scenarios (a), (b), (c) (the virtual ASCU on the pins: both run
   the same pin path, pulse latency, capture queue and stamps) and tests/qemu/track_patch.wsp
   (a track profile with adhesion recovery) sent over the UART to the firmware under -icount,
   two images at a time; its telemetry stream (with each axle's mu) must equal host-sim's
   --telemetry file line for line, both from the state at t = 0 with seq 0.
5. Instruction counts under -icount are exact: two runs of scenario (c) (3 s) give the same
   per-step counts (sum, max and where) and the same telemetry.
6. Watchdog (the QEMU platform counts it down in emulated time): 5 s idle and a 2 s run of
   scenario (c) under -icount without a reset; `selftest watchdog` stops the kicks and the
   image resets within the 500 ms period, the boot report then says `# reset: watchdog`.
   The loss counters in status, cpu and the telemetry status; the longest masked stretches.
7. `selftest loop` over the virtual pin bus: every edge of every output back, 0 lost, timing
   error within 1 tick.
8. Overrun guard: under -icount shift=5 a 50 kHz step takes about 4 periods; the guard
   stops the run after 0.2 s of overrunning time (not steps), before the watchdog, with the
   FINISHED line, `state=finished` and a `# run stopped` line.
9. The outputs at stop, between runs and at run start (tests/qemu/test_pins.py).
"""
import argparse
import concurrent.futures
import os
import struct
import subprocess
import sys
import zlib

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
import bench_fw  # noqa: E402  (FwLink, parse_telemetry, run_scenario)
import test_pins  # noqa: E402

SCEN = "host-sim/scenarios/"
SCENARIOS = ["a_constant_6kN", "b_emergency_low_adhesion", "c_emergency_low_adhesion_wsp"]
TIMING_KEYS = ("wall_time_s", "realtime_factor")
counts = {"passed": 0, "failed": 0}


def check(cond, what):
    counts["passed" if cond else "failed"] += 1
    print(("ok   " if cond else "FAIL ") + what)
    return cond


def summary_dict(text):
    return dict(l.split("=", 1) for l in text.splitlines() if "=" in l)


def first_difference(a, b):
    for i, (x, y) in enumerate(zip(a, b)):
        if x != y:
            return "line %d:\n  native: %s\n  qemu:   %s" % (i + 1, x.rstrip(), y.rstrip())
    return "lengths %d vs %d lines" % (len(a), len(b))


# ---- 1 -------------------------------------------------------------------------------------
def test_hostsim_identical(a):
    print("== host-sim: native and QEMU bit-identical")
    procs = {}
    for s in SCENARIOS:
        tlm = os.path.join(a.out, "qemu_%s.tlm" % s)
        cmd = [a.qemu, "-M", "netduinoplus2", "-nographic", "-semihosting-config",
               "enable=on,target=native", "-kernel", a.hostsim_elf,
               "-append", "%s%s.wsp --telemetry %s" % (SCEN, s, tlm)]
        procs[s] = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                    stderr=subprocess.PIPE, text=True)
    for s in SCENARIOS:
        ntlm = os.path.join(a.out, "native_%s.tlm" % s)
        native = subprocess.run([a.native, SCEN + s + ".wsp", "--telemetry", ntlm],
                                capture_output=True, text=True, timeout=300)
        out, err = procs[s].communicate(timeout=300)
        check(native.returncode == 0 and procs[s].returncode == 0,
              "%s: both runs exit 0 (native %d, qemu %d) %s" %
              (s, native.returncode, procs[s].returncode, err.strip()))
        with open(ntlm) as f:
            nl = f.readlines()
        with open(os.path.join(a.out, "qemu_%s.tlm" % s)) as f:
            ql = f.readlines()
        same = nl == ql
        check(same and len(nl) > 100, "%s: telemetry byte-identical (%d lines)%s" %
              (s, len(nl), "" if same else ": " + first_difference(nl, ql)))
        ns, qs = summary_dict(native.stdout), summary_dict(out)
        for k in TIMING_KEYS:
            ns.pop(k, None)
            qs.pop(k, None)
        diff = sorted(k for k in set(ns) | set(qs) if ns.get(k) != qs.get(k))
        check(ns == qs and len(ns) > 20, "%s: summaries identical apart from %s (%d keys)%s" %
              (s, "/".join(TIMING_KEYS), len(ns),
               "" if not diff else ": " + ", ".join("%s %s vs %s" % (k, ns.get(k), qs.get(k))
                                                    for k in diff)))


# ---- 2 -------------------------------------------------------------------------------------
def expect(link, command, want, what=None):
    reply, _ = link.cmd(command)
    ok = reply is not None and (reply == want if not want.endswith("*") else
                                reply.startswith(want[:-1]))
    check(ok, "%s -> %s%s" % (what or command, want, "" if ok else " (got %r)" % reply))
    return reply


def check_stream(lines, period_us, what):
    parsed = [bench_fw.parse_telemetry(l) for l in lines]
    check(lines and all(p is not None for p in parsed),
          "%s: %d telemetry lines, every CRC right" % (what, len(lines)))
    parsed = [p for p in parsed if p]
    seqs = [p[0] for p in parsed]
    check(seqs == list(range(len(seqs))), "%s: sequence 0..%d without a gap" % (what, len(seqs) - 1))
    times = [int(p[1][2]) for p in parsed]
    steady = all(b - a == period_us for a, b in zip(times[:-1], times[1:-1]))
    check(times[0] == 0 and steady and times[-1] > times[-2],
          "%s: from t = 0, t_us advances %d us per line" % (what, period_us))
    return parsed


def test_conversation(a):
    print("== UART conversation with the firmware image (no icount)")
    link = bench_fw.FwLink(a.fw_elf, qemu=a.qemu)
    try:
        ready = link.wait_ready(30)
        check(ready == "wsp-plant ready 0.1.0 qemu", "ready line (%r)" % ready)
        check(any(l.startswith("# config: defaults") for l in link.info),
              "boot report: configuration defaults (nothing stored)")
        expect(link, "version", "OK wsp-plant 0.1.0")
        expect(link, "set train.v0 80", "OK train.v0 80")
        expect(link, "get train.v0", "OK train.v0 80 km/h")
        expect(link, "set axle1.mu 0.25", "OK axle1.mu 0.25")
        expect(link, "get axle1.mu", "OK axle1.mu 0.25 -")
        reply, before = link.cmd("params")
        check(reply == "OK params" and len(before) > 30, "params: %d parameters" % len(before))
        # Refused commands: each gets ERR with its code and changes nothing.
        for command, code in [("frobnicate", "01"), ("get no.such", "02"),
                              ("set train.v0 abc", "03"), ("set train.v0 nan", "03"),
                              ("set train.v0 1000", "04"), ("set train.v0", "06"),
                              ("stop now", "06"), ("x" * 200, "06"),
                              ("set train.v0 5\x01", "06"),
                              ("at 1 set train.v0 50", "05"), ("at 1 save", "01"),
                              ("at 1 set axle1.mu 2", "04"), ("at 1 fault 9a open", "03"),
                              ("at 1 fault 1a missing 0 1001", "04"), ("at 1 stream fast", "03")]:
            expect(link, command, "ERR %s *" % code, "refused %r" % command[:30])
        # Comment lines, as in scenario files: no reply (the next reply is the next command's).
        link.send("# a comment line of a scenario file, pasted: one two three four five six")
        link.send("   #indented")
        expect(link, "version", "OK wsp-plant 0.1.0", "comment lines answered with nothing")
        expect(link, "set sim.dt 1.5e-4", "OK sim.dt 0.00015")
        expect(link, "run", "ERR 04 *", "run with sim.dt 1.5e-4 (6666.7 Hz steps)")
        expect(link, "status", "OK state=idle *", "status after the refused run")
        expect(link, "set sim.dt 1e-4", "OK sim.dt 0.0001")
        reply, after = link.cmd("params")
        check(after == before, "params unchanged by the refused commands")
        # A short run with the virtual ASCU and a stream.
        for line in ["set brake.mode emergency", "set wsp ref", "set sim.t_end 2.5",
                     "stream 50"]:
            expect(link, line, "OK *")
        expect(link, "at 0.5 set axle1.mu 0.015", "OK at 0.5 set axle1.mu 0.015")
        reply, events = link.cmd("at")
        check(reply == "OK at 1" and events == ["at 0.5 set axle1.mu 0.015"],
              "at lists the timed event (%r %r)" % (reply, events))
        expect(link, "run", "OK run")
        expect(link, "status", "OK state=running *", "status during the run")
        expect(link, "set train.v0 50", "ERR 05 *", "non-live set refused while running")
        expect(link, "run", "ERR 07 *", "run while running")
        expect(link, "at clear", "ERR 05 *", "at clear while running")
        fin = link.wait_finished(120)
        check(fin is not None, "the run finishes (telemetry with FINISHED)")
        parsed = check_stream(link.telemetry, 20000, "stream 50 Hz")
        check(len(parsed) == 126, "126 lines for 2.5 s at 50 Hz, t = 0 included (%d)" %
              len(parsed))
        valves = [p[1][-2] for p in parsed]
        check(any(v[0] == "V" for v in valves[30:]),
              "the virtual ASCU vents valve 1 after axle 1 loses adhesion (%s)" %
              "".join(sorted(set(v[0] for v in valves))))
        # Without icount QEMU runs on the host's clock: on a loaded host steps are lost, the
        # pulses pause for those periods and the unit may dump on the pause, as a real unit
        # would. Such a run must say it is not real time; only a real-time run is judged.
        slipped = [i for i, p in enumerate(parsed) if p[2] & bench_fw.TLM_SLIP]
        if slipped and slipped[0] < 25:
            if not any(l.startswith("# run not in real time") for l in link.info):
                link.wait_for(lambda l: l.startswith("# run not in real time"), 10)
            check(parsed[-1][2] & bench_fw.TLM_SLIP and
                  any(l.startswith("# run not in real time") for l in link.info),
                  "steps lost before the drop (line %d): the run says it is not real time"
                  % slipped[0])
        else:
            check(all(v[0] == "F" for v in valves[:25]), "valve 1 fills before the drop")
        reply = expect(link, "status", "OK state=finished *", "status after the run")
        reply = expect(link, "cpu", "OK cpu *")
        cpu = bench_fw.kv(reply or "")
        check(cpu.get("steps") == "25000" and cpu.get("pulse_refused") == "0" and
              int(cpu.get("capture_events", "0")) > 0 and cpu.get("step_hz") == "10000",
              "cpu: 25000 steps at 10 kHz, no pulse refused, drive-line events from the "
              "virtual ASCU (%s)" % reply)
        n_tlm = len(link.telemetry)
        expect(link, "save", "OK save")
        expect(link, "defaults", "OK defaults")
        expect(link, "get train.v0", "OK train.v0 100 km/h")
        expect(link, "load", "OK load")
        expect(link, "get train.v0", "OK train.v0 80 km/h", "get train.v0 after load")
        expect(link, "stream off", "OK stream off")
        expect(link, "at clear", "OK at clear")
        expect(link, "set sim.t_end 0.2", "OK sim.t_end 0.2")
        expect(link, "run", "OK run", "run without a stream")
        for _ in range(300):              # real time (no icount): poll, do not guess
            reply, _ = link.cmd("status")
            if not reply or not reply.startswith("OK state=running"):
                break
            link.wait_for(lambda l: False, 0.1)
        check(reply is not None and reply.startswith("OK state=finished"),
              "short run finished (%r)" % reply)
        check(len(link.telemetry) == n_tlm, "no telemetry with the stream off")
        reply, _ = link.cmd("help")
        check(reply == "OK help", "help")
    finally:
        link.close()


# ---- 3 -------------------------------------------------------------------------------------
def symbol(elf, name):
    out = subprocess.run(["arm-none-eabi-nm", elf], capture_output=True, text=True,
                         check=True).stdout
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 3 and parts[2] == name:
            return int(parts[0], 16)
    raise KeyError(name)


def test_boot_report(a):
    print("== boot report: planted fault record and stored configuration")
    words = [0x544C5546, 6, 0x08001234, 0x08005679, 0x01000000, 0x00010000, 0, 0, 0,
             0x2001FF00, 0xFFFFFFF9, 1]
    rec = struct.pack("<12I", *words)
    rec += struct.pack("<I", zlib.crc32(rec))
    cfg = b"train.v0 77\nsim.t_end 5\n"
    crc = zlib.crc32(cfg)
    magic = 0x4E505357
    nvm = struct.pack("<4I", magic, len(cfg), crc, ~(magic ^ len(cfg) ^ crc) & 0xFFFFFFFF) + cfg
    # The generic loader's data mode writes at reset like a debugger would (a file would be
    # a ROM blob overlapping the image's zero-filled .noinit segment, which QEMU refuses).
    extra = []
    for base, blob in ((symbol(a.fw_elf, "fault_rec"), rec), (symbol(a.fw_elf, "nvm_area"), nvm)):
        blob += b"\0" * (-len(blob) % 4)
        for off in range(0, len(blob), 8):
            chunk = blob[off:off + 8]
            extra += ["-device", "loader,addr=0x%x,data=0x%x,data-len=%d" %
                      (base + off, int.from_bytes(chunk, "little"), len(chunk))]
    link = bench_fw.FwLink(a.fw_elf, qemu=a.qemu, extra_args=extra)
    try:
        ready = link.wait_ready(30)
        check(ready is not None, "ready line")
        fault = [l for l in link.info if l.startswith("# FAULT")]
        check(fault and fault[0].startswith("# FAULT UsageFault vector=6 pc=0x08001234 "
                                            "lr=0x08005679") and "count=1" in fault[0],
              "fault record reported (%r)" % (fault[0] if fault else None))
        check("# config: loaded from storage" in link.info, "stored configuration loaded")
        expect(link, "get train.v0", "OK train.v0 77 km/h", "get train.v0 (stored 77)")
        expect(link, "get sim.t_end", "OK sim.t_end 5 s", "get sim.t_end (stored 5)")
    finally:
        link.close()


# ---- 4 -------------------------------------------------------------------------------------
FW_VS_HOSTSIM = [(SCEN + "a_constant_6kN.wsp", "a", 1000),
                 (SCEN + "b_emergency_low_adhesion.wsp", "b", 1000),
                 (SCEN + "c_emergency_low_adhesion_wsp.wsp", "c", 4000),
                 ("tests/qemu/track_patch.wsp", "track_patch", 500)]


def test_fw_vs_hostsim(a):
    # (a) and (b): no WSP, the pins go nowhere; (c): the virtual ASCU on the pins closes the
    # loop (pulse latency, capture queue, stamps inside steps); the track patch: the profile
    # with adhesion recovery, so the mu field of every line is the model's own (cleaned rail,
    # expf) on both targets. Two firmware images at a time (each is one QEMU process).
    print("== firmware image (icount) against host-sim: %s telemetry" %
          ", ".join(name for _, name, _ in FW_VS_HOSTSIM))
    with concurrent.futures.ThreadPoolExecutor(max_workers=2) as pool:
        runs = [(name, n_min, pool.submit(fw_run, a, s, name)) for s, name, n_min in FW_VS_HOSTSIM]
        for name, n_min, run in runs:
            fw_vs_hostsim(name, n_min, *run.result())


def fw_run(a, s, name):
    """host-sim's --telemetry lines of s, and the firmware's stream at 100 Hz and cpu figures
    (or the error of the firmware run)."""
    ntlm = os.path.join(a.out, "native_%s_100hz.tlm" % name)
    subprocess.run([a.native, s, "--telemetry", ntlm], capture_output=True, check=True)
    with open(ntlm) as f:
        want = [l.rstrip("\r\n") for l in f]
    try:
        cpu, link = bench_fw.run_scenario(a.fw_elf, s, qemu=a.qemu, stream="100", timeout=600)
    except RuntimeError as e:
        return want, None, None, str(e)
    with open(os.path.join(a.out, "fw_%s_100hz.tlm" % name), "w") as f:
        f.write("\n".join(link.telemetry) + "\n")
    return want, link.telemetry, cpu, None


def fw_vs_hostsim(name, n_min, want, got, cpu, error):
    if error is not None:
        check(False, "%s over the UART: %s" % (name, error))
        return
    # Both start with the state at t = 0 (seq 0): the same lines, byte for byte.
    first = bench_fw.parse_telemetry(got[0]) if got else None
    check(first is not None and first[0] == 0 and first[1][2] == "0",
          "%s: firmware stream starts with seq 0 at t = 0" % name)
    check(got == want and len(want) > n_min,
          "%s: firmware stream at 100 Hz equals host-sim --telemetry line for line, "
          "sequence numbers included (%d lines)%s" %
          (name, len(want), "" if got == want else ": " + first_difference(want, got)))
    check(cpu.get("overruns") == "0", "%s: no overruns under icount" % name)
    if name == "c":
        check(int(cpu.get("capture_events", "0")) > 100 and cpu.get("pulse_refused") == "0",
              "c: the unit's drive-line edges reached the valve decoder through the capture "
              "queue (%s events), no pulse edge refused" % cpu.get("capture_events"))


# ---- 5 -------------------------------------------------------------------------------------
def test_icount_repeatable(a):
    print("== instruction counts under icount: two runs of scenario (c), 3 s")
    s = SCEN + "c_emergency_low_adhesion_wsp.wsp"
    runs = []
    for _ in range(2):
        try:
            cpu, link = bench_fw.run_scenario(a.fw_elf, s, qemu=a.qemu, stream="10",
                                              extra_sets=["set sim.t_end 3"])
            runs.append((cpu, link.telemetry))
        except RuntimeError as e:
            check(False, "scenario (c) run: %s" % e)
            return
    keys = ("steps", "sum", "max", "max_step", "tlm_max")
    c0, c1 = runs[0][0], runs[1][0]
    check(all(c0[k] == c1[k] for k in keys) and c0["steps"] == "30000",
          "per-step instruction counts equal in both runs (%s)" %
          ", ".join("%s=%s/%s" % (k, c0[k], c1[k]) for k in keys))
    check(runs[0][1] == runs[1][1] and len(runs[0][1]) == 31,
          "telemetry equal in both runs (%d lines)" % len(runs[0][1]))
    print("     instructions per step: mean %s, max %s (step %s)" %
          (c0["mean"], c0["max"], c0["max_step"]))


# ---- 6 -------------------------------------------------------------------------------------
WDG_MS = 500
IDLE_TICK_MS = 10
TLM_IO_LOSS = 0x0100
LOSS_KEYS = ("edges_late", "edges_dropped", "capture_dropped", "overcaptures", "events_ahead",
             "rx_lost", "rx_errors", "tx_lost")
# Interrupts fully masked must not hold an edge interrupt off for long: 500 instructions is
# 3 us at 168 MHz, against 20 us between edges of one output at the self-test's fastest and
# 100 us at 400 km/h. A lock (step and UART held off) must end within one step period.
IRQ_OFF_BUDGET = 500
STEP_PERIOD_CYCLES = 16800


def uptime_ms(link):
    reply, _ = link.cmd("cpu")
    return int(bench_fw.kv(reply or "").get("uptime_ms", "-1"))


def test_watchdog(a):
    print("== watchdog (icount): idle and a run without a reset; selftest watchdog resets")
    link = bench_fw.FwLink(a.fw_elf, qemu=a.qemu, icount=True)
    try:
        check(link.wait_ready(30) is not None, "ready line")
        check("# reset: power" in link.info, "boot report: reset cause power-on (%r)" % link.info)
        up = 0
        for _ in range(600):              # emulated time runs ahead of wall time: poll it
            up = uptime_ms(link)
            if up >= 5000 or up < 0:
                break
            link.wait_for(lambda l: False, 0.05)
        boots = [l for l in link.transcript if l.startswith("wsp-plant ready")]
        check(up >= 5000 and len(boots) == 1 and "qemu watchdog" not in link.stderr_text(),
              "idle %.1f s of emulated time without a watchdog reset" % (up / 1000.0))
        for line in list(bench_fw.scenario_lines(SCEN + "c_emergency_low_adhesion_wsp.wsp")) + \
                ["set sim.t_end 2", "stream 10"]:
            expect(link, line, "OK *")
        expect(link, "run", "OK run")
        reply = expect(link, "status", "OK state=running *", "status during the run")
        st = bench_fw.kv(reply or "")
        check(all(st.get(k) == "0" for k in LOSS_KEYS),
              "status: the loss counters, all 0 (%s)" % " ".join(
                  "%s=%s" % (k, st.get(k)) for k in LOSS_KEYS))
        fin = link.wait_finished(300)
        boots = [l for l in link.transcript if l.startswith("wsp-plant ready")]
        check(fin is not None and len(boots) == 1 and "qemu watchdog" not in link.stderr_text(),
              "a 2 s run of scenario (c) without a watchdog reset")
        fin_status = bench_fw.parse_telemetry(fin)[2] if fin else -1
        check(fin_status >= 0 and not fin_status & TLM_IO_LOSS,
              "the last telemetry line has no TLM_IO_LOSS (status %04X)" % fin_status)
        reply = expect(link, "cpu", "OK cpu *")
        cpu = bench_fw.kv(reply or "")
        check(all(cpu.get(k) == "0" for k in LOSS_KEYS), "cpu: the loss counters, all 0")
        check(cpu.get("edges_forced") == "0" and cpu.get("arm_ticks_max") == "0",
              "cpu: edges_forced and arm_ticks_max present, 0 on the virtual pin bus (no compare "
              "to miss): %s %s" % (cpu.get("edges_forced"), cpu.get("arm_ticks_max")))
        irq_off, lock = int(cpu.get("irq_off_max", -1)), int(cpu.get("lock_max", -1))
        check(0 < irq_off <= IRQ_OFF_BUDGET,
              "longest PRIMASK stretch of the run %d instructions (at %s): at most %d" %
              (irq_off, cpu.get("irq_off_at"), IRQ_OFF_BUDGET))
        check(0 < lock < STEP_PERIOD_CYCLES,
              "longest lock stretch of the run %d instructions (at %s): under a 10 kHz step "
              "period (%d cycles at 168 MHz)" % (lock, cpu.get("lock_at"), STEP_PERIOD_CYCLES))
        expect(link, "selftest", "ERR 06 *", "selftest without a test")
        expect(link, "selftest watchdogs", "ERR 03 *", "selftest with an unknown test")
        expect(link, "selftest watchdog", "OK selftest watchdog: *")
        mark = len(link.transcript)
        again = link.wait_ready(60)
        check(again is not None, "the board boots again")
        report = [l for l in link.transcript[mark:] if l.startswith("#")]
        check("# reset: watchdog" in report, "the boot report names the watchdog (%r)" % report)
        err = link.stderr_text()
        starved = [int(w) for w in err.split() if w.isdigit()][:1]
        ok = bool(starved) and WDG_MS * 1000 <= starved[0] <= (WDG_MS + IDLE_TICK_MS) * 1000
        check(ok, "reset %s us after the last kick: within the %d ms period, counted every %d "
              "ms (%r)" % (starved[0] if starved else "?", WDG_MS, IDLE_TICK_MS, err.strip()))
        expect(link, "version", "OK wsp-plant 0.1.0", "the link works after the reset")
    finally:
        link.close()


# ---- 7 -------------------------------------------------------------------------------------
def test_selftest_loop(a):
    print("== selftest loop (icount): every output back on its drive line over the pin bus")
    link = bench_fw.FwLink(a.fw_elf, qemu=a.qemu, icount=True)
    try:
        check(link.wait_ready(30) is not None, "ready line")
        reply, body = link.cmd("selftest loop", timeout=60)
        r = bench_fw.kv(reply or "")
        check(reply is not None and reply.startswith("OK selftest loop "), "reply %r" % reply)
        check(r.get("outputs") == "8" and r.get("sent") == "8000" and r.get("captured") == "8000",
              "8 outputs, 1000 edges each sent and captured")
        check(r.get("lost") == "0" and r.get("extra") == "0" and r.get("bad_level") == "0",
              "0 lost, 0 extra, every level right")
        check(int(r.get("error_max", "99")) <= 1 and int(r.get("jitter", "99")) <= 1,
              "timing error within 1 tick (error_max=%s jitter=%s)" %
              (r.get("error_max"), r.get("jitter")))
        check(r.get("complete") == "1" and r.get("wiring") == "virtual" and
              r.get("result") == "pass", "complete, virtual wiring, result=pass")
        reply = expect(link, "set sim.t_end 0.5", "OK sim.t_end 0.5")
        expect(link, "stream 10", "OK stream 10")
        expect(link, "run", "OK run", "a run after the self-test")
        check(link.wait_finished(120) is not None, "it finishes")
        reply = expect(link, "cpu", "OK cpu *")
        check(bench_fw.kv(reply or "").get("pulse_refused") == "0", "no pulse edge refused")
    finally:
        link.close()


# ---- 8 -------------------------------------------------------------------------------------
def test_overrun_guard(a):
    print("== overrun guard (icount shift=5: 32 ns per instruction): steps of about 4 periods "
          "at 50 kHz")
    link = bench_fw.FwLink(a.fw_elf, qemu=a.qemu,
                           extra_args=["-icount", "shift=5,align=off,sleep=off"])
    try:
        check(link.wait_ready(30) is not None, "ready line")
        for line in list(bench_fw.scenario_lines(SCEN + "c_emergency_low_adhesion_wsp.wsp")) + \
                ["set sim.dt 2e-5", "set sim.t_end 20", "stream 20"]:
            expect(link, line, "OK *")
        expect(link, "run", "OK run")
        # The main loop starves from the first step on, so the lines of the run may all
        # come before its reply.
        def finished(l):
            t = bench_fw.parse_telemetry(l)
            return t is not None and t[2] & bench_fw.TLM_FINISHED
        fin = next((l for l in link.telemetry if finished(l)), None) or link.wait_finished(120)
        boots = [l for l in link.transcript if l.startswith("wsp-plant ready")]
        check(len(boots) == 1 and "qemu watchdog" not in link.stderr_text(),
              "the guard stops the run before the watchdog resets the board (%s)" %
              link.stderr_text().strip())
        check(fin is not None and fin == link.telemetry[-1],
              "the run's last telemetry line (FINISHED) is sent (%r)" % fin)
        if not any(l.startswith("# run stopped") for l in link.info):
            link.wait_for(lambda l: l.startswith("# run stopped"), 30)
        why = [l for l in link.info if l.startswith("# run stopped")]
        check(len(why) == 1, "one '# run stopped' line says why (%r)" % why)
        reply = expect(link, "status", "OK state=finished *", "status after the guard stopped it")
        t = float(bench_fw.kv(reply or "").get("t", "-1"))
        cpu = bench_fw.kv(expect(link, "cpu", "OK cpu *") or "")
        steps = int(cpu.get("steps", "0"))
        # 0.2 s of back-to-back overruns at about 4 periods per step: some 2500 steps, far
        # fewer than the 10000 a guard counting steps would wait for.
        check(0 < steps < 5000 and 0 < t < 0.1,
              "stopped after 0.2 s of time, not of steps: %d steps, run time %.4f s" % (steps, t))
    finally:
        link.close()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--qemu", default="qemu-system-arm")
    ap.add_argument("--native", default="build/host-sim")
    ap.add_argument("--hostsim-elf", default="build/qemu/host-sim.elf")
    ap.add_argument("--fw-elf", default="build/qemu/wsp-plant.elf")
    ap.add_argument("--out", default="build/qemu/test")
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    for t in (test_hostsim_identical, test_conversation, test_boot_report, test_fw_vs_hostsim,
              test_icount_repeatable, test_watchdog, test_selftest_loop, test_overrun_guard,
              lambda a: test_pins.test_stop_state(a, check)):
        try:
            t(a)
        except Exception as e:  # a crashed part is a failure, the others still run
            check(False, "%s raised %s: %s" % (t.__name__, type(e).__name__, e))
    print("qemu-test: %d passed, %d failed" % (counts["passed"], counts["failed"]))
    return 1 if counts["failed"] else 0


if __name__ == "__main__":
    sys.exit(main())
