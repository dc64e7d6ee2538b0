#!/usr/bin/env python3
"""Integration test of the closed loop in host-sim: tooth engine -> virtual pins -> virtual
ASCU -> drive lines -> valve decoder -> pneumatics.

  scenario (c): wheelset 1 locked under 0.5 s, at least two vent/refill cycles on the front
  bogie valve, the car stops; scenario (b) still locks over a second;
  the VCD (the pins: edges as they leave the outputs): the A/B pair of each axle decoded as a
  quadrature encoder gives 4 x tooth count x wheel revolutions (the model's angle, which
  includes slip) within two quarter-teeth (the start phase), also for a wheel that rocks
  back and forth near standstill; for an axle that rolls without sliding, rising edges of
  each channel equal teeth x revolutions within one and distance / circumference x teeth
  within its creepage; the first edges leave two steps (200 us) after their model time; the
  drive lines change at the unit's own cycle ticks, 37 us into a step; nothing is lost;
  the VCD names its signals axleN_a, axleN_b, valveN_hold, valveN_vent;
  --timer-hz: scenario (b) (no WSP, so nothing depends on the clock but the time quantum)
  gives the same edges at 100 MHz as at 84 MHz, each within the two clocks' rounding
  (tooth.h: 0.5 + dt/2^21 tick each); a clock that is not a whole number of MHz is refused.
"""
import math
import os

from hostsim import SCEN, check, run, summary, report

OUT = "build/test_bench"


def read_vcd(path):
    """Return ({name: rising edge count}, {name: total edges}) from a VCD file."""
    codes, rising, edges, level = {}, {}, {}, {}
    in_dump = False
    with open(path) as f:
        for line in f:
            line = line.strip()
            if line.startswith("$var"):
                parts = line.split()
                codes[parts[3]] = parts[4]
                rising[parts[4]] = edges[parts[4]] = 0
            elif line.startswith("$dumpvars"):
                in_dump = True
            elif line.startswith("$end") and in_dump:
                in_dump = False
            elif line and line[0] in "01" and line[1:] in codes:
                name = codes[line[1:]]
                v = int(line[0])
                if not in_dump and name in level and level[name] != v:
                    edges[name] += 1
                    rising[name] += v
                level[name] = v
    return rising, edges


def vcd_edge_times(path, initial=None):
    """Return ({name: [edge time in the file's timescale, ...]}, header text) from a VCD;
    with a dict `initial`, it also gets {name: level} of the $dumpvars (the pins at t = 0)."""
    codes, times, level, header, t = {}, {}, {}, [], 0
    in_dump = False
    with open(path) as f:
        for line in f:
            line = line.strip()
            if line.startswith("$var"):
                parts = line.split()
                codes[parts[3]] = parts[4]
                times[parts[4]] = []
            if not line.startswith("#") and not in_dump and not codes:
                header.append(line)
            if line.startswith("$dumpvars"):
                in_dump = True
            elif line.startswith("$end") and in_dump:
                in_dump = False
            elif line.startswith("#"):
                t = int(line[1:])
            elif line and line[0] in "01" and line[1:] in codes:
                name = codes[line[1:]]
                if not in_dump and name in level and level[name] != line[0]:
                    times[name].append(t)
                if in_dump and initial is not None:
                    initial[name] = int(line[0])
                level[name] = line[0]
    return times, "\n".join(header)


os.makedirs(OUT, exist_ok=True)
b_file = SCEN + "b_emergency_low_adhesion.wsp"
clk = {}
for hz in ("84e6", "100e6"):
    summary(b_file, "--timer-hz", hz, "--set", "sim.t_end=2", "--vcd", f"{OUT}/b_{hz}.vcd")
    clk[hz] = vcd_edge_times(f"{OUT}/b_{hz}.vcd")
check("timer clock 100000000 Hz" in clk["100e6"][1], "--timer-hz 100e6: the VCD names its clock")
bound_ps = 0.55 * (1e12 / 84e6 + 1e12 / 100e6)
worst, n = 0, 0
for name, t84 in clk["84e6"][0].items():
    t100 = clk["100e6"][0][name]
    check(len(t84) == len(t100), f"{name}: {len(t84)} edges at 84 MHz, {len(t100)} at 100 MHz")
    for x, y in zip(t84, t100):
        worst, n = max(worst, abs(x - y)), n + 1
print(f"--timer-hz 84e6 vs 100e6, scenario (b) to 2 s: {n} edges, largest difference {worst} ps "
      f"(bound {bound_ps:.0f} ps)")
check(n > 1000 and worst <= bound_ps, "edges at 100 MHz within both clocks' rounding of 84 MHz's")
bad = run(b_file, "--timer-hz", "85.5e6", expect_ok=False)
check(bad.returncode == 2 and "--timer-hz" in bad.stderr and bad.stdout == "",
      "--timer-hz 85.5e6 refused (exit 2, nothing run)")

teeth = 100
c = summary(SCEN + "c_emergency_low_adhesion_wsp.wsp", "--vcd", OUT + "/c.vcd",
            "--set", "tooth.channel_b=1", "--set", f"tooth.count={teeth}")
print(f"(c) stop {c['stop_distance_m']} m in {c['stop_time_s']} s; axle1 locked "
      f"{c['axle1_locked_time_s']} s, slide {c['axle1_slide_time_s']} s; valve1 vent "
      f"{c['valve1_vent_time_s']} s in {c['valve1_vent_cycles']} cycles")
check(c["stopped"] == "1", "(c) the car stops")
check(float(c["axle1_locked_time_s"]) < 0.5, "(c) axle 1 locked under 0.5 s")
check(int(c["valve1_vent_cycles"]) >= 2, "(c) at least two vent/refill cycles on valve 1")
check(c["drive_line_fault_steps"] == "0", "(c) no drive-line fault")
check(c["pulse_refused"] == c["capture_dropped"] == c["events_ahead"] == "0",
      "(c) nothing lost on the pin bus (pulse_refused, capture_dropped, events_ahead 0)")
b = summary(SCEN + "b_emergency_low_adhesion.wsp")
check(float(b["axle1_locked_time_s"]) > 1.0, "(b) still locks over a second")
check(b["valve1_vent_cycles"] == "0", "(b) valves stay in fill without WSP")

def quadrature(a, b, t0, la=0, lb=0):
    """Net quarter-teeth of an A/B pair (B 90 degrees behind A), from their edge times after
    t0, starting from the levels la, lb the outputs show at t = 0."""
    order = {(0, 0): 0, (1, 0): 1, (1, 1): 2, (0, 1): 3}
    net = 0
    bad = 0
    for x, ch in sorted([(x, "a") for x in a] + [(x, "b") for x in b]):
        before = order[(la, lb)]
        if ch == "a":
            la ^= 1
        else:
            lb ^= 1
        if x <= t0:
            continue
        d = (order[(la, lb)] - before) % 4
        net += {1: 1, 3: -1}.get(d, 0)
        bad += d in (0, 2)
    return net, bad


rising, edges = read_vcd(OUT + "/c.vcd")
init = {}
times, _ = vcd_edge_times(OUT + "/c.vcd", init)
prime_ps = 2 * 100e-6 * 1e12  # the outputs are primed at t = 0; edges leave two steps later
check(min(min(times[f"axle{i}_a"] + times[f"axle{i}_b"]) for i in range(1, 5)) >= prime_ps,
      "no pulse edge leaves the pins before two steps (200 us)")
for name in ("axle1_a", "axle1_b", "valve1_hold", "valve1_vent", "valve2_hold", "valve2_vent"):
    check(name in rising, f"VCD declares {name}")
dist = float(c["stop_distance_m"])
diam = 0.86
for i in range(1, 5):
    revs = float(c[f"axle{i}_revs"])
    expect = math.floor(revs * teeth)
    net, bad = quadrature(times[f"axle{i}_a"], times[f"axle{i}_b"], prime_ps,
                          init[f"axle{i}_a"], init[f"axle{i}_b"])
    print(f"axle{i}: quadrature {net} quarter-teeth, 4 x teeth x revs = {4 * revs * teeth:.1f}")
    check(abs(net - 4 * revs * teeth) <= 2 and bad == 0,
          f"axle{i} A/B quadrature count within two quarter-teeth of 4 x teeth x revs")
    for ch in ("a", "b"):
        got = rising[f"axle{i}_{ch}"]
        print(f"axle{i}_{ch}: {got} rising edges, teeth x revs = {revs * teeth:.2f}, "
              f"distance/circumference x teeth = {dist / (math.pi * diam) * teeth:.1f}")
        if i > 1:
            check(abs(got - expect) <= 1, f"axle{i}_{ch} rising edges within one of teeth x revs")
    if i > 1:  # rolling axles: creepage below 1e-3 over the stop
        check(abs(rising[f"axle{i}_a"] - dist / (math.pi * diam) * teeth) <= 1e-3 * rising[f"axle{i}_a"] + 1,
              f"axle{i} edges match distance / circumference")
check(rising["valve1_vent"] == int(c["valve1_vent_cycles"]), "VCD vent pulses = vent cycles")
# The unit's control cycle runs on its own clock (firmware/vascu/bench.h, VBENCH_PHASE_US =
# 1237 us): its line changes are stamped inside steps, 37 us after a 100 us step boundary.
line_edges = [t for n in ("valve1_hold", "valve1_vent") for t in times[n]]
check(len(line_edges) > 100 and all(t % 10 ** 8 == 37 * 10 ** 6 for t in line_edges),
      f"(c) every drive-line edge ({len(line_edges)}) 37 us into its 100 us step, not on a "
      "step boundary")

report("test_bench")
