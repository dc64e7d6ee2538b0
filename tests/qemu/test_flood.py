#!/usr/bin/env python3
"""make flood-test: the firmware image's serial link under load (qemu-system-arm 7.2).

The QEMU platform's transmitter sends at the configured baud rate (hal/qemu/uart_pace.c), so
the link meets the board's back-pressure: a host that sends faster than the replies and the
telemetry can leave overflows the firmware's receive buffer, and a stream faster than the
link cannot be carried whole.

1. 400 pairs of a distinct `set axle1.mu` and a `status` (400 bytes of reply each) written
   without reading the replies (a writer thread; the reader starts a second later): the
   receive buffer overflows. Every line is answered in order with its own OK or falls in a
   stretch refused with the one ERR that says bytes were lost; no spliced line reaches the
   command parser; no line vanishes without an ERR; no reply is dropped; axle1.mu ends at
   the value of the last set answered OK.
2. A 10 kB paste of distinct `set axle1.mu` lines during a run streaming at 500 Hz (the link full of telemetry), without
   waiting for replies, accounted the same way; the loss counted in status rx_lost and cpu
   rx_lines_refused, TLM_IO_LOSS set.
3. The run's last telemetry line (FINISHED) arrives at stream rates far above what the link
   carries (150 and 500 Hz at 115200 baud: about 80 lines/s fit).
5. link.baud: a rate the divider misses by over 2 % refused with the reachable ones named;
   115200 and 921600 taken after their reply (cpu link_baud), the telemetry at stream 1000
   never more than 10 bits per byte allow, per second of the firmware's clock (the exact
   drain time at each rate is hal/qemu/selftest.c's); stored with save; at boot 2 s at 115200 first, a line end then
   keeps 115200 until reset.
4. One order on every target: `run` replies `OK run` before the first telemetry line (the
   state at t = 0) and before any `#` line of the run, as host-sim --serve does.
"""
import argparse
import os
import sys
import threading
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
import bench_fw  # noqa: E402  (FwLink, kv)
from test_qemu import check, counts  # noqa: E402  (the same counting as make qemu-test)

FLOOD = 400
LOST = "ERR 06 bytes lost in reception"
PASTE_BYTES = 10000


def write_async(link, data):
    t = threading.Thread(target=lambda: (link.p.stdin.write(data), link.p.stdin.flush()))
    t.start()
    return t


def read_replies(link, writer, quiet_s=2.0):
    """Every OK/ERR line until the writer is done and no reply came for quiet_s (telemetry
    and '#' lines may go on)."""
    got = []
    last = time.monotonic()
    while writer.is_alive() or time.monotonic() - last < quiet_s:
        line = link.readline(0.2)
        if line is not None and (line.startswith("OK") or line.startswith("ERR")):
            got.append(line)
            last = time.monotonic()
    return got


def account(sent, replies, reply_of, skip=lambda r: False):
    """Match replies to the lines sent, in order. reply_of(k) is line k's OK. Returns
    (answered, covered, spliced, uncovered): lines with their own OK, lines without one in a
    stretch that got a loss ERR, replies that are neither (spliced lines that reached the
    parser, or an OK out of order), and lines that vanished without an ERR."""
    index = {reply_of(k): k for k in range(sent)}
    answered, spliced, uncovered, covered = 0, 0, 0, 0
    last = -1        # the last line answered
    err_since = False
    for r in replies + [None]:
        if r is not None and skip(r):
            continue
        k = sent if r is None else index.get(r)
        if r is not None and r.startswith(LOST):
            err_since = True
            continue
        if k is None or k <= last:
            spliced += 1
            continue
        gap = k - last - 1
        if gap:
            if err_since:
                covered += gap
            else:
                uncovered += gap
        err_since = False
        if r is not None:
            answered += 1
        last = k
    return answered, covered, spliced, uncovered


def mu_line(k):
    return "set axle1.mu 0.%04d" % (1000 + k)


def mu_reply(k):
    return "OK axle1.mu " + ("%.4f" % ((1000 + k) / 10000.0)).rstrip("0").rstrip(".")


def is_status(r):
    return r.startswith("OK state=")


def test_flood(link):
    """Pairs of a distinct set and a status (a 20-byte line and a 400-byte reply) sent
    without reading: the paced transmitter cannot keep up, the receive buffer overflows."""
    data = "".join(mu_line(k) + "\rstatus\r" for k in range(FLOOD)).encode()
    t0 = time.monotonic()
    writer = write_async(link, data)
    time.sleep(1.0)  # nobody reads: the replies pile up in the link
    got = read_replies(link, writer)
    writer.join(10)
    wall = time.monotonic() - t0
    answered, covered, spliced, uncovered = account(FLOOD, got, mu_reply, is_status)
    errs = sum(1 for l in got if l.startswith(LOST))
    statuses = sum(1 for l in got if is_status(l))
    last = max((k for k in range(FLOOD) if mu_reply(k) in got), default=None)
    link.send("")  # a line end: the end of a line refused for lost bytes, else an empty line
    cpu, _ = link.cmd("cpu")
    cp = bench_fw.kv(cpu or "")
    print("     %d set + status pairs (%d bytes) sent without reading, %.1f s: %d sets answered, "
          "%d status, %d lines refused in %d ERR stretches, %d spliced reached the parser, "
          "%d vanished; reply_drops=%s rx_lines_refused=%s" %
          (FLOOD, len(data), wall, answered, statuses, covered, errs, spliced, uncovered,
           cp.get("reply_drops"), cp.get("rx_lines_refused")))
    check(errs > 0, "the receive buffer overflowed (%d loss ERR): the test meets the loss" % errs)
    check(spliced == 0, "no spliced line reached the command parser (%d)" % spliced)
    check(uncovered == 0, "no line vanished without an ERR (%d)" % uncovered)
    check(answered + covered == FLOOD, "every set answered OK or refused: %d + %d = %d" %
          (answered, covered, FLOOD))
    check(cp.get("reply_drops") == "0", "no reply dropped: the main loop waits for the paced "
          "UART (%s)" % cp.get("reply_drops"))
    check(int(cp.get("rx_lines_refused", -1)) >= errs,
          "refused lines counted: rx_lines_refused=%s >= %d" % (cp.get("rx_lines_refused"), errs))
    reply, _ = link.cmd("get axle1.mu")
    want = mu_reply(last).split()[-1] if last is not None else "-1"
    check(reply is not None and reply.split()[2:3] == [want],
          "axle1.mu is the value of the last set answered OK (%r, want %s)" % (reply, want))
    link.cmd("set axle1.mu -1")


def start_run(link, t_end, rate):
    for line in ("set sim.t_end %g" % t_end, "stream %g" % rate):
        reply, _ = link.cmd(line)
        check(reply is not None and reply.startswith("OK"), "%s -> %r" % (line, reply))
    n = len(link.transcript)
    reply, _ = link.cmd("run")
    check(reply == "OK run", "run -> %r" % reply)
    return n


def test_paste(link, size):
    n_lines = size // (len(mu_line(0)) + 1)
    data = "".join(mu_line(k) + "\r" for k in range(n_lines)).encode()
    start_run(link, 60, 500)
    t0 = time.monotonic()
    writer = write_async(link, data)
    got = read_replies(link, writer)
    writer.join(10)
    wall = time.monotonic() - t0
    link.send("")  # a line end: the end of a line refused for lost bytes, else an empty line
    reply, _ = link.cmd("status")
    st = bench_fw.kv(reply or "")
    cpu, _ = link.cmd("cpu")
    cp = bench_fw.kv(cpu or "")
    link.cmd("stop")
    answered, covered, spliced, uncovered = account(n_lines, got, mu_reply)
    errs = sum(1 for l in got if l.startswith(LOST))
    print("     %d lines (%d bytes) pasted into a run at 500 Hz in %.1f s: %d answered OK, "
          "%d refused in %d ERR stretches, %d spliced reached the parser, %d vanished; "
          "rx_lost=%s rx_lines_refused=%s" %
          (n_lines, len(data), wall, answered, covered, errs, spliced, uncovered,
           st.get("rx_lost"), cp.get("rx_lines_refused")))
    check(spliced == 0, "no spliced line reached the command parser (%d)" % spliced)
    check(uncovered == 0, "no line vanished without an ERR (%d)" % uncovered)
    check(answered + covered == n_lines, "every line answered OK or refused: %d + %d = %d" %
          (answered, covered, n_lines))
    lost = int(st.get("rx_lost", -1))
    check((errs > 0) <= (lost > 0) and int(cp.get("rx_lines_refused", -1)) >= errs,
          "the loss counted: rx_lost=%d, rx_lines_refused=%s, %d ERR" %
          (lost, cp.get("rx_lines_refused"), errs))
    check(errs == 0 or int(st.get("status", "0"), 16) & 0x0100,
          "TLM_IO_LOSS set in status (%s)" % st.get("status"))
    reply, _ = link.cmd("set axle1.mu -1")
    check(reply == "OK axle1.mu -1", "the link works after the paste (%r)" % reply)


def test_final_line(link, rate, runs):
    got = 0
    for _ in range(runs):
        start_run(link, 0.3, rate)
        last = link.wait_finished(20)
        got += last is not None
        if last is None:
            link.cmd("stop")
    check(got == runs, "stream %g at 115200 baud: the FINISHED line arrived in %d of %d runs"
          % (rate, got, runs))


def test_run_order(link):
    # refused at its time (channel B is off), so the step reports it with a '#' line at t = 0
    reply, _ = link.cmd("at 0 fault 1b open")
    check(reply == "OK at 0 fault 1b open", "a timed event refused at its time queued (%r)" % reply)
    n = start_run(link, 0.1, 100)
    link.wait_finished(60)
    after = link.transcript[n:]
    first_tlm = next((i for i, l in enumerate(after) if l.startswith("$T")), None)
    first_info = next((i for i, l in enumerate(after) if l.startswith("#")), len(after))
    check(first_tlm is not None and after.index("OK run") < min(first_tlm, first_info) and
          after[first_tlm].startswith("$T,0,0,"),
          "OK run before the first telemetry line, seq 0 at t = 0 (%r)" % after[:2])
    check(first_info < len(after) and after[first_info].startswith("# at: ERR 07"),
          "the timed event's refusal reported (%r)" % after[first_info:first_info + 1])
    reply, _ = link.cmd("stop")
    check(reply is not None and reply.startswith("ERR 07"), "stop when nothing runs: %r" % reply)
    link.cmd("at clear")


def uptime_ms(link):
    cpu, _ = link.cmd("cpu")
    return int(bench_fw.kv(cpu or "").get("uptime_ms", -1))


def telemetry_rate(link, rate, t_end):
    """At stream RATE over a run of t_end s: telemetry lines and bytes per second of the
    firmware's own clock (uptime, TIM2: the clock the UART is paced on, exact under -icount;
    no wall time), the mean line length and tx_drops (lines the link could not take)."""
    t0 = uptime_ms(link)
    n = start_run(link, t_end, rate)
    link.wait_finished(60)
    t1 = uptime_ms(link)
    st = bench_fw.kv(link.cmd("status")[0] or "")
    lines = [l for l in link.transcript[n:] if l.startswith("$T")]
    nbytes = sum(len(l) + 2 for l in lines)
    s = (t1 - t0) / 1000.0
    return len(lines) / s, nbytes / s, nbytes / max(1, len(lines)), int(st.get("tx_drops", -1))


def set_baud(link, baud):
    """`set link.baud BAUD` as a host does it: after the OK it changes its own port's rate,
    then sends a bare line end (README: the USART is off for the switch, so a byte arriving
    in that moment is lost, and anything sent before the host's own switch would be garbage
    on a real line). The empty line gets no reply."""
    reply, _ = link.cmd("set link.baud %d" % baud)
    time.sleep(0.1)
    link.send("")
    return reply


def test_speed(link):
    """link.baud: refused where the divider misses by over 2 %, taken after its reply, the
    telemetry a rate carries, kept by save, and the boot window back to 115200."""
    reply, _ = link.cmd("set link.baud 1950000")
    check(reply is not None and reply.startswith("ERR 04 link.baud 1950000") and
          " 921600" in reply and " 2000000" in reply,
          "a rate 2.1 %% off at 42 MHz refused, the reachable ones listed (%r)" % reply)
    figures = {}
    for baud in (115200, 921600):
        reply = set_baud(link, baud)
        check(reply == "OK link.baud %d" % baud, "set link.baud %d -> %r" % (baud, reply))
        cpu, _ = link.cmd("cpu")
        check(bench_fw.kv(cpu or "").get("link_baud") == str(baud),
              "the UART runs at %d after the reply (cpu %s)" % (baud, bench_fw.kv(cpu or "").get("link_baud")))
        lps, bps, mean, drops = telemetry_rate(link, 1000, 1.0)
        figures[baud] = lps
        print("     link.baud %d: %.0f telemetry lines/s (%.0f bytes/s, %.0f-byte lines) at "
              "stream 1000, %d dropped" % (baud, lps, bps, mean, drops))
        check(0 < bps <= baud / 10.0 * 1.01,
              "at %d baud the link carries at most 10 bits per byte (%.0f of %.0f bytes/s)"
              % (baud, bps, baud / 10.0))
    set_baud(link, 115200)


def test_boot_window(link):
    """link.baud 921600 stored, a reset: 2 s at 115200 first; first without a line end, then
    with one."""
    set_baud(link, 921600)
    for keep in (False, True):
        reply, _ = link.cmd("save")
        check(reply == "OK save", "save with link.baud 921600 (%r)" % reply)
        link.cmd("selftest watchdog")
        info = link.wait_for(lambda l: l.startswith("# link: link.baud 921600 (stored)"), 20)
        check(info is not None, "the boot says it takes the stored rate in 2 s (%r)" % info)
        if keep:
            link.send("")
        link.wait_ready(20)
        cpu, _ = link.cmd("cpu")
        want = "115200" if keep else "921600"
        check(bench_fw.kv(cpu or "").get("link_baud") == want,
              "after the boot window (%s): %s baud (cpu %s)" %
              ("a line end sent" if keep else "nothing sent", want,
               bench_fw.kv(cpu or "").get("link_baud")))
        if keep:
            check(any(l.startswith("# link: staying at 115200") for l in link.info),
                  "the boot says it stays at 115200")
    for line in ("set link.baud 115200", "save"):
        link.cmd(line)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--qemu", default="qemu-system-arm")
    ap.add_argument("--fw-elf", default="build/qemu/wsp-plant.elf")
    ap.add_argument("--only", help="run only this test (flood, paste, final, order)")
    ap.add_argument("--paste-bytes", type=int, default=PASTE_BYTES,
                    help="size of the paste into a run (%d)" % PASTE_BYTES)
    a = ap.parse_args()
    print("== firmware image: serial link under load (UART paced at 115200 baud)")
    link = bench_fw.FwLink(a.fw_elf, qemu=a.qemu)
    tests = {"flood": test_flood, "paste": lambda l: test_paste(l, a.paste_bytes),
             "final": lambda l: (test_final_line(l, 150, 5), test_final_line(l, 500, 5)),
             "order": test_run_order, "boot": test_boot_window, "speed": test_speed}
    try:
        if check(link.wait_ready(30) is not None, "ready line"):
            for name, t in tests.items():
                if a.only and name != a.only:
                    continue
                if name == "speed":
                    # exact emulated time: the link's figures do not depend on the host
                    link.close()
                    print("== link.baud under -icount")
                    link = bench_fw.FwLink(a.fw_elf, qemu=a.qemu, icount=True)
                    if not check(link.wait_ready(30) is not None, "ready line (icount)"):
                        break
                try:
                    t(link)
                except Exception as e:  # a crashed part is a failure, the others still run
                    check(False, "%s raised %s: %s" % (name, type(e).__name__, e))
    finally:
        link.close()
    print("flood-test: %d passed, %d failed" % (counts["passed"], counts["failed"]))
    return 1 if counts["failed"] else 0


if __name__ == "__main__":
    sys.exit(main())
