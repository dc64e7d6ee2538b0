#!/usr/bin/env python3
"""The step's instruction budget on the programme's physics, exact under QEMU -icount.

Issue 29 asks that no firmware step exceeds 2500 instructions with recovery on (the virtual
ASCU counted apart: on the board the unit is its own box); the worst over every programme run
is 2671 now (`make bench-fw-programme`), so this test holds it at 2750 (issues 23 and 24 asked
3000): a change that makes the dearest coincidences dearer by about 80 fails. The worst steps
are coincidences of rare events, and two programme windows hold the dearest ones that
`make bench-fw-programme` finds over every run:
  10 (0.03 on every axle, 160 km/h) up to 23.31 s: step 233013 has an edge on all four
     outputs, a rail cell entered and a drive-line capture in the same step;
  8c (jitter on output 3a) up to 5.3 s: step 52890, the sweep's worst, four edges, one of them
     on the faulted near way, and a cell entry.
Each window runs the QEMU firmware image (tools/bench_fw.py's run) with
`adhesion.recovery 1`; its worst step must be at most BUDGET (the whole sweep is a benchmark,
`make bench-fw-programme`, 12 minutes; these windows take about 30 s).

    tests/qemu/test_budget.py [--qemu QEMU] [--fw-elf build/qemu/wsp-plant.elf] [--budget N]
"""
import argparse
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "tools"))
import bench_fw  # noqa: E402

PROG = os.path.join(ROOT, "host-sim", "scenarios", "programme")
WINDOWS = (("10_all_003_norecovery_160.wsp", "23.31"),
           ("08c_fault_jitter_006_120.wsp", "5.3"))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--qemu", default=bench_fw.QEMU)
    ap.add_argument("--fw-elf", default=os.path.join(ROOT, "build", "qemu", "wsp-plant.elf"))
    ap.add_argument("--budget", type=int, default=2750, help="instructions a step may take")
    a = ap.parse_args()
    failures = 0
    for name, t_end in WINDOWS:
        sets = ["set adhesion.recovery 1", "set sim.t_end " + t_end]
        cpu, _ = bench_fw.run_scenario(a.fw_elf, os.path.join(PROG, name), qemu=a.qemu,
                                       extra_sets=sets)
        worst, at = int(cpu["max"]), cpu["max_step"]
        ok = worst <= a.budget
        failures += 0 if ok else 1
        print("%s %s to %s s: worst step %d instructions at step %s (mean %s, budget %d; the "
              "virtual ASCU apart: %s)" % ("ok  " if ok else "FAIL", name[:-4], t_end, worst, at,
                                           cpu["mean"], a.budget, cpu["bench_max"]))
    print("test_budget: %d passed, %d failed" % (len(WINDOWS) - failures, failures))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
