#!/usr/bin/env python3
"""The multi-rate step (`sim.slow_div`, model/README.md): the seed's (a), (b), (c) with the
suspension's forces refreshed every 4th step, in turn, against every step: stop distances,
stop times and lock times within 1e-4 relative (the summary's 1 mm and 1 ms are finer than
that on these runs). And the registry's refusals: outside 1..4, and a cycle (sim.dt x
sim.slow_div) above the suspension's stable step while sim.dt alone is below it.

    tests/test_slow_div.py
"""
from hostsim import SCEN, check, report, run, summary

SEEDS = ["a_constant_6kN", "b_emergency_low_adhesion", "c_emergency_low_adhesion_wsp"]
KEYS = ["stop_distance_m", "stop_time_s"] + [f"axle{i}_locked_time_s" for i in range(1, 5)]


def main():
    for name in SEEDS:
        every = summary(SCEN + name + ".wsp")
        held = summary(SCEN + name + ".wsp", "--set", "sim.slow_div=4")
        for k in KEYS:
            a, b = float(every[k]), float(held[k])
            ok = abs(b - a) <= 1e-4 * abs(a) if a else b == 0.0
            check(ok, f"{name} {k}: {a} every step, {b} at sim.slow_div 4")
        print(f"{name}: " + ", ".join(f"{k} {every[k]} / {held[k]}" for k in KEYS[:3]))
    for bad in ("0", "5", "2.5", "x"):
        p = run("--set", f"sim.slow_div={bad}", expect_ok=False)
        check(p.returncode != 0 and "ERR" in p.stderr,
              f"sim.slow_div {bad} refused: exit {p.returncode} {p.stderr.strip()}")
    # primary dampers whose stable step lies between sim.dt and 4 sim.dt
    p = run(SCEN + "a_constant_6kN.wsp", "--set", "susp.cx_ps=2e6", "--set", "sim.slow_div=4",
            expect_ok=False)
    check(p.returncode != 0 and "lower sim.slow_div" in p.stderr,
          f"a 4-step cycle above the stable step refused: {p.stderr.strip()}")
    print("  refused:", p.stderr.strip())
    p = run(SCEN + "a_constant_6kN.wsp", "--set", "susp.cx_ps=2e6", expect_ok=False)
    check(p.returncode == 0, f"the same car at sim.slow_div 1 runs: {p.stderr.strip()}")
    report("test_slow_div")


if __name__ == "__main__":
    main()
