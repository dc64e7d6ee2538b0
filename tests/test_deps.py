#!/usr/bin/env python3
"""make deps-test: a touched header rebuilds exactly the objects whose source includes it.

    tests/test_deps.py [--make MAKE] [--header H ...] GOAL ...

For each header H (default: every hal/common/*.h, two HAL contract headers, and a few of
firmware/, model/ and tests/), asks make what it would run if H were newer than everything
(`make -n -W H GOALS`: make's own "what if", the same decision as after `touch H`, without
changing the tree) and collects the objects it would compile (`-o build/obj/...o`). The
expectation does not come from the compiler's dependency files that make reads: this script
follows the `#include "..."` lines itself, from each object's source through every header it
reaches (relative to the including file, then to the top folder, as -I. does). Every object
of the goals (`make -n -B GOALS`, everything rebuilt) whose source reaches H must be in the
list, and nothing else. Run after the goals are built (make's prerequisites).
An include inside a preprocessor conditional counts as taken: a header of which some objects
exclude it by #if would show as expected and not rebuilt, and is named in the failure.
host-sim's objects are compiled with the counts of the instrumented build's training run
(Makefile: HOSTSIM_PGO): a header that any of that build's objects (build/obj/host-sim-gen/)
includes changes the counts, so every object of build/obj/host-sim/ is expected to be rebuilt
with it (PROFILED; with HOSTSIM_PGO=0 there is no instrumented build in the goals).
"""
import argparse
import glob
import os
import re
import subprocess
import sys

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
INCLUDE = re.compile(r'^\s*#\s*include\s*"([^"]+)"', re.M)
OBJ = re.compile(r"-c -o (\S+/obj/([^/\s]+)/(\S+)\.o) ")
# target compiled with profile feedback: the target whose training run gives its counts
PROFILED = {"host-sim": "host-sim-gen"}


def target_of(obj):
    return obj.split("/obj/")[1].split("/")[0]


def make_objects(make, args, goals):
    """The objects `make -n ARGS GOALS` would compile: {object path: source path}."""
    p = subprocess.run([make, "--no-print-directory", "-n"] + args + goals, cwd=ROOT,
                       capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"test_deps: make -n {' '.join(args)} failed:\n{p.stderr}")
    return {m.group(1): m.group(3) + ".c" for m in OBJ.finditer(p.stdout)}


def includes(path, cache):
    """Every project header path reaches, through its #include "..." lines."""
    if path in cache:
        return cache[path]
    cache[path] = set()
    try:
        text = open(os.path.join(ROOT, path), encoding="utf-8", errors="replace").read()
    except OSError:
        return cache[path]
    found = set()
    for name in INCLUDE.findall(text):
        for base in (os.path.dirname(path), ""):
            cand = os.path.normpath(os.path.join(base, name))
            if os.path.isfile(os.path.join(ROOT, cand)):
                found.add(cand)
                found |= includes(cand, cache)
                break
    cache[path] = found
    return found


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--make", default=os.environ.get("MAKE", "make"))
    ap.add_argument("--header", action="append")
    ap.add_argument("goals", nargs="+")
    a = ap.parse_args()
    os.chdir(ROOT)
    headers = a.header or (sorted(glob.glob("hal/common/*.h")) +
                           ["hal/hal_status.h", "hal/hal_time.h", "firmware/signal/tooth.h",
                            "firmware/emu/config.h", "model/plant.h", "tests/check.h"])
    pending = make_objects(a.make, [], a.goals)
    if pending:
        sys.exit(f"test_deps: the goals are not up to date ({len(pending)} objects to "
                 f"compile, e.g. {next(iter(pending))}): build them first")
    universe = make_objects(a.make, ["-B"], a.goals)
    targets = sorted({target_of(o) for o in universe})
    print(f"test_deps: {len(universe)} objects in {len(targets)} targets ({', '.join(targets)})")
    cache = {}
    fail = 0
    for h in headers:
        want = {o for o, src in universe.items() if h in includes(src, cache) or src == h}
        for used, gen in PROFILED.items():
            if any(target_of(o) == gen for o in want):
                want |= {o for o in universe if target_of(o) == used}
        got = set(make_objects(a.make, ["-W", h], a.goals))
        ok = want == got
        fail += not ok
        print(f"test_deps: touch {h}: {len(got)} objects rebuilt, {len(want)} include it"
              f"{'' if ok else ': MISMATCH'}")
        for o in sorted(want - got):
            print(f"  not rebuilt, but its source includes {h}: {o}")
        for o in sorted(got - want):
            print(f"  rebuilt, but its source does not include {h}: {o}")
    print(f"test_deps: {len(headers) - fail} of {len(headers)} headers rebuild exactly their "
          f"includers")
    return 1 if fail else 0


if __name__ == "__main__":
    sys.exit(main())
