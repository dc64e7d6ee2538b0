#!/usr/bin/env python3
"""Integration test of build/host-sim on the shipped scenarios.

Checks the issue's acceptance facts from the outside, as a user would:
  (a) stops within 1 % of the closed-form distance computed from the parameters that
      `host-sim --params` prints;
  (b) wheelset 1 locks for over a second;
  the stopping distance at sim.dt=1e-4 and 1e-5 agree within 0.5 %; sim.dt=1e-3 runs stable;
  bad input is refused with an ERR line and a non-zero exit, running nothing.
"""
from hostsim import SCEN, check, run, summary, report


def params(*args):
    p = run("--params", *args)
    out = {}
    for line in p.stdout.splitlines():
        name, value, unit = line.split(" ", 2)
        out[name] = value
    return out


# (a) against the closed form from the printed parameters.
a_file = SCEN + "a_constant_6kN.wsp"
pr = params(a_file)
f = lambda k: float(pr[k])
mass = f("car.m_body") + 2 * f("car.m_bogie") + 4 * f("car.m_wheelset")
r = f("wheel.radius")
meq = mass + 4 * f("wheelset.inertia") / r ** 2
force = 4 * f("disk.count") * f("brake.force") * 1000.0
decel = force * f("disk.radius") / r / meq
v0 = f("train.v0") / 3.6
closed = v0 ** 2 / (2 * decel)
sa = summary(a_file)
dist_a = float(sa["stop_distance_m"])
print(f"(a) stop {dist_a:.3f} m, closed form {closed:.3f} m, "
      f"error {100 * (dist_a - closed) / closed:+.4f} %, {sa['wall_time_s']} s wall")
check(sa["stopped"] == "1", "(a) stopped")
check(abs(dist_a - closed) <= 0.01 * closed, "(a) within 1 % of closed form")

# (b) wheelset 1 locks.
b_file = SCEN + "b_emergency_low_adhesion.wsp"
sb = summary(b_file)
print(f"(b) stop {sb['stop_distance_m']} m in {sb['stop_time_s']} s, axle1 locked "
      f"{sb['axle1_locked_time_s']} s, {sb['wall_time_s']} s wall "
      f"(realtime factor {sb['realtime_factor']})")
check(float(sb["axle1_locked_time_s"]) > 1.0, "(b) axle 1 locked over 1 s")
for i in (2, 3, 4):
    check(float(sb[f"axle{i}_locked_time_s"]) == 0.0, f"(b) axle {i} not locked")

# Convergence in the step size, on (b) (the hardest: a locked wheel) and (a).
for name, fil in (("a", a_file), ("b", b_file)):
    d4 = float(summary(fil, "--set", "sim.dt=1e-4")["stop_distance_m"])
    d5 = float(summary(fil, "--set", "sim.dt=1e-5")["stop_distance_m"])
    s3 = summary(fil, "--set", "sim.dt=1e-3")
    d3 = float(s3["stop_distance_m"])
    print(f"({name}) distance at dt 1e-3 {d3:.3f}, 1e-4 {d4:.3f}, 1e-5 {d5:.3f} m: "
          f"1e-4 vs 1e-5 {100 * (d4 - d5) / d5:+.4f} %")
    check(abs(d4 - d5) <= 0.005 * d5, f"({name}) dt 1e-4 vs 1e-5 within 0.5 %")
    check(s3["stopped"] == "1" and abs(d3 - d5) <= 0.02 * d5, f"({name}) dt 1e-3 stable")

# Bad input: refused with ERR, non-zero exit, no summary.
for bad in (["--set", "train.v0=abc"], ["--set", "train.v0=1e9"], ["--set", "nosuch=1"],
            ["--set", "sim.dt=nan"], ["--set", "brake.mode=hard"], ["--set", "train.v0"]):
    p = run(*bad, expect_ok=False)
    check(p.returncode != 0 and "stop_distance_m" not in p.stdout, f"refused {bad}")
    check("ERR" in p.stderr or "expected" in p.stderr, f"clear error for {bad}: {p.stderr!r}")

report("test_scenarios")
