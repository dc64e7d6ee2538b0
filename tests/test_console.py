#!/usr/bin/env python3
"""Integration test of the live console: tools/wsp_console.py against host-sim --serve tcp,
its HTTP API with urllib, and its page driven in a real headless chromium (tests/cdp.py):

 1. API: /api/params lists exactly the parameters of `host-sim --params`, with the ranges
    and live flags of the registry; malformed requests (empty, two lines, bad JSON, a JSON
    array, non-ASCII, a form body, a foreign Origin or Host, wrong method, unknown path, an
    oversized body, a bad record switch, an unknown scenario) get their 4xx and change
    nothing (`params` on the link is the same before and after).
 2. The page: its table lists every parameter; a value typed into train.v0 and Enter sends
    `set` (checked with `get` on the link) and shows the OK; a refused value shows its ERR,
    the field returns to the value in force and `get` shows nothing changed.
 3. Scenario (c) sent from the shipped library (host-sim has no `at`: the console sends the
    1.0 s event itself), recording on, Run: while it runs the not-live parameters are locked
    and the live ones are not, the plots gain points and frames (none while frozen, the data
    still coming), the available adhesion (dashed mu per axle) among them, its values the
    friction the model met (axle 1 0.3, then 0.015 after the event), a second tab opened during
    the run sees the same state and the points so far; lines the console drops on purpose
    (--test-drop) are counted lost and drawn as gaps (pieces of line = series x (gaps + 1));
    wheelset 1 slides only after 1.0 s; the console sends the event with the line of 1.0 s
    and logs between which lines it took effect; the recording has host-sim --csv's header,
    a row per line received, and ends where batch runs with the event at those times end.
 4. The link lost (host-sim killed): both tabs say so, commands get 503; host-sim back on the
    same port: both tabs connected again.
 5. --bind on a non-loopback address says so.
 6. The firmware image under QEMU (USART2 on a TCP socket), through the API: scenario (c)
    sent as it is, its `at 1.0 set axle1.mu 0.015` queued by the firmware itself (`at`
    lists it), a run recorded: wheelset 1 slides only after 1.0 s.
 7. (between 2 and 3) From the page: a fault injected, one refused, all cleared; a scenario
    file chosen from disk with a bad line 3 is sent up to that line and no further.
 8. --port on host-sim's pty (the serial path): commands answered; the pty gone, said so.
A screenshot goes to build/test_console/console.png.

  tests/test_console.py --bench   measures instead: plot update rate and the latency from a
                                  telemetry line leaving host-sim (seen by a TCP tap between
                                  host-sim and the console) to the frame that draws it
"""
import json
import os
import re
import signal
import socket
import statistics
import subprocess
import sys
import threading
import time
import urllib.error
import urllib.request

from hostsim import HOST_SIM, SCEN, check, free_port, report, run
import cdp

OUT = "build/test_console"
CONSOLE = [sys.executable, "tools/wsp_console.py"]
SCEN_C = "c_emergency_low_adhesion_wsp.wsp"
QEMU_FW = "build/qemu/wsp-plant.elf"
DROP = [100, 101, 102, 300]   # sequence numbers the console drops on purpose: two gaps
children = []


def start(args, pattern, what, name):
    err = open(f"{OUT}/{name}.err", "w+")
    p = subprocess.Popen(args, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=err)
    children.append(p)
    end = time.monotonic() + 15
    while time.monotonic() < end:
        err.seek(0)
        m = re.search(pattern, err.read())
        if m:
            return p, m.group(1)
        if p.poll() is not None:
            break
        time.sleep(0.02)
    err.seek(0)
    raise RuntimeError(f"{what} did not start: {err.read()}")


def start_hostsim(port, speed):
    return start([HOST_SIM, "--serve-speed", f"{speed:g}", "--serve", f"tcp:127.0.0.1:{port}"],
                 r"serving on (\S+)", "host-sim", f"hostsim{len(children)}")[0]


def start_console(target_port, *extra):
    p, url = start([*CONSOLE, "--tcp", f"127.0.0.1:{target_port}", "--listen", "0", *extra],
                   r"wsp_console: (http://\S+)", "wsp_console", f"console{len(children)}")
    return p, url.rstrip("/")


def stop(p):
    if p.poll() is None:
        p.terminate()
        try:
            p.wait(timeout=5)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait(timeout=5)


def http(url, data=None, ctype="application/json", headers=None, method=None):
    """-> (status, decoded JSON or text)."""
    h = dict(headers or {})
    if data is not None:
        h["Content-Type"] = ctype
        if isinstance(data, str):
            data = data.encode("utf-8")
    req = urllib.request.Request(url, data=data, headers=h, method=method)
    try:
        with urllib.request.urlopen(req, timeout=20) as r:
            code, body = r.status, r.read()
    except urllib.error.HTTPError as e:
        code, body = e.code, e.read()
    try:
        return code, json.loads(body)
    except ValueError:
        return code, body.decode("latin-1")


def cmd(base, line):
    code, r = http(base + "/api/command", json.dumps({"line": line}))
    if code != 200:
        raise RuntimeError(f"{line}: HTTP {code} {r}")
    return r


def test_api(base, names):
    code, table = http(base + "/api/params")
    check(code == 200 and [p["name"] for p in table] == names,
          f"1. /api/params lists host-sim --params' parameters in order "
          f"({len(table) if isinstance(table, list) else table} vs {len(names)})")
    by = {p["name"]: p for p in table} if isinstance(table, list) else {}
    v0, mu1, mode = by.get("train.v0", {}), by.get("axle1.mu", {}), by.get("brake.mode", {})
    check(v0.get("unit") == "km/h" and v0.get("min") == "0" and v0.get("max") == "400" and
          v0.get("live") is False and v0.get("description") == "initial train speed",
          f"1. train.v0 as the registry has it: {v0}")
    check(mu1.get("live") is True and mode.get("choices") == ["off", "constant", "service",
                                                             "emergency"],
          f"1. axle1.mu live, brake.mode's choices: {mu1} {mode}")
    unit_sp = by.get("car.i_body", {}).get("unit")
    check(unit_sp == "kg m^2", f"1. a unit with a blank in it: {unit_sp!r}")
    before = cmd(base, "params")["lines"]
    host = base.split("//", 1)[1]
    bad = [
        ("empty", json.dumps({"line": "  "}), "application/json", {}, 400),
        ("two lines", json.dumps({"line": "set train.v0 50\nrun"}), "application/json", {}, 400),
        ("a CR inside", "set train.v0 50\rrun", "text/plain", {}, 400),
        ("bad JSON", '{"line": "get train.v0"', "application/json", {}, 400),
        ("a JSON array", '["get train.v0"]', "application/json", {}, 400),
        ("no line", json.dumps({"cmd": "run"}), "application/json", {}, 400),
        ("not a string", json.dumps({"line": 5}), "application/json", {}, 400),
        ("non-ASCII", json.dumps({"line": "set train.v0 5\u00b50"}), "application/json", {}, 400),
        ("a control byte", json.dumps({"line": "set train.v0 5\x080"}), "application/json", {},
         400),
        ("a form body", "line=run", "application/x-www-form-urlencoded", {}, 415),
        ("a foreign origin", json.dumps({"line": "run"}), "application/json",
         {"Origin": "http://example.com"}, 403),
        ("a foreign host (DNS rebinding)", json.dumps({"line": "run"}), "application/json",
         {"Host": "attacker.example:80"}, 403),
        ("too big", json.dumps({"line": "x" * 300000}), "application/json", {}, 413),
        ("too long a line", json.dumps({"line": "get " + "x" * 300}), "application/json", {},
         400),
    ]
    for what, body, ctype, hdr, want in bad:
        code, r = http(base + "/api/command", body, ctype, hdr)
        reason = r.get("error", "") if isinstance(r, dict) else ""
        check(code == want and reason, f"1. {what}: HTTP {code} (want {want}) {reason!r}")
    code, r = http(base + "/api/command")
    check(code == 405, f"1. GET /api/command: {code} {r}")
    code, r = http(base + "/api/nothing", "{}")
    check(code == 404, f"1. unknown API: {code} {r}")
    code, r = http(base + "/api/record", json.dumps({"on": "yes"}))
    check(code == 400, f"1. record switch not a boolean: {code} {r}")
    code, r = http(base + "/api/scenario", json.dumps({"name": "../../etc/passwd"}))
    check(code == 404, f"1. a scenario not in the library: {code} {r}")
    code, r = http(base + "/api/recordings/7.csv")
    check(code == 404, f"1. a recording that does not exist: {code}")
    refused = cmd(base, "set train.v0 500")
    check(refused["ok"] is False and refused["reply"].startswith("ERR 04"),
          f"1. a refused set is the emulator's ERR: {refused}")
    code, r = http(base + "/api/command", "get train.v0\n", "text/plain")
    check(code == 200 and r.get("reply") == "OK train.v0 100 km/h",
          f"1. a text/plain command line: {code} {r}")
    for text, why in (("set axle1.mu 0.2\nat 2 set train.v0 50\n", "only live parameters"),
                      ("set axle1.mu 0.2\nat 1_0 stop\n", "not a decimal number"),
                      ("set axle1.mu 0.2\nat 1 run\n", "set, stream, fault or stop")):
        code, r = http(base + "/api/scenario", json.dumps({"text": text, "filename": "t.wsp"}))
        last = r["results"][-1] if code == 200 and r.get("results") else {}
        events = http(base + "/api/state")[1]["events"]
        check(r.get("ok") is False and why in last.get("reply", "") and last.get("n") == 2 and
              events == [], f"1. a timed event the firmware would refuse, refused: {last} {events}")
    mu_in_force = next(ln.split()[1] for ln in before if ln.startswith("axle1.mu "))
    cmd(base, "set axle1.mu " + mu_in_force)  # back to the value in force before the requests
    after = cmd(base, "params")["lines"]
    check(after == before, "1. after the refused requests every parameter is as before")
    print(f"1. API: {len(names)} parameters, {len(bad) + 9} malformed requests refused")


def page_param(page, name):
    return page.js(f"(() => {{ const tr = document.querySelector('#ptable tr[data-name=\"{name}\"]');"
                   f" return tr ? [tr.querySelector('.pval').value, tr.cells[5].textContent,"
                   f" tr.cells[5].className, tr.querySelector('.pval').disabled] : null; }})()")


def test_page_params(page, base, names):
    rows = page.wait("(() => { const r = [...document.querySelectorAll('#ptable tbody tr')];"
                     " return r.length ? r.map(t => t.dataset.name) : null; })()",
                     what="the parameter table")
    check(rows == names, f"2. the page's table lists every parameter ({len(rows)} of {len(names)})")
    sel = "#ptable tr[data-name='train.v0'] .pval"
    page.type_into(sel, "80")
    got = page.wait("(() => { const c = document.querySelector(\"#ptable tr[data-name='train.v0']\")"
                    ".cells[5]; return c.textContent.startsWith('OK') || c.textContent.startsWith('ERR')"
                    " ? c.textContent : null; })()", what="the set reply")
    check(got == "OK train.v0 80", f"2. the set's reply beside the field: {got!r}")
    link = cmd(base, "get train.v0")["reply"]
    check(link == "OK train.v0 80 km/h", f"2. get on the link after the page's set: {link}")
    page.type_into(sel, "500")
    page.wait("document.querySelector(\"#ptable tr[data-name='train.v0']\").cells[5]"
              ".textContent.startsWith('ERR')", what="the refused set's ERR")
    value, reply, cls, _ = page_param(page, "train.v0")
    check(reply.startswith("ERR 04") and "err" in cls and value == "80",
          f"2. the refused value shows its ERR, the field keeps 80: {value!r} {reply!r} {cls!r}")
    link = cmd(base, "get train.v0")["reply"]
    check(link == "OK train.v0 80 km/h", f"2. the refused set changed nothing: {link}")
    page.type_into(sel, "1e400")
    page.wait("document.querySelector(\"#ptable tr[data-name='train.v0']\").cells[5]"
              ".textContent.startsWith('ERR')", what="an ERR for 1e400")
    page.type_into("#cmd", "set train.v0 nan", enter=True)
    r = page.wait("(() => { const t = document.getElementById('r-cmd').textContent;"
                  " return t.startsWith('ERR') ? t : null; })()", what="the command box's ERR")
    check(r.startswith("ERR 03"), f"2. the command box shows the emulator's ERR: {r!r}")
    page.js("(() => { const s = document.querySelector(\"#ptable tr[data-name='brake.mode'] .pval\");"
            " s.value = 'service'; s.dispatchEvent(new Event('change')); })()")
    page.wait("document.querySelector(\"#ptable tr[data-name='brake.mode']\").cells[5]"
              ".textContent.startsWith('OK')", what="the choice's reply")
    link = cmd(base, "get brake.mode")["reply"]
    check(link == "OK brake.mode service -", f"2. a choice made in the table: {link}")
    cmd(base, "set brake.mode emergency")
    check(page.wait("document.querySelector(\"#ptable tr[data-name='brake.mode'] .pval\").value"
                    " === 'emergency'", what="a set from elsewhere in the table"),
          "2. a set made elsewhere shows in the table")
    print(f"2. page: {len(rows)} rows; set 80 -> {got!r}; 500 -> {reply!r}")


def test_page_faults_file(page, base):
    def reply(el):
        return page.wait(f"(() => {{ const t = document.getElementById('{el}').textContent;"
                         f" return /^(OK|ERR)|scenario sent|first ERR/m.test(t) ? t : null; }})()",
                         what=f"a reply in #{el}")

    page.js("document.getElementById('r-fault').textContent = ''")
    page.js("document.getElementById('f-out').value = '2a';"
            " document.getElementById('f-kind').value = 'missing'")
    page.type_into("#f-args", "3 2", enter=False)
    page.click("#b-fault")
    r = reply("r-fault")
    check(r == "OK fault 2a", f"7. fault injection from the page: {r!r}")
    page.js("document.getElementById('r-fault').textContent = ''")
    page.type_into("#f-args", "3", enter=False)
    page.click("#b-fault")
    r = reply("r-fault")
    check(r.startswith("ERR"), f"7. a fault with an argument missing: {r!r}")
    page.js("document.getElementById('r-fault').textContent = ''")
    page.click("#b-fault-clear")
    r = reply("r-fault")
    check(r == "OK fault clear", f"7. Clear all: {r!r}")
    path = f"{OUT}/bad.wsp"
    with open(path, "w") as f:
        f.write("# a scenario with a mistake on line 3\nset train.v0 90\nset no.such 1\n"
                "set train.v0 70\n")
    page.set_files("#scen-file", [path])
    page.click("#b-scen-file")
    r = reply("r-scen")
    v0 = cmd(base, "get train.v0")["reply"]
    check("2: set train.v0 90 -> OK" in r and "3: set no.such 1 -> ERR 02" in r and
          "set train.v0 70" not in r and v0 == "OK train.v0 90 km/h",
          f"7. a file from disk, sent up to its first ERR (line 3): {r!r}, {v0}")
    print("7. page: fault set, refused and cleared; a scenario file stopped at its line 3")


def header_state(page):
    return page.js("(() => { const s = wspConsole.state(); return s ? {conn: s.conn.state,"
                   " run: s.run.state, text: document.getElementById('conn').textContent,"
                   " lost: +document.getElementById('c-lost').textContent,"
                   " lines: +document.getElementById('c-lines').textContent} : null; })()")


def test_run(browser, page, base, batch_header, batch_stop):
    page.js("document.getElementById('scen-lib').value = %s" % json.dumps(SCEN_C))
    page.click("#b-scen-lib")
    r = page.wait("(() => { const t = document.getElementById('r-scen').textContent;"
                  " return t.includes('scenario sent') || t.includes('ERR') ? t : null; })()",
                  what="the scenario's replies")
    check("scenario sent" in r, f"3. scenario (c) sent line by line: {r!r}")
    listed = cmd(base, "at")["lines"]
    ev = page.js("document.getElementById('events').textContent")
    check(listed == ["at 1 set axle1.mu 0.015", "OK at 1"] and ev == "",
          f"3. host-sim takes the `at` line itself, the console sends none: {listed} {ev!r}")
    v0 = page.wait("(() => { const v = wspConsole.params().find(p => p.name === 'train.v0');"
                   " return v && v.value === '100' ? v.value : null; })()",
                   what="train.v0 back to 100 from the scenario")
    check(v0 == "100", "3. the table shows the scenario's train.v0 100")
    page.click("#rec")
    page.wait("wspConsole.state().recording", what="recording on")
    page.type_into("#rate", "50", enter=False)
    page.click("#b-run")
    page.wait("wspConsole.state().run.state === 'running' && wspConsole.stats.points > 10",
              timeout=15, what="running with points")
    locked = page_param(page, "train.v0")[3]
    live_free = page_param(page, "axle1.mu")[3] is False
    check(locked and live_free, f"3. while running train.v0 is locked ({locked}), axle1.mu is "
                                f"not ({live_free})")
    mu_pts = "[1, 2, 3, 4].map(i => (wspConsole.stats.seriesPoints['p-adh'] || {})['mu ' + i] || 0)"
    s1 = page.js("[wspConsole.stats.points, wspConsole.stats.frames]")
    m1 = page.js(mu_pts)
    time.sleep(1.0)
    s2 = page.js("[wspConsole.stats.points, wspConsole.stats.frames]")
    m2 = page.js(mu_pts)
    check(s2[0] > s1[0] and s2[1] > s1[1], f"3. the plots gain points and frames: {s1} -> {s2}")
    check(all(b > a for a, b in zip(m1, m2)),
          f"3. the available adhesion (mu 1-4, dashed) gains points: {m1} -> {m2}")
    print(f"3. available adhesion points drawn per axle: {m1} -> {m2} over 1 s")
    page.click("#freeze")
    time.sleep(0.2)
    f1 = page.js("[wspConsole.stats.frames, wspConsole.recs().length]")
    time.sleep(0.5)
    f2 = page.js("[wspConsole.stats.frames, wspConsole.recs().length]")
    page.click("#freeze")
    check(f2[0] == f1[0] and f2[1] > f1[1],
          f"3. frozen: no frame drawn while records come in: {f1} -> {f2}")
    other = browser.open(base + "/")
    st = other.wait("(() => { const s = wspConsole.state(); return s && wspConsole.stats.points > 0"
                    " && document.querySelectorAll('#ptable tbody tr').length ? s : null; })()",
                    timeout=15, what="the second tab's state and points")
    check(st["run"]["state"] in ("running", "finished") and st["conn"]["state"] == "connected",
          f"3. a second tab sees the run: {st['run']['state']} {st['conn']['state']}")
    check(other.js("document.querySelector(\"#ptable tr[data-name='train.v0'] .pval\").value")
          == "100", "3. the second tab's table has the same values")
    page.call("Page.bringToFront")  # a hidden tab draws no frames
    page.wait("wspConsole.state().run.state === 'finished'", timeout=40, what="the end of the run")
    page.wait("(() => { const d = wspConsole.stats.drawn, r = wspConsole.recs();"
              " return d.length && d[d.length - 1][1] === r[r.length - 1].seq; })()",
              what="the last line of the run drawn")
    recs = page.js("wspConsole.recs().map(r => [r.seq, r.t, r.creep[0]])")
    mus = page.js("wspConsole.recs().map(r => [r.t, r.mu[0], r.mu[3]])")
    gaps = [b[0] for a, b in zip(recs, recs[1:]) if b[0] != a[0] + 1]
    segs = page.js("wspConsole.stats.segments['p-speed']")
    tx_drops = int(re.search(r"tx_drops=(\d+)", cmd(base, "status")["reply"]).group(1))
    hdr = header_state(page)
    check(103 in gaps and 301 in gaps, f"3. the dropped lines (100-102, 300) are gaps in the page's data: {gaps}")
    check(segs == 5 * (len(gaps) + 1),
          f"3. lost lines drawn as gaps: {segs} pieces of line = 5 series x ({len(gaps)} gaps + 1)")
    check(hdr["lost"] == len(DROP) + tx_drops,
          f"3. lost on the page {hdr['lost']} = {len(DROP)} dropped + {tx_drops} tx_drops")
    before = max(c for _, t, c in recs if t < 0.98)
    after = max(c for _, t, c in recs if 1.0 <= t < 2.0)
    check(before < 0.01 and after > 0.1,
          f"3. wheelset 1 slides only after the 1.0 s event: creep {before:.4f} / {after:.4f}")
    mu1_before = {m1 for t, m1, _ in mus if t < 0.98}
    mu1_after = {m1 for t, m1, _ in mus if t >= 1.5}  # the event takes effect by ~1.12 s
    mu4 = {m4 for _, _, m4 in mus}
    check(mu1_before == {0.3} and mu1_after == {0.015} and mu4 == {0.3},
          f"3. the page's mu is what the model met: axle 1 {mu1_before} then {mu1_after} "
          f"after the 1.0 s event, axle 4 {mu4}")
    x, y = page.center("#p-speed")
    page.call("Input.dispatchMouseEvent", type="mouseMoved", x=x, y=y)
    ro = page.wait("wspConsole.stats.readout['p-speed']", what="the cursor readout")
    t_cur = float(ro[0].split()[1])
    want = page.js(f"(() => {{ const r = wspConsole.recs().reduce((a, b) => Math.abs(b.t - {t_cur})"
                   f" < Math.abs(a.t - {t_cur}) ? b : a); return 'train ' + +r.v.toPrecision(4); }})()")
    check(ro[1] == want and 0 < t_cur < 41, f"3. the cursor reads the sample under it: {ro[:2]} "
                                            f"vs {want}")
    other_n = other.js("wspConsole.recs().length")
    check(other_n == len(recs), f"3. both tabs hold the same run: {other_n} vs {len(recs)}")
    page.click("#rec")
    page.wait("!wspConsole.state().recording", what="recording off")
    code, lst = http(base + "/api/recordings")
    check(code == 200 and len(lst) == 1, f"3. one recording: {lst}")
    code, csv = http(base + lst[0]["url"]) if lst else (0, "")
    lines = csv.strip().split("\n") if isinstance(csv, str) else []
    check(lines and lines[0] == batch_header, "3. the recording has host-sim --csv's header")
    check(len(lines) - 1 == hdr["lines"], f"3. a row per line received: {len(lines) - 1} rows, "
                                          f"{hdr['lines']} lines")
    # host-sim runs the 1.0 s event itself, at the step of 1.0 s: the run is the batch run,
    # and its last line (the stop) is the batch run's stop distance to the telemetry's mm.
    x_end = float(lines[-1].split(",")[1]) if len(lines) > 1 else 0
    log = [l["text"] for l in http(base + "/api/state")[1]["log"] if l["kind"] == "timed event"]
    check(abs(x_end - batch_stop) <= 0.0015,
          f"3. the recording stops where the batch run does: {x_end} vs {batch_stop} m")
    check(log == [], f"3. no timed event sent by the console: {log}")
    page.screenshot(f"{OUT}/console.png")
    with open(f"{OUT}/console.png", "rb") as f:
        magic = f.read(8)
    check(magic == b"\x89PNG\r\n\x1a\n", f"3. screenshot {OUT}/console.png")
    print(f"3. run of (c): {hdr['lines']} lines, lost {hdr['lost']} ({tx_drops} tx_drops), "
          f"gaps at {gaps}, {segs} pieces in the speed plot, stop {x_end} m (batch with the "
          f"event at 1.0 s: {batch_stop} m)")
    return other


def test_reconnect(pages, base, hostsim, port):
    stop(hostsim)
    for i, p in enumerate(pages):
        t = p.wait("(() => { const s = wspConsole.state(); return s.conn.state === 'disconnected'"
                   " ? document.getElementById('conn').textContent : null; })()", timeout=10,
                   what="the lost link on the page")
        check(t.startswith("disconnected"), f"4. tab {i + 1} shows the lost link: {t!r}")
    code, r = http(base + "/api/command", json.dumps({"line": "status"}))
    check(code == 503, f"4. a command without a link: {code} {r}")
    hostsim = start_hostsim(port, 10)
    for i, p in enumerate(pages):
        p.wait("wspConsole.state().conn.state === 'connected'", timeout=10,
               what="the link back on the page")
    r = cmd(base, "get train.v0")["reply"]
    check(r == "OK train.v0 100 km/h", f"4. commands work again on the new host-sim: {r}")
    print("4. link lost and back: both tabs followed")
    return hostsim


def test_bind():
    p = subprocess.Popen([*CONSOLE, "--tcp", "127.0.0.1:9", "--listen", "0", "--bind", "0.0.0.0"],
                         stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                         stderr=subprocess.PIPE, text=True)
    children.append(p)
    line = p.stderr.readline()
    stop(p)
    check("NOT loopback only" in line, f"5. --bind 0.0.0.0 says so: {line.strip()!r}")


def test_qemu():
    port = free_port()
    qemu = subprocess.Popen(["qemu-system-arm", "-M", "netduinoplus2", "-display", "none",
                             "-monitor", "none", "-serial", "null", "-serial",
                             f"tcp:127.0.0.1:{port},server=on,wait=off", "-semihosting-config",
                             "enable=on,target=native", "-kernel", QEMU_FW],
                            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                            stderr=open(f"{OUT}/qemu.err", "w"))
    children.append(qemu)
    end = time.monotonic() + 10
    while True:  # QEMU listens once it has loaded the image
        try:
            socket.create_connection(("127.0.0.1", port), timeout=1).close()
            break
        except OSError:
            if time.monotonic() > end or qemu.poll() is not None:
                raise RuntimeError("QEMU did not open its serial socket")
            time.sleep(0.05)
    console, base = start_console(port)
    end = time.monotonic() + 20
    while http(base + "/api/state")[1]["conn"]["state"] != "connected":
        if time.monotonic() > end:
            raise RuntimeError("the console did not connect to the firmware")
        time.sleep(0.1)
    st = http(base + "/api/state")[1]["conn"]
    check(st["timed_events"] is True, f"6. the firmware takes `at` lines: {st}")
    code, r = http(base + "/api/scenario", json.dumps({"name": SCEN_C}))
    at = [x for x in r.get("results", []) if x["command"].startswith("at 1.0")]
    check(code == 200 and r["ok"] and r["console_events"] == 0 and at and
          at[0]["reply"] == "OK at 1.0 set axle1.mu 0.015",
          f"6. (c) sent as it is, `at` answered by the firmware: {code} {at}")
    listed = cmd(base, "at")["lines"]
    check(listed == ["at 1 set axle1.mu 0.015", "OK at 1"], f"6. `at` lists it: {listed}")
    http(base + "/api/record", json.dumps({"on": True}))
    cmd(base, "stream 20")
    cmd(base, "run")
    end = time.monotonic() + 30
    while http(base + "/api/state")[1]["run"]["t"] < 2.0:
        if time.monotonic() > end:
            raise RuntimeError("the firmware's run did not reach 2 s")
        time.sleep(0.1)
    cmd(base, "stop")
    http(base + "/api/record", json.dumps({"on": False}))
    lst = http(base + "/api/recordings")[1]
    csv = http(base + lst[-1]["url"])[1] if lst else ""
    rows = [line.split(",") for line in csv.strip().split("\n")[1:]] if csv else []
    ci = 4  # t_s, x_m, v_train_kmh, axle1_v_kmh, axle1_creep
    before = max((float(r[ci]) for r in rows if float(r[0]) < 0.98), default=-1)
    after = max((float(r[ci]) for r in rows if 1.0 <= float(r[0])), default=-1)
    check(0 <= before < 0.01 and after > 0.1,
          f"6. firmware: wheelset 1 slides only after its 1.0 s event: {before} / {after}")
    print(f"6. firmware under QEMU: {len(rows)} rows recorded, creep {before:.4f} / {after:.4f}")
    stop(console)
    stop(qemu)


def test_pty():
    srv, pty = start([HOST_SIM, "--serve", "pty"], r"serving on (\S+)", "host-sim pty", "pty")
    console, base = start([*CONSOLE, "--port", pty, "--listen", "0"],
                          r"wsp_console: (http://\S+)", "wsp_console", "console_pty")
    base = base.rstrip("/")
    end = time.monotonic() + 10
    while http(base + "/api/state")[1]["conn"]["state"] != "connected":
        if time.monotonic() > end:
            raise RuntimeError("the console did not connect to the pty")
        time.sleep(0.05)
    r = cmd(base, "get train.v0")["reply"]
    check(r == "OK train.v0 100 km/h", f"8. --port on host-sim's pty: {r}")
    stop(srv)
    end = time.monotonic() + 10
    while http(base + "/api/state")[1]["conn"]["state"] != "disconnected":
        if time.monotonic() > end:
            break
        time.sleep(0.05)
    st = http(base + "/api/state")[1]["conn"]
    check(st["state"] == "disconnected" and (pty in st["reason"] or "closed" in st["reason"]),
          f"8. the pty gone: {st['state']}: {st['reason']}")
    print(f"8. serial path on {pty}: {r}; then {st['reason']}")
    stop(console)


def main_test():
    os.makedirs(OUT, exist_ok=True)
    names = [line.split()[0] for line in run("--params").stdout.splitlines() if line.strip()]
    batch = run("--csv", f"{OUT}/batch_c.csv", SCEN + SCEN_C)
    batch_stop = float(re.search(r"stop_distance_m=(\S+)", batch.stdout).group(1))
    with open(f"{OUT}/batch_c.csv") as f:
        batch_header = f.readline().strip()
    port = free_port()
    hostsim = start_hostsim(port, 5)
    console, base = start_console(port, "--test-drop", ",".join(map(str, DROP)))
    http(base + "/api/state")
    end = time.monotonic() + 10
    while http(base + "/api/state")[1]["conn"]["state"] != "connected":
        if time.monotonic() > end:
            raise RuntimeError("the console did not connect")
        time.sleep(0.05)
    test_api(base, names)
    browser = cdp.Browser(log=open(f"{OUT}/chromium.err", "w"))
    try:
        page = browser.open(base + "/")
        test_page_params(page, base, names)
        test_page_faults_file(page, base)
        other = test_run(browser, page, base, batch_header, batch_stop)
        hostsim = test_reconnect([page, other], base, hostsim, port)
    finally:
        browser.close()
    test_bind()
    test_qemu()
    test_pty()


# ---- bench: plot update rate and latency -----------------------------------------------------

class Tap:
    """A TCP relay between host-sim and the console that notes when each telemetry line
    leaves host-sim (read from its socket): seq -> wall time in ms."""

    def __init__(self, target_port):
        self.lsock = socket.socket()
        self.lsock.bind(("127.0.0.1", 0))
        self.lsock.listen(1)
        self.port = self.lsock.getsockname()[1]
        self.target = target_port
        self.seen = {}
        threading.Thread(target=self._serve, daemon=True).start()

    def _serve(self):
        c, _ = self.lsock.accept()
        s = socket.create_connection(("127.0.0.1", self.target))
        for sk in (c, s):
            sk.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        threading.Thread(target=self._pipe, args=(c, s), daemon=True).start()
        buf, run_no, last_t = b"", 0, None
        while True:
            data = s.recv(65536)
            if not data:
                break
            now = time.time() * 1000.0
            c.sendall(data)
            buf += data
            *lines, buf = buf.split(b"\n")
            for line in lines:
                m = re.match(rb"\$T,(\d+),(\d+),", line)
                if m:
                    seq, t_us = int(m.group(1)), int(m.group(2))
                    if last_t is None or t_us < last_t:
                        run_no += 1
                    last_t = t_us
                    self.seen[(run_no, seq)] = now

    @staticmethod
    def _pipe(a, b):
        while True:
            data = a.recv(65536)
            if not data:
                break
            b.sendall(data)


def main_bench():
    os.makedirs(OUT, exist_ok=True)
    port = free_port()
    start_hostsim(port, 1)
    tap = Tap(port)
    console, base = start_console(tap.port)
    end = time.monotonic() + 10
    while http(base + "/api/state")[1]["conn"]["state"] != "connected":
        if time.monotonic() > end:
            raise RuntimeError("the console did not connect")
        time.sleep(0.05)
    browser = cdp.Browser(log=open(f"{OUT}/chromium.err", "w"))
    out = []
    try:
        page = browser.open(base + "/")
        page.wait("wspConsole.params().length", what="the table")
        for rate in (50, 200, 1000):
            cmd(base, "stop")
            cmd(base, "reset")
            cmd(base, f"stream {rate}")
            page.js("wspConsole.stats.drawn = []; wspConsole.stats.frames = 0;"
                    " wspConsole.stats.firstFrame = null; 1")
            cmd(base, "run")
            time.sleep(8.0)
            cmd(base, "stop")
            time.sleep(0.5)
            st = page.js("({frames: wspConsole.stats.frames, first: wspConsole.stats.firstFrame,"
                         " last: wspConsole.stats.lastFrame, drawn: wspConsole.stats.drawn,"
                         " drawMs: wspConsole.stats.drawMs})")
            lat = sorted(d - tap.seen[(r, s)] for r, s, _, d in st["drawn"] if (r, s) in tap.seen)
            con = sorted(d - rx for _, _, rx, d in st["drawn"])
            fps = (st["frames"] - 1) / ((st["last"] - st["first"]) / 1000.0)
            q = lambda v, p: v[min(len(v) - 1, int(p * len(v)))]
            out += [f"console_plot_hz_at_{rate}hz={fps:.1f}",
                    f"console_latency_ms_at_{rate}hz_median={statistics.median(lat):.1f}",
                    f"console_latency_ms_at_{rate}hz_p95={q(lat, 0.95):.1f}",
                    f"console_latency_ms_at_{rate}hz_max={lat[-1]:.1f}",
                    f"console_latency_console_to_frame_ms_at_{rate}hz_median="
                    f"{statistics.median(con):.1f}",
                    f"console_points_measured_at_{rate}hz={len(lat)}"]
    finally:
        browser.close()
        for p in children:
            stop(p)
    print("\n".join(out))


if __name__ == "__main__":
    try:
        if sys.argv[1:] == ["--bench"]:
            main_bench()
            sys.exit(0)
        t0 = time.monotonic()
        try:
            main_test()
        except (cdp.CdpError, RuntimeError) as e:
            check(False, f"console test aborted: {e}")
        print(f"console test: {time.monotonic() - t0:.1f} s")
    finally:
        for p in children:
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
                try:
                    p.wait(timeout=5)
                except subprocess.TimeoutExpired:
                    p.kill()
    report("test_console")
