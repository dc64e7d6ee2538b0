#!/usr/bin/env python3
"""The type-test programme (tools/programme.py): its figures against closed forms and hand
counts, its verdicts, its report and its refusals.

Figures, without host-sim:
  eta      a hand-made decelerating stop: wheelsets 1-4 braking at 30 % then 70 % of
           mu_avail N on the two halves of the degraded stretch and at 100 % off it, wheelset
           4 20 m behind wheelset 1: eta = 0.5 when each wheelset counts only while it is on
           the stretch, v-weighted (v dt = dx); a series without axleN_mu_avail is an error,
           not a silent fallback.
Through the whole runner (host-sim jobs under GNU parallel; units ref and off):
  dry      clean rail mu 0.30, 120 km/h emergency: every wheelset is held by its brake torque,
           so a(t) = A (1 - e^(-(t - td)/tau)) after the dead time td, A = 4 n_disk r_disk F(p) /
           (r (M + 4 I / r^2)) with the rotating mass, and the stop follows by integrating
           twice: s_ideal and the plant's stop against it, extension 0 %, air = cylinders x
           p_emergency x brake.v_cyl / p_atm for a stop without a dump;
  uniform  mu 0.06 on the whole stop (from -20 m: every wheelset on it), 120 km/h emergency:
           s_ideal = x(t1) + v(t1)^2 / (2 mu g), the v0^2 / (2 g mu) law with the build-up;
           eta <= 1 in every run; s_ref / s <= 1 + sref_tol without recovery (with it the
           unit's slides clean the rail and may beat the ideal brake: then the report says so); the car without WSP locks (lock
           events with axle, time, speed, duration, on the plots' marks) and fails `locks`;
           dumps are host-sim's step-resolution count (its summary), not the 100 Hz samples'
           (which count fewer: the check can tell them apart);
  own      mu 0.06 with the scenario's own `set adhesion.recovery 0`: run only so;
  short    a 300 m stretch from -20 m at mu 0.06 from 120 km/h: the car leaves it before it
           stops, INVALID;
  the programme's 03 has every wheelset on its patch from the start (axleN_mu all 0.025).
Report: header (date, commit and dirty flag, version, unit, limits file and SHA-256), every
limit with its source, top line "N/M pass; FAIL: ...", the matrix, links to each run's CSV
and parameters, extension in %; --strict exits 1 on a FAIL and 0 without.
Refusals (issue 30): bad arguments, an unreachable bench, a missing or binary scenario, --out
a file, --rate 0: each an `error:` line and exit 2, no traceback, nothing run.
Run bits: every tools/*.py the READMEs run directly is executable with a shebang.
--set: NAME=VALUE reaches every run and its twins (a Polach scenario run on Kalker), the
header names it, bad or runner-owned names are refused.
Sensor 25 % high (issue 24, host-sim/scenarios/sensor_high_125.wsp, dry and at mu 0.06): the
reference stops within 10 % of the healthy stop, reports the sensor and locks no other axle;
wsp.variant no_plausibility fails the same check.
05 robust (issue 24): the reference passes 05 with eta >= 0.83 and no lock at start speeds
160.001-160.004 km/h, with and without recovery (main's unit: 4 of the 8 fail, all 8 < 0.83).
"""
import csv
import glob
import hashlib
import math
import os
import re
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
HOST_SIM = os.environ.get("WSP_HOST_SIM", os.path.join(ROOT, "build", "host-sim"))
PROG = os.path.join(ROOT, "tools", "programme.py")
sys.path.insert(0, os.path.join(ROOT, "tools"))
import programme  # noqa: E402

failures = 0


def check(ok, what):
    global failures
    print(("ok   " if ok else "FAIL ") + what)
    failures += 0 if ok else 1


def params(path):
    out = subprocess.run([HOST_SIM, "--params", path], capture_output=True, text=True,
                         check=True).stdout
    p = {}
    for ln in out.splitlines():
        w = ln.split()
        try:
            p[w[0]] = float(w[1])
        except ValueError:
            p[w[0]] = w[1]
    return p


def closed_form(p, mu=None):
    g = 9.81
    r = p["wheel.radius"]
    m = p["car.m_body"] + 2 * p["car.m_bogie"] + 4 * p["car.m_wheelset"]
    m_eff = m + 4 * p["wheelset.inertia"] / r ** 2
    f_disk = p["brake.mu_pad"] * (p["brake.p_emergency"] * 1e3 * p["brake.a_piston"] -
                                  p["brake.f_spring"] * p["brake.p_emergency"] / p["brake.p_max"]) \
        * p["brake.lever"] * p["brake.eta"]
    a_max = 4 * p["disk.count"] * p["disk.radius"] * f_disk / r / m_eff
    td, tau, v0 = p["brake.t_dead"], p["brake.tau_fill"], p["train.v0"] / 3.6

    def v(t):
        u = max(0.0, t - td)
        return v0 - a_max * (u - tau * (1 - math.exp(-u / tau)))

    def x(t):
        u = max(0.0, t - td)
        return v0 * t - a_max * (u * u / 2 - tau * u + tau * tau * (1 - math.exp(-u / tau)))

    def root(fn, lo, hi):
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if fn(mid) > 0 else (lo, mid)
        return 0.5 * (lo + hi)

    t_stop = root(v, 0.0, 1000.0)
    if mu is None or a_max <= mu * g:
        return x(t_stop)
    t1 = td - tau * math.log(1 - mu * g / a_max)
    if t1 >= t_stop:
        return x(t1)
    return x(t1) + v(t1) ** 2 / (2 * mu * g)


def eta_by_hand():
    """A stop at 0.5 m/s^2 from 20 m/s (x = 20 t - t^2 / 4, 400 m in 40 s, a sample every
    50 ms); the stretch [100, 300): wheelset i (offsets 0, 2.5, 17.5, 20 m) uses 30 % of
    mu_avail N on its first half, 70 % on its second and 100 % off it, each wheelset with
    its own mu_avail and load. Weighted by v dt = dx, the halves count alike: eta = 0.5; weighted by dt (the
    slower second half longer) it would be 0.53, counting wheelsets off the stretch 0.66."""
    p = {"car.l1": 8.75, "car.l2": 1.25}
    behind = programme.wheelset_offsets(p)
    ts = [0.05 * k for k in range(801)]
    xs = [20 * t - t * t / 4 for t in ts]
    cols = {"t_s": ts, "x_m": xs}
    for i in range(4):
        # per wheelset its own mu_avail and load (a load off the stretch would not count)
        mu = [0.05 + 0.01 * i] * len(xs)
        n = [(40.0 + 2 * i) if 100 <= x - behind[i] < 300 else 99.0 for x in xs]
        share = [0.3 if 100 <= x - behind[i] < 200 else 0.7 if 200 <= x - behind[i] < 300
                 else 1.0 for x in xs]
        cols[f"axle{i + 1}_mu_avail"] = mu
        cols[f"axle{i + 1}_load_kN"] = n
        cols[f"axle{i + 1}_fcreep_kN"] = [s * m * nn for s, m, nn in zip(share, mu, n)]
    eta = programme.utilisation(cols, p, [(100.0, 300.0)], 800, "hand")
    # The trapezoids that straddle a change of share (<= 1 m of 200 m each, per wheelset)
    # move eta by under 0.003.
    check(eta is not None and abs(eta - 0.5) < 3e-3,
          f"eta of the hand-made stop {eta:.4f} = 0.5 (v-weighted, on the stretch only)")
    del cols["axle3_mu_avail"]
    try:
        programme.utilisation(cols, p, [(100.0, 300.0)], 800, "hand")
        check(False, "a series without axle3_mu_avail is refused")
    except programme.ProgrammeError as e:
        check("axle3_mu_avail" in str(e), f"a series without axle3_mu_avail is refused: {e}")


def refusals(tmp):
    """issue 30: every bad input an error: line and exit 2, no traceback, nothing written."""
    binary = os.path.join(tmp, "binary.wsp")
    with open(binary, "wb") as f:
        f.write(b"set train.v0 60\n\x7fELF\x02\x01\x01\x00\xff\xfe\n")
    nul = os.path.join(tmp, "nul.wsp")
    with open(nul, "wb") as f:
        f.write(b"set train.v0 60\x00junk\n")
    afile = os.path.join(tmp, "afile")
    with open(afile, "w") as f:
        f.write("x\n")
    ok = os.path.join(ROOT, "host-sim", "scenarios", "programme", "01_dry_200_emergency.wsp")
    out = os.path.join(tmp, "refused")
    hs = ["--host-sim", HOST_SIM]
    # (what, argv, a word the error must name: refused for its own reason, not another)
    cases = [
        ("unknown option", ["run", "--frobnicate"], "unrecognized arguments"),
        ("--jobs not a number", ["run", "--jobs", "x", ok], "--jobs"),
        ("--jobs -1", ["run"] + hs + ["--out", out, "--jobs", "-1", ok], "--jobs -1"),
        ("bench without --port or --tcp", ["bench", ok], "--port or --tcp"),
        ("unreachable bench", ["bench", "--tcp", "127.0.0.1:1", "--out", out, ok],
         "cannot connect"),
        ("bench --tcp garbage", ["bench", "--tcp", "garbage", "--out", out, ok], "HOST:PORT"),
        ("missing scenario", ["run"] + hs + ["--out", out, os.path.join(tmp, "nope.wsp")],
         "nope.wsp"),
        ("binary scenario", ["run"] + hs + ["--out", out, binary], "not a text file"),
        ("scenario with a NUL", ["run"] + hs + ["--out", out, nul], "control character"),
        ("a folder as scenario", ["run"] + hs + ["--out", out, tmp], "directory"),
        ("--out a file", ["run"] + hs + ["--out", afile, ok], "a file, not a folder"),
        ("--rate 0", ["run"] + hs + ["--out", out, "--rate", "0", ok], "--rate 0"),
        ("--rate nan", ["run"] + hs + ["--out", out, "--rate", "nan", ok], "--rate nan"),
        ("--units unknown", ["run"] + hs + ["--out", out, "--units", "nope", ok], "--units nope"),
        ("--host-sim missing", ["run", "--host-sim", os.path.join(tmp, "nohs"), "--out", out, ok],
         "nohs"),
        ("--limits missing", ["run"] + hs + ["--out", out, "--limits",
                                            os.path.join(tmp, "x.conf"), ok], "x.conf"),
        ("--limits binary", ["run"] + hs + ["--out", out, "--limits", binary, ok], "binary.wsp"),
        ("--set without =", ["run"] + hs + ["--out", out, "--set", "contact.model", ok],
         "NAME=VALUE"),
        ("--set unknown name", ["run"] + hs + ["--out", out, "--set", "nope.x=1", ok],
         "nope.x is not a parameter"),
        ("--set the runner's wsp", ["run"] + hs + ["--out", out, "--set", "wsp=off", ok],
         "runner's own"),
        ("--set adhesion.recovery", ["run"] + hs + ["--out", out, "--set",
                                                    "adhesion.recovery=1", ok], "runner's own"),
        ("report of a folder without runs", ["report", tmp], "no programme runs"),
        ("report of no folder", ["report", os.path.join(tmp, "none")], "not a folder"),
    ]
    for what, argv, word in cases:
        r = subprocess.run([sys.executable, PROG] + argv, capture_output=True, text=True,
                           timeout=120)
        last = r.stderr.strip().splitlines()[-1:]
        check(r.returncode == 2 and "error:" in r.stderr and word in r.stderr and
              "Traceback" not in r.stderr,
              f"refused: {what}: exit {r.returncode}, {last}")
    check(not os.path.exists(os.path.join(out, "runs", "plan.json")),
          "nothing was run for a refused command")


def release_bridge():
    """A release (valve out of fill) is not ended by a fill shorter than reapply_min_s: a valve
    out of fill for 2 s, then 3 x (30 ms fill, 1 s out), is one release of about 5.1 s; with a
    0.2 s fill in the middle it is two; the shipped limits define the threshold."""
    lim, _ = programme.load_limits(os.path.join(ROOT, "host-sim", "scenarios", "programme",
                                                "limits.conf"))
    gap = lim["reapply_min_s"]
    dt = 0.01
    seq = [1] * 200 + ([0] * 3 + [1] * 100) * 3
    t = [k * dt for k in range(len(seq) + 1)]
    flags = [bool(x) for x in seq] + [False]
    longest = max(d for _, _, d in programme.intervals(programme.bridge(flags, t, gap), t))
    check(abs(longest - 5.09) < 0.015, f"a release through 30 ms fills: {longest:.2f} s (5.09 s)")
    seq2 = [1] * 200 + [0] * 20 + [1] * 300
    t2 = [k * dt for k in range(len(seq2) + 1)]
    f2 = [bool(x) for x in seq2] + [False]
    longest2 = max(d for _, _, d in programme.intervals(programme.bridge(f2, t2, gap), t2))
    check(abs(longest2 - 3.0) < 0.015, f"a 0.2 s fill ends the release: {longest2:.2f} s (3.00 s)")
    # ten 10 ms samples of fill at float32 times (the CSV's): 0.1 s to the sample, not shorter
    import struct
    f32 = lambda x: struct.unpack("f", struct.pack("f", x))[0]
    seq3 = [1] * 200 + [0] * 10 + [1] * 300
    t3 = [f32(139.38 + k * dt) for k in range(len(seq3) + 1)]
    f3 = [bool(x) for x in seq3] + [False]
    fill = t3[210] - t3[200]
    longest3 = max(d for _, _, d in programme.intervals(programme.bridge(f3, t3, gap), t3))
    check(fill < gap and abs(longest3 - 3.0) < 0.015, f"a fill of {gap:g} s read as "
          f"{fill:.6f} s at float32 times ends the release: {longest3:.2f} s (3.00 s)")
    # a fill one sample short of gap_s may have lasted gap_s (09 rec0: the unit's 0.1 s fill
    # read as 0.09 s); two samples short it cannot have
    for n, ends in ((9, True), (8, False)):
        seq4 = [1] * 200 + [0] * n + [1] * 300
        t4 = [k * dt for k in range(len(seq4) + 1)]
        f4 = [bool(x) for x in seq4] + [False]
        longest4 = max(d for _, _, d in programme.intervals(programme.bridge(f4, t4, gap), t4))
        want = 3.0 if ends else (200 + n + 300) * dt
        check(abs(longest4 - want) < 0.015, f"a fill read as {n} samples "
              f"{'ends' if ends else 'does not end'} the release: {longest4:.2f} s ({want:.2f} s)")


def run_bits():
    """Every tools/*.py a README runs as `tools/NAME.py ...` is executable, with a shebang."""
    readmes = [os.path.join(ROOT, "README.md"), os.path.join(ROOT, "tools", "README.md")]
    named = set()
    for rm in readmes:
        if os.path.exists(rm):
            with open(rm) as f:
                named |= set(re.findall(r"(?<![\w/.])tools/(\w+\.py) ", f.read()))
    check("programme.py" in named, f"the READMEs run tools/programme.py directly ({len(named)} tools)")
    for name in sorted(named):
        path = os.path.join(ROOT, "tools", name)
        with open(path) as f:
            first = f.readline()
        check(os.access(path, os.X_OK) and first.startswith("#!"),
              f"tools/{name}: run bit and shebang")


def write(path, text):
    with open(path, "w") as f:
        f.write(text)


def whole_runner(tmp):
    dry, uni, own, short = (os.path.join(tmp, n + ".wsp") for n in ("dry", "uniform", "own", "short"))
    write(dry, "# Dry: 120 km/h emergency, no profile\nset train.v0 120\nset brake.mode emergency\n"
          "set wsp ref\n")
    write(uni, "# Uniform: mu 0.06 on the whole stop, 120 km/h emergency\nset train.v0 120\n"
          "set brake.mode emergency\nset wsp ref\ntrack -20 4000 0.06\n")
    write(own, "# Own recovery line: mu 0.06, 60 km/h, recovery off\nset train.v0 60\n"
          "set brake.mode emergency\nset wsp ref\nset adhesion.recovery 0\ntrack -20 4000 0.06\n")
    write(short, "# Short stretch: 300 m of mu 0.06, 120 km/h: the car leaves it\nset train.v0 120\n"
          "set brake.mode emergency\nset wsp ref\nset adhesion.recovery 0\ntrack -20 300 0.06\n")
    out = os.path.join(tmp, "report")
    r = subprocess.run([sys.executable, PROG, "run", "--host-sim", HOST_SIM, "--out", out,
                        "--units", "ref,off", dry, uni, own, short],
                       capture_output=True, text=True)
    print(r.stdout.strip())
    check(r.returncode == 0, f"programme run exit {r.returncode} {r.stderr.strip()[-300:]}")
    if r.returncode != 0:
        return
    with open(os.path.join(out, "results.csv")) as f:
        rows = {(row["unit"], row["scenario"], row["variant"]): row for row in csv.DictReader(f)}
    with open(os.path.join(out, "index.html")) as f:
        page = f.read()
    rd = os.path.join(out, "runs")

    d = rows[("ref", "dry", "run")]
    p = params(dry)
    s_cf = closed_form(p)
    print(f"dry: closed form {s_cf:.2f} m, s_ideal {d['s_ideal_m']} m, s {d['s_m']} m")
    check(abs(float(d["s_ideal_m"]) - s_cf) <= 1e-3 * s_cf, "dry s_ideal = closed form (0.1 %)")
    check(abs(float(d["s_m"]) - s_cf) <= 1e-2 * s_cf, "dry plant stop = closed form (1 %)")
    check(float(d["extension_pct"]) == 0.0, "dry extension 0 %")
    air = 2 * p["brake.p_emergency"] * p["brake.v_cyl"] / 101.325
    check(abs(float(d["air_l"]) - air) <= 1.0, f"dry air {d['air_l']} L = {air:.1f} L")
    check(d["locks"] == "0" and d["dumps"] == "0", "dry: no lock, no dump")

    pu = params(uni)
    tol = programme.load_limits(programme.os.path.join(programme.PROGRAMME, "limits.conf"))[0]["sref_tol"]
    for var in ("rec1", "rec0"):
        u = rows[("ref", "uniform", var)]
        s_cf = closed_form(pu, mu=0.06)
        print(f"uniform ({var}): closed form {s_cf:.2f} m, s_ideal {u['s_ideal_m']} m, "
              f"s_ref {u['s_ref_m']} m, s {u['s_m']} m, eta {u['eta']}, dumps {u['dumps']}")
        check(abs(float(u["s_ideal_m"]) - s_cf) <= 1e-3 * s_cf,
              f"uniform {var} s_ideal = v0^2/(2 g mu) with build-up (0.1 %)")
        for unit in ("ref", "off"):
            e = rows[(unit, "uniform", var)]["eta"]
            check(e != "-" and 0 < float(e) <= 1.0, f"uniform {var} {unit}: 0 < eta {e} <= 1")
        if var == "rec0":
            # without recovery nothing brakes better than every wheelset at its peak
            check(float(u["sref_ratio"]) <= 1 + tol, f"uniform {var}: s_ref / s "
                  f"{u['sref_ratio']} <= 1 + {tol:g}")
        elif float(u["sref_ratio"]) > 1 + tol:
            # with recovery the unit's slides clean the rail for the wheelsets behind, the ideal
            # brake's do not: the report must say the ideal was beaten, not hide it
            check(f"shorter than the ideal brake" in page.split(f"id='ref.uniform.{var}'")[1]
                  .split("<h2")[0], f"uniform {var}: s_ref / s {u['sref_ratio']} > 1 + {tol:g} "
                  "is flagged in the report")
        # dumps at step resolution: host-sim's summary, more than the 100 Hz samples show
        summ = programme.read_summary(os.path.join(rd, f"ref.uniform.{var}.txt"))
        steps = sum(int(summ[f"valve{k}_vent_cycles"]) for k in (1, 2))
        cols = programme.read_series(os.path.join(rd, f"ref.uniform.{var}.csv"))
        sampled = sum(len(programme.intervals([int(s) == 2 for s in cols[f"valve{k}"]],
                                              cols["t_s"])) for k in (1, 2))
        check(int(u["dumps"]) == steps and sampled < steps,
              f"uniform {var}: dumps {u['dumps']} = the model steps' {steps} (samples: {sampled})")
        o = rows[("off", "uniform", var)]
        check(o["result"] == "FAIL" and "locks" in o["failed"].split() and int(o["locks"]) > 0,
              f"uniform {var}, wsp off: FAIL on locks ({o['locks']})")
    # s_ref without recovery: the ideal brake at the peak mu on the patch, the closed form's
    # point mass with its load transfer and the creep at the peak (the plant's, 2 %)
    u0 = rows[("ref", "uniform", "rec0")]
    check(abs(float(u0["s_ref_m"]) - float(u0["s_ideal_m"])) <= 0.02 * float(u0["s_ideal_m"]),
          f"uniform rec0: s_ref {u0['s_ref_m']} m = s_ideal {u0['s_ideal_m']} m (2 %)")
    # lock events: listed with axle, time, speed, duration; marked on the unit's plots
    fig = programme.json.load(open(os.path.join(rd, "off.uniform.rec0.fig")))
    ev = fig["lock_events"]
    check(ev and all(set(e) >= {"axle", "t_s", "v_kmh", "dur_s"} and e["dur_s"] > 0.5 and
                     e["v_kmh"] > 5 for e in ev),
          f"off uniform rec0: {len(ev)} lock events with axle, start, speed, duration")
    own_rows = [k for k in rows if k[0] == "ref" and k[1] == "own"]
    check(own_rows == [("ref", "own", "rec0")],
          f"a scenario's own adhesion.recovery 0 is run only so: {own_rows}")
    check(programme.read_params(os.path.join(rd, "ref.own.rec0.params"))["adhesion.recovery"] == 0,
          "and host-sim ran it with adhesion.recovery 0")
    sh = rows[("ref", "short", "rec0")]
    check(sh["result"] == "INVALID" and "stretch" in sh["failed"],
          f"leaving the stretch before the stop: {sh['result']} ({sh['failed']}, s {sh['s_m']} m)")
    # the report
    commit = subprocess.run(["git", "-C", ROOT, "rev-parse", "HEAD"], capture_output=True,
                            text=True).stdout.strip()
    lim_path = os.path.join(programme.PROGRAMME, "limits.conf")
    sha = hashlib.sha256(open(lim_path, "rb").read()).hexdigest()
    version = subprocess.run([HOST_SIM, "--version"], capture_output=True, text=True).stdout.strip()
    for what, text in [("commit", commit), ("limits hash", sha), ("version", version),
                       ("unit", "wsp=ref"), ("date", "UTC"), ("dirty flag", "clean" if "(clean)"
                                                                in page else "dirty")]:
        check(text and text in page, f"report header: {what} {text[:40]}")
    n_ref = sum(1 for k in rows if k[0] == "ref")
    n_pass = sum(1 for k, v in rows.items() if k[0] == "ref" and v["result"] == "PASS")
    check(re.search(rf"<p class='top'>{n_pass}/{n_ref} pass(; FAIL: [^<]*)?(; INVALID: short.rec0)</p>",
                    page) is not None, f"top line {n_pass}/{n_ref} pass; FAIL: ...; INVALID: ...")
    lim, src = programme.load_limits(lim_path)
    check(all(f"<td class='l'>{k}</td><td>{lim[k]:g}</td><td class='l'>{src[k][0]}</td>" in page
              for k in lim), "every limit in the report with its source")
    check("Discrimination matrix" in page and page.count("<tr><td class='l'>off</td>") == 1 and
          page.index("Discrimination matrix") < page.index("<h2>Limits"),
          "the matrix heads the report, with a row for wsp off")
    m_off = page.split("<tr><td class='l'>off</td>")[1].split("</tr>")[0]
    m_ref = page.split("<tr><td class='l'>ref</td>")[1].split("</tr>")[0]
    cells_off = re.findall(r"<td><a class='(\w+)'[^>]*>\w+</a>(.*?)</td>", m_off)
    cells_ref = re.findall(r"<td><a class='(\w+)'[^>]*>\w+</a>(.*?)</td>", m_ref)
    # columns: dry, uniform, own, short (the order given)
    check([c[0] for c in cells_off][1:3] == ["FAIL", "FAIL"] and "locks" in cells_off[1][1] and
          "rec0" in cells_off[1][1] and "rec1" in cells_off[1][1],
          f"matrix: wsp off FAILs uniform (rec1 and rec0: locks) and own: {cells_off}")
    check(cells_ref and cells_ref[3][0] == "INVALID" and cells_ref[0][0] == "PASS",
          f"matrix: the reference PASSes dry, short is INVALID: {[c[0] for c in cells_ref]}")
    for rid in ("ref.uniform.rec1", "ref.uniform.rec0", "ref.dry.run"):
        check(f"id='{rid}'" in page and f"href='runs/{rid}.csv'" in page and
              f"href='runs/{rid}.params'" in page, f"index.html has {rid} with its CSV and "
              "parameters")
        for kind in ("time", "distance"):
            png = os.path.join(rd, f"{rid}.{kind}.png")
            check(os.path.exists(png) and os.path.getsize(png) > 10000 and
                  f"runs/{rid}.{kind}.png" in page, f"{rid} {kind} plot shown")
    check("http" not in page.replace("http-equiv", ""), "index.html needs no network")
    check("extension (%)" in page, "extension in %")
    # --strict: the unit under test has a FAIL or INVALID (short) -> 1; only the dry stop -> 0
    r = subprocess.run([sys.executable, PROG, "report", out, "--strict"], capture_output=True,
                       text=True)
    check(r.returncode == 1, f"--strict with a FAIL / INVALID run: exit {r.returncode}")
    out2 = os.path.join(tmp, "report-dry")
    r = subprocess.run([sys.executable, PROG, "run", "--host-sim", HOST_SIM, "--out", out2,
                        "--units", "ref", "--strict", dry], capture_output=True, text=True)
    check(r.returncode == 0 and "1/1 pass" in r.stdout, f"--strict, every run passes: exit "
          f"{r.returncode} {r.stdout.strip()[:60]}")


def runner_set(tmp):
    """--set NAME=VALUE reaches every run and its twins (clean rail, ideal brake) after the
    scenario's own lines, and the report's header says so: a scenario on Polach run on Kalker."""
    sc = os.path.join(tmp, "polach.wsp")
    write(sc, "# Polach: mu 0.06, 40 km/h, its own recovery off\nset train.v0 40\n"
          "set brake.mode emergency\nset wsp ref\nset contact.model polach\n"
          "set contact.polach wet\nset adhesion.own 1\nset adhesion.recovery 0\n"
          "track -20 4000 0.06\nat 1 fault 1a open\n")
    out = os.path.join(tmp, "report-set")
    r = subprocess.run([sys.executable, PROG, "run", "--host-sim", HOST_SIM, "--out", out,
                        "--units", "ref", "--set", "contact.model=kalker", "--set",
                        "adhesion.own=0", sc], capture_output=True, text=True)
    check(r.returncode == 0, f"run --set: exit {r.returncode} {r.stderr.strip()[-200:]}")
    if r.returncode != 0:
        return
    rd = os.path.join(out, "runs")
    runs = programme.load_plan(rd)["runs"]
    kinds = sorted(x["kind"] for x in runs)
    got = {x["kind"]: (programme.read_params(os.path.join(rd, x["rid"] + ".params"))
                       ["contact.model"],
                       programme.read_params(os.path.join(rd, x["rid"] + ".params"))
                       ["adhesion.own"]) for x in runs}
    check(kinds == ["dry", "ideal", "run"] and all(v == ("kalker", 0) for v in got.values()),
          f"--set contact.model=kalker adhesion.own=0 in every run and twin: {got}")
    page = open(os.path.join(out, "index.html")).read()
    check("--set contact.model=kalker --set adhesion.own=0" in page,
          "the report's header names the runner's --set flags")
    out2 = os.path.join(tmp, "report-noset")
    subprocess.run([sys.executable, PROG, "run", "--host-sim", HOST_SIM, "--out", out2,
                    "--units", "ref", sc], capture_output=True, text=True)
    p2 = programme.read_params(os.path.join(out2, "runs", "ref.polach.rec0.params"))
    check(p2["contact.model"] == "polach", f"without --set the scenario's own: "
          f"{p2['contact.model']}")


def summary_of(path, *sets):
    argv = [HOST_SIM] + [x for kv in sets for x in ("--set", kv)] + [path]
    r = subprocess.run(argv, capture_output=True, text=True, timeout=300)
    out = {}
    for ln in r.stdout.splitlines():
        k, eq, v = ln.partition("=")
        if eq and not ln.startswith("#"):
            out[k] = v
    out["#"] = [ln for ln in r.stdout.splitlines() if ln.startswith("# wsp:")]
    return out


def sensor_high(tmp):
    """Issue 24: axle 1's sensor reading 25 % high (its tooth wheel 125 teeth where the unit
    is configured with 100: host-sim/scenarios/sensor_high_125.wsp), on dry rail and on the
    programme's mu 0.06 (Polach wet, own recovery): the stop within 10 % of the same stop
    with a healthy sensor, the sensor reported failed (count and `# wsp:` line), the other
    axles protected (no lock, on dry rail no dump at all). The unit without plausibility
    (wsp.variant no_plausibility) must fail it: the check is run on it too."""
    dry = os.path.join(ROOT, "host-sim", "scenarios", "sensor_high_125.wsp")
    text = open(dry).read()
    low = os.path.join(tmp, "sensor_high_low.wsp")
    write(low, text + "set contact.model polach\nset contact.polach wet\nset adhesion.own 1\n"
          "track -20 4000 0.06\n")
    for name, path in (("dry", dry), ("mu 0.06", low)):
        healthy_path = os.path.join(tmp, "healthy.wsp")
        write(healthy_path, "\n".join(ln for ln in open(path).read().split("\n")
                                      if not ln.startswith("fault")) + "\n")
        healthy = float(summary_of(healthy_path)["stop_distance_m"])
        for variant in ("ref", "no_plausibility"):
            sm = summary_of(path, f"wsp.variant={variant}")
            s = float(sm["stop_distance_m"])
            reported = sm.get("wsp_sensor_faults") == "1" and any(
                "speed sensor of axle 1 failed" in ln for ln in sm["#"])
            locked = [float(sm[f"axle{i}_locked_time_s"]) for i in (2, 3, 4)]
            dumps = sum(int(sm[f"valve{k}_vent_cycles"]) for k in (1, 2))
            ok = s <= 1.10 * healthy and reported and max(locked) == 0.0 and \
                (name != "dry" or dumps == 0)
            print(f"sensor 25 % high, {name}, {variant}: stop {s:.1f} m against the healthy "
                  f"{healthy:.1f} m ({100 * (s / healthy - 1):+.1f} %), reported {reported}, "
                  f"axles 2-4 locked {max(locked):.2f} s, dumps {dumps}")
            if variant == "ref":
                check(ok, f"sensor 25 % high, {name}: the reference passes")
            else:
                check(not ok, f"sensor 25 % high, {name}: no_plausibility is caught")


def robust_05(tmp):
    """Issue 24: the reference's verdict on 05 (alternating 0.04 / 0.12 at 160 km/h, the
    programme's physics) does not hang on one rounding: over start speeds 160.001-160.004
    km/h (a bit-level perturbation of the chaotic closed loop), with and without recovery,
    every run passes with eta at least 0.83 (limit eta_min 0.80) and no lock. Main's unit
    (the fall bound on a_meas only where lower than a_learn) failed 4 of these 8 runs (eta
    0.786-0.793, one lock) and had the other 4 at 0.813-0.826: all 8 fail this check."""
    sc = os.path.join(programme.PROGRAMME, "05_alternating_004_012_160.wsp")
    etas = []
    for v0 in ("160.001", "160.002", "160.003", "160.004"):
        out = os.path.join(tmp, "robust05_" + v0)
        r = subprocess.run([sys.executable, PROG, "run", "--host-sim", HOST_SIM, "--out", out,
                            "--units", "ref", "--set", "train.v0=" + v0, sc],
                           capture_output=True, text=True)
        check(r.returncode == 0, f"05 at {v0} km/h: programme run exit {r.returncode} "
              f"{r.stderr.strip()[-300:]}")
        if r.returncode != 0:
            continue
        with open(os.path.join(out, "results.csv")) as f:
            for row in csv.DictReader(f):
                if row["unit"] != "ref":
                    continue
                eta = float(row["eta"]) if row["eta"] else 0.0
                etas.append(eta)
                print(f"05 at {v0} km/h, {row['variant']}: {row['result']} eta {row['eta']} "
                      f"s_ref/s {row['sref_ratio']} locks {row['locks']} trips {row['trips']}")
                check(row["result"] == "PASS" and eta >= 0.83 and row["locks"] == "0",
                      f"05 at {v0} km/h, {row['variant']}: passes, eta >= 0.83, no lock")
    check(len(etas) == 8, f"05: 8 runs of the reference ({len(etas)})")


def programme_03():
    """03's rear wheelsets on the patch from the start: every axleN_mu 0.025 in the first row."""
    sc = os.path.join(programme.PROGRAMME, "03_xlow_0025_120_emergency.wsp")
    with tempfile.NamedTemporaryFile(suffix=".csv") as f:
        subprocess.run([HOST_SIM, "--set", "sim.t_end=0.05", "--csv", f.name, sc],
                       capture_output=True, check=True)
        first = next(csv.DictReader(open(f.name)))
    mus = [float(first[f"axle{i}_mu"]) for i in range(1, 5)]
    check(mus == [0.025] * 4, f"03: every wheelset starts on the 0.025 patch: {mus}")


def main():
    eta_by_hand()
    release_bridge()
    run_bits()
    with tempfile.TemporaryDirectory() as tmp:
        refusals(tmp)
        programme_03()
        runner_set(tmp)
        sensor_high(tmp)
        robust_05(tmp)
        whole_runner(tmp)
    print(f"test_programme: {failures} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
