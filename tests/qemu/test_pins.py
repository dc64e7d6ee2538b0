"""The pulse outputs at stop, between runs and at run start, on the firmware image under QEMU
(-icount): the virtual pin bus stamps every edge with its emission time (model tick + the
2-step latency), and `pins` reports per output the level it shows, its open state, the edges
emitted in the run and the tick of the last one, with the time base's tick now.

Reference: host-sim's --vcd of the same configuration, recorded on host-sim's virtual pin
bus (the same pin path as the firmware's: its ticks are emission ticks, the latency
included). After a stop at tick F the pin must show the reference's level at F, with exactly
the reference's changes up to F (plus the priming at the run start, where the held level
differs from the start level); nothing changes while idle; `fault` between runs acts on the
pins at once; a run starting with an output held high has no low glitch.
Used by test_qemu.py (section 9)."""
import os
import shutil
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
import bench_fw  # noqa: E402

TICK_HZ = 84000000
OUTS = ["1a", "2a", "3a", "4a"]
PRIME_TICK = 2 * 8400        # a run's priming edge: model tick 0 + the 2-step pulse latency


def start_of(init, ch):
    """host-sim's start level and its edges without its own priming edge: a fresh host-sim's
    outputs start low, and one that starts high gets its edge at PRIME_TICK."""
    if ch and ch[0][0] == PRIME_TICK and ch[0][1] != init:
        return ch[0][1], ch[1:]
    return init, ch


def read_vcd(path):
    """{signal name: (initial level, [(tick, level), ...])} of a host-sim VCD (1 ps)."""
    ids, init, changes, t, in_dump = {}, {}, {}, 0, False
    with open(path) as f:
        for line in f:
            w = line.split()
            if not w:
                continue
            if w[0] == "$var":
                ids[w[3]] = w[4]
            elif w[0] == "$dumpvars":
                in_dump = True
            elif w[0] == "$end":
                in_dump = False
            elif w[0].startswith("#"):
                t = round(int(w[0][1:]) * TICK_HZ / 1e12)
            elif w[0][0] in "01" and w[0][1:] in ids:
                name, lv = ids[w[0][1:]], int(w[0][0])
                if in_dump:
                    init[name] = lv
                    changes[name] = []
                else:
                    changes[name].append((t, lv))
    return {n: (init[n], changes[n]) for n in init}


def pins(link, recent=False):
    """({output: {level, open, edges, last_tick[, recent: [ticks]]}}, now_tick) from `pins`
    (`pins recent`)."""
    reply, body = link.cmd("pins recent" if recent else "pins")
    if reply is None or not reply.startswith("OK pins"):
        raise RuntimeError("pins -> %r" % reply)
    got = {}
    for line in body:
        w = line.split()
        if len(w) >= 2 and w[0] == "pin":
            kv = dict(p.split("=") for p in w[2:])
            got[w[1]] = {k: [int(x) for x in v.split(",") if x] if k == "recent" else int(v)
                         for k, v in kv.items()}
    return got, int(reply.split("now_tick=")[1])


def check_recent(check, ref, got, now, held, what):
    """The pin bus's record of each output's last changes against host-sim's pin edges:
    the same ticks, none after the stop; a priming edge at the start only where the held
    level differs from the start level, then none until host-sim's first edge."""
    for o in OUTS:
        init, ch = start_of(*ref["axle%s_a" % o[0]])
        want = [t for t, lv in ch if t <= now]
        rec = got[o]["recent"]
        prime = held[o] != init
        if prime and len(want) < 32:
            check(len(rec) > 0 and rec[0] == PRIME_TICK, "%s: %s primed with the latency "
                  "(tick %s, held %d, starts %d)" % (what, o, rec[:1], held[o], init))
            want = rec[:1] + want
        check(rec == want[-32:], "%s: %s last %d edges at host-sim's ticks, none "
              "after the stop tick %d%s" % (what, o, len(rec), now,
                                              "" if rec == want[-32:] else
                                              ": got %s, want %s" % (rec[-4:], want[-4:])))


def write_vcd(path, runs, idle_ticks):
    """A scope view of the pin bus around a stop and the next start: `runs` is a list of
    (pins-recent reply, now_tick); run k + 1 is drawn idle_ticks after run k's stop. Open
    outputs are z. Timescale 1 ns (one 84 MHz tick = 11.9 ns); time 0 is idle_ticks before the
    first edge recorded."""
    codes = {o: chr(33 + 2 * i) for i, o in enumerate(OUTS)}      # ! # % ' as host-sim's
    events, base, first = [], 0, None
    for got, now in runs:
        for o in OUTS:
            rec, lv = got[o]["recent"], got[o]["level"]
            n = len(rec)
            if first is None or o not in first:
                first = first or {}
                first[o] = lv ^ (n & 1) if n else lv
            for k, t in enumerate(rec):
                events.append((base + t, o, lv ^ ((n - 1 - k) & 1)))
            if got[o]["open"]:
                events.append((base + (rec[-1] if rec else 0) + 1, o, "z"))
        base += now + idle_ticks
    events.sort()
    origin = max(0, events[0][0] - idle_ticks) if events else 0   # start just before them
    ns = lambda t: round((t - origin) * 1e9 / TICK_HZ)
    with open(path, "w") as f:
        f.write("$comment wsp-plant firmware under QEMU: the virtual pin bus, `pins recent` "
                "of two runs; the second drawn %d ticks after the first one's stop $end\n"
                "$timescale 1 ns $end\n$scope module wsp_plant $end\n" % idle_ticks)
        for o in OUTS:
            f.write("$var wire 1 %s axle%s_a $end\n" % (codes[o], o[0]))
        f.write("$upscope $end\n$enddefinitions $end\n#0\n$dumpvars\n")
        for o in OUTS:
            f.write("%s%s\n" % (first[o], codes[o]))
        f.write("$end\n")
        stamp = None
        for t, o, lv in events:
            if ns(t) != stamp:
                stamp = ns(t)
                f.write("#%d\n" % stamp)
            f.write("%s%s\n" % (lv, codes[o]))
        f.write("#%d\n" % ns(base - idle_ticks))
    return len(events)


def expected(ref, out, held, now):
    """What output `out` (1a..4a) shows at tick now of a run that started from level `held`:
    (level, edges, last emission tick)."""
    init, ch = start_of(*ref["axle%s_a" % out[0]])
    emitted = [(t, lv) for t, lv in ch if t <= now]
    prime = 1 if held != init else 0
    level = emitted[-1][1] if emitted else init
    last = emitted[-1][0] if emitted else PRIME_TICK if prime else 0
    return level, prime + len(emitted), last


def compare(check, ref, got, now, held, what, skip=()):
    for o in OUTS:
        if o in skip:
            continue
        g = got.get(o, {})
        lv, n, last = expected(ref, o, held[o], now)
        check(g.get("last_tick", now + 1) <= now,
              "%s: %s no edge after the stop tick %d (last %s)" % (what, o, now, g.get("last_tick")))
        check((g.get("level"), g.get("edges"), g.get("last_tick")) == (lv, n, last),
              "%s: %s level %d, %d edges, the last at %d as host-sim's pin edges "
              "up to the stop (got %s)" % (what, o, lv, n, last, g))


def test_stop_state(a, check):
    print("== pins at stop, between runs and at run start (icount), against host-sim's VCD")
    vcd = os.path.join(a.out, "pins_ref.vcd")
    subprocess.run([a.native, "--set", "sim.t_end=2", "--vcd", vcd], capture_output=True,
                   check=True, timeout=120)
    ref = read_vcd(vcd)
    link = bench_fw.FwLink(a.fw_elf, qemu=a.qemu, icount=True)
    try:
        check(link.wait_ready() is not None, "pins: image ready")
        got, now = pins(link)
        check(all(got[o]["level"] == 0 and got[o]["open"] == 0 for o in OUTS),
              "pins: at boot every output low and driven")
        held = {o: 0 for o in OUTS}
        # Run 1 ends by itself at sim.t_end (0.05 s): the stop is the run's end.
        for c in ("set sim.t_end 0.05", "stream 100", "run"):
            link.cmd(c)
        check(link.wait_finished(120) is not None, "pins: run 1 finished")
        got, now = pins(link, recent=True)
        check_recent(check, ref, got, now, held, "run 1 (from boot: low to high at the start)")
        for g in got.values():
            del g["recent"]
        compare(check, ref, got, now, held, "run 1 (sim.t_end)")
        time.sleep(0.3)
        again, now2 = pins(link)
        check(again == got and now2 == now, "pins: idle after the stop, nothing changes%s" %
              ("" if again == got and now2 == now else ": %s %d, then %s %d" % (got, now, again, now2)))
        held = {o: got[o]["level"] for o in OUTS}
        check(held["1a"] == 1, "pins: 1a held high after run 1 (for the start check)")
        # Faults between runs act on the pins at once.
        link.cmd("fault 1a open")
        g, _ = pins(link)
        check(g["1a"]["open"] == 1 and g["2a"]["open"] == 0, "fault 1a open between runs: "
              "the pin is open at once (got %s)" % g["1a"])
        link.cmd("fault 2a low")
        g, _ = pins(link)
        check(g["2a"]["level"] == 0 and g["2a"]["open"] == 0,
              "fault 2a low between runs: driven low at once (got %s)" % g["2a"])
        link.cmd("fault clear")
        g, _ = pins(link)
        check(g["1a"]["open"] == 0 and g["1a"]["level"] == held["1a"] and
              g["2a"]["level"] == held["2a"],
              "fault clear between runs: 1a driven again, 2a back at its held level (got %s %s)"
              % (g["1a"], g["2a"]))
        # Run 2 with 3a open: starts from the held levels (1a high: no low glitch).
        for c in ("fault 3a open", "set sim.t_end 0.01", "run"):
            link.cmd(c)
        check(link.wait_finished(120) is not None, "pins: run 2 finished")
        got, now = pins(link)
        compare(check, ref, got, now, held, "run 2 (no glitch at start)", skip=("3a",))
        check(got["3a"]["open"] == 1, "run 2: 3a open while its fault is set")
        link.cmd("fault clear")
        g, _ = pins(link)
        check(g["3a"]["open"] == 0, "fault clear after a run with 3a open: driven again "
              "(got %s)" % g["3a"])
        held = {o: g[o]["level"] for o in OUTS}
        # Run 3 stopped by `stop` at whatever tick it has reached.
        for c in ("stream off", "set sim.t_end 2", "run"):
            link.cmd(c)
        time.sleep(0.5)
        reply, _ = link.cmd("stop")
        check(reply == "OK stop", "stop -> OK stop")
        got, now = pins(link)
        check(now > 20 * 8400, "run 3 ran %d ticks before the stop" % now)
        compare(check, ref, got, now, held, "run 3 (stop command)")
        time.sleep(0.3)
        again, _ = pins(link)
        check(again == got, "pins: idle after stop, nothing changes")
        rec3, now3 = pins(link, recent=True)
        check_recent(check, ref, rec3, now3, held, "run 3 (stop command)")
        # Run 4 from the levels run 3 held: the scope view around that stop and this start.
        held = {o: rec3[o]["level"] for o in OUTS}
        for c in ("set sim.t_end 0.012", "stream 100", "run"):
            link.cmd(c)
        check(link.wait_finished(120) is not None, "pins: run 4 finished")
        rec4, now4 = pins(link, recent=True)
        check_recent(check, ref, rec4, now4, held, "run 4 (start from run 3's stop)")
        check(all(len(rec4[o]["recent"]) == rec4[o]["edges"] for o in OUTS),
              "run 4: the record holds every edge of the run (the scope view from its start)")
        vcd_out = os.path.join(a.out, "pins_stop_start.vcd")
        n = write_vcd(vcd_out, [(rec3, now3), (rec4, now4)], 84000)
        print("     %s: %d edges, run 3 stopped at tick %d, run 4 to tick %d; held at the "
              "stop %s" % (vcd_out, n, now3, now4, held))
        if shutil.which("sigrok-cli"):
            r = subprocess.run(["sigrok-cli", "-I", "vcd:downsample=12:skip=0", "-i", vcd_out, "-P",
                                "counter:data=axle1_a", "-A", "counter=edge_count"],
                               capture_output=True, text=True, timeout=120)
            n1 = len(rec3["1a"]["recent"]) + len(rec4["1a"]["recent"])
            last = (r.stdout.strip().splitlines() or [""])[-1]
            check(r.returncode == 0 and last.endswith(" %d" % n1),
                  "sigrok-cli reads the scope VCD: axle1_a %r, %d edges written" % (last, n1))
    finally:
        link.close()
