#!/usr/bin/env python3
"""make linkload-test: the firmware image's own lines on a link that is full (qemu-system-arm
7.2, the UART paced at 115200 baud by hal/qemu/uart_pace.c).

Parts 1-3 run under -icount, where nothing but the host's own commands depends on the host:
a run that receives nothing is the same instruction stream every time, so their figures are
the same on every machine. Part 4 runs on the host's time (no -icount).

1. The run's last telemetry line (FINISHED) at `stream 500`, in 10 runs whose lengths differ
   by 1.3 ms (13 steps), so the last step meets the telemetry handover in 10 different
   phases. The link carries about 81 of these 141-byte lines per second; under -icount the
   model steps at half the emulated clock while the main loop sleeps (QEMU's WFI wake-up:
   hal/qemu/time.c), so the run still offers the link about three times what it carries.
   The snapshot the step hands over is almost always still waiting to be formatted when the
   last step comes. Verdict without a wall-clock limit: once `status` says the run is no
   longer running, the reply to one more command comes after everything the run left to send.
2. Refused timed events while the stream fills the link: 40 `at T fault 1b open` (channel B
   is off, so each is refused when due, with a `# at: ERR 07` line) 5 ms apart, while the host
   sends `get` commands one at a time. Every refused event's line arrives or is counted in
   `cpu info_drops`, the UART refuses nothing (tx_lost=0), every command gets exactly one
   reply (reply_drops=0), nothing comes before `OK run`. Then 24 events due in the same step:
   the 4 lines the queue holds arrive, the other 20 are counted.
3. `OK run` before any line of the run, with the first step due before the main loop has
   written its reply: under -icount shift=5 (32 ns per instruction) a 50 kHz period is 625
   instructions, shorter than the main loop's way from starting the step to writing
   `OK run`; an event at t = 0 is refused in that first step.
4. Replies while refused events take room: `run` and `params` sent in one write (71 reply
   lines of 65 to 173 bytes, each needing more room than a 54-byte `# at` line), 64 refused
   events in the run's first 64 steps at 50 kHz, stream 1000; 5 runs. Every params line and
   its OK arrive (reply_drops unchanged), every refused event's line arrives or is counted,
   the UART refuses nothing, `OK run` comes first. A reply can only be lost where the room
   for it is checked and then taken in two steps with the step interrupt allowed in between:
   here QEMU's steps overrun on the host's time, so one is nearly always pending when the
   main loop unmasks right after finding room. Whether the old handling loses a line in a
   given run depends on the host; the check that none is lost does not.
"""
import argparse
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "tools"))
import bench_fw  # noqa: E402  (FwLink, kv, parse_telemetry)
from test_qemu import check, counts  # noqa: E402  (the same counting as make qemu-test)

REFUSED = "fault 1b open"           # refused when due: tooth.channel_b is 0 by default
INFO = "# at: ERR 07"
FINAL_RUNS = 10
FINAL_T_END = 0.3
FINAL_PHASE_S = 0.0013
FINISH_WAIT_S = 5.0                 # wall seconds: only how soon the verdict is asked for
SLOW_CPU = ["-icount", "shift=5,align=off,sleep=off"]
REPLY_RUNS = 5


def cmd_ok(link, line):
    reply, _ = link.cmd(line)
    check(reply is not None and reply.startswith("OK"), "%s -> %r" % (line, reply))
    return reply


def is_finished(line):
    t = bench_fw.parse_telemetry(line)
    return t is not None and bool(t[2] & bench_fw.TLM_FINISHED)


def start_run(link):
    n = len(link.transcript)
    reply, _ = link.cmd("run")
    check(reply == "OK run", "run -> %r" % reply)
    return n


def settle(link):
    """Wait until the run has ended (status says so), then one more reply: the main loop sends
    what the run left (its last telemetry line, queued '#' lines) before any reply. Returns
    status and cpu as dicts."""
    link.wait_finished(FINISH_WAIT_S)
    while True:
        st = bench_fw.kv(link.cmd("status")[0] or "")
        if st.get("state") != "running":
            break
        time.sleep(0.2)
    cpu = bench_fw.kv(link.cmd("cpu")[0] or "")
    return st, cpu


def info_drops(link):
    """cpu info_drops (since boot); 0 where the firmware has no such count."""
    return int(bench_fw.kv(link.cmd("cpu")[0] or "").get("info_drops", 0))


def nothing_before_ok_run(after):
    first = next((i for i, l in enumerate(after) if l.startswith(("$T", "#"))), len(after))
    return "OK run" in after and after.index("OK run") < first


def test_final_line(link):
    cmd_ok(link, "stream 500")
    got, drops = 0, []
    for k in range(FINAL_RUNS):
        cmd_ok(link, "set sim.t_end %g" % (FINAL_T_END + k * FINAL_PHASE_S))
        n = start_run(link)
        st, _ = settle(link)
        got += any(is_finished(l) for l in link.transcript[n:])
        drops.append(int(st.get("tx_drops", -1)))
    print("     stream 500, %d runs of %g..%g s: lines dropped for the link %s" %
          (FINAL_RUNS, FINAL_T_END, FINAL_T_END + (FINAL_RUNS - 1) * FINAL_PHASE_S, drops))
    check(min(drops) > 0, "the stream exceeded the link in every run (tx_drops > 0)")
    check(got == FINAL_RUNS, "stream 500 at 115200 baud: the FINISHED line arrived in %d of %d "
          "runs" % (got, FINAL_RUNS))


def refused_run(link, times, queries):
    """A 0.3 s run at stream 500 with a refused event at each of times, the host sending
    `queries` commands one at a time during it. Returns (lines after `run`, replies to the
    queries, status, cpu)."""
    cmd_ok(link, "at clear")
    for t in times:
        cmd_ok(link, "at %g %s" % (t, REFUSED))
    cmd_ok(link, "set sim.t_end 0.3")
    cmd_ok(link, "stream 500")
    drops0 = info_drops(link)
    n = start_run(link)
    replies = [link.cmd("get sim.t_end")[0] for _ in range(queries)]
    st, cpu = settle(link)
    cpu["info_drops"] = str(int(cpu.get("info_drops", 0)) - drops0)   # this run's
    link.cmd("at clear")
    return link.transcript[n:], replies, st, cpu


def test_refused_events(link):
    times = [0.01 + 0.005 * k for k in range(40)]
    after, replies, st, cpu = refused_run(link, times, 20)
    infos = sum(1 for l in after if l.startswith(INFO))
    counted = int(cpu["info_drops"])
    answered = sum(1 for r in replies if r == "OK sim.t_end 0.3 s")
    print("     %d refused events 5 ms apart at stream 500: %d '# at' lines arrived, "
          "info_drops=%d, tx_lost=%s, tx_drops=%s; %d of %d commands answered, reply_drops=%s"
          % (len(times), infos, counted, cpu.get("tx_lost"), st.get("tx_drops"), answered,
             len(replies), cpu.get("reply_drops")))
    check(int(st.get("tx_drops", 0)) > 0, "the stream exceeded the link (tx_drops > 0)")
    check(infos + counted == len(times), "every refused event's line arrived or was counted: "
          "%d + %d = %d" % (infos, counted, len(times)))
    check(cpu.get("tx_lost") == "0", "the UART refused no line (tx_lost=%s)" % cpu.get("tx_lost"))
    check(answered == len(replies) and cpu.get("reply_drops") == "0",
          "every command answered once, none dropped (%d of %d, reply_drops=%s)" %
          (answered, len(replies), cpu.get("reply_drops")))
    check(nothing_before_ok_run(after), "OK run before any line of the run (%r)" % after[:2])

    burst = [0.1] * 24
    after, _, st, cpu = refused_run(link, burst, 0)
    infos = sum(1 for l in after if l.startswith(INFO))
    counted = int(cpu["info_drops"])
    print("     %d refused events in one step: %d '# at' lines arrived, info_drops=%d, "
          "tx_lost=%s" % (len(burst), infos, counted, cpu.get("tx_lost")))
    check(infos + counted == len(burst) and infos > 0,
          "the queue's lines arrived, the rest counted: %d + %d = %d" %
          (infos, counted, len(burst)))
    check(cpu.get("tx_lost") == "0", "the UART refused no line (tx_lost=%s)" % cpu.get("tx_lost"))


def test_order_slow_cpu(link):
    cmd_ok(link, "at 0 %s" % REFUSED)
    cmd_ok(link, "set sim.dt 2e-5")
    cmd_ok(link, "set sim.t_end 0.01")
    cmd_ok(link, "stream 1000")
    n = len(link.transcript)
    link.send("run")
    link.wait_finished(60)
    after = link.transcript[n:]
    check(nothing_before_ok_run(after), "50 kHz at 32 ns per instruction: OK run before any "
          "line of the run (%r)" % [l[:16] for l in after[:3]])
    check(any(l.startswith(INFO) for l in after), "the event's refusal reported")


def test_replies_under_events(link):
    """`params` (one reply line per parameter, 65 to 173 bytes each: every one needs more
    room than a `# at` line) sent with `run` while 64 refused events fall in the run's first
    64 steps at 50 kHz and the stream fills the link. No -icount: the steps overrun on
    QEMU's host time, so one is nearly always pending when the main loop unmasks, right
    after it found room for a line."""
    _, body = link.cmd("params")
    want = len(body)
    cmd_ok(link, "at clear")
    for k in range(64):
        cmd_ok(link, "at %.7g %s" % (k * 2e-5, REFUSED))
    for line in ("set sim.dt 2e-5", "set sim.t_end 0.05", "stream 1000"):
        cmd_ok(link, line)
    per_run = []
    for _ in range(REPLY_RUNS):
        cpu0 = bench_fw.kv(link.cmd("cpu")[0] or "")
        n = len(link.transcript)
        link.send("run\rparams")        # one write: params is read while the run starts
        end = link.wait_for(lambda l: l.startswith(("OK params", "ERR")), 60)
        st, cpu = settle(link)
        after = link.transcript[n:]
        lines = sum(1 for l in after if not l.startswith(("$T", "#", "OK", "ERR")))
        infos = sum(1 for l in after if l.startswith(INFO))
        counted = int(cpu.get("info_drops", 0)) - int(cpu0.get("info_drops", 0))
        drops = int(cpu.get("reply_drops", 0)) - int(cpu0.get("reply_drops", 0))
        per_run.append((lines, end is not None, drops, infos, counted, cpu.get("tx_lost"),
                        nothing_before_ok_run(after)))
    print("     %d runs of run+params, 64 refused events in 64 steps at 50 kHz, stream 1000: "
          "(params lines of %d, its OK, reply_drops, '# at' lines, info_drops, tx_lost, "
          "OK run first) %s" % (REPLY_RUNS, want, per_run))
    check(all(r[0] == want and r[1] and r[2] == 0 for r in per_run),
          "every params line and its OK arrived in every run, none dropped")
    check(all(r[3] + r[4] == 64 and r[5] == "0" for r in per_run),
          "every refused event's line arrived or was counted, the UART refused nothing")
    check(all(r[6] for r in per_run), "OK run before any line of the run in every run")
    link.cmd("at clear")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--qemu", default="qemu-system-arm")
    ap.add_argument("--fw-elf", default="build/qemu/wsp-plant.elf")
    ap.add_argument("--only", help="run only this part (final, events, order, replies)")
    a = ap.parse_args()
    parts = [("final", test_final_line, bench_fw.ICOUNT),
             ("events", test_refused_events, bench_fw.ICOUNT),
             ("order", test_order_slow_cpu, SLOW_CPU),
             ("replies", test_replies_under_events, [])]
    for name, test, icount in parts:
        if a.only and name != a.only:
            continue
        print("== %s (%s)" % (name, " ".join(icount) or "no -icount"))
        link = bench_fw.FwLink(a.fw_elf, qemu=a.qemu, extra_args=icount)
        try:
            if check(link.wait_ready(60) is not None, "ready line"):
                test(link)
        except Exception as e:  # a crashed part is a failure, the others still run
            check(False, "%s raised %s: %s" % (name, type(e).__name__, e))
        finally:
            link.close()
    print("linkload-test: %d passed, %d failed" % (counts["passed"], counts["failed"]))
    return 1 if counts["failed"] else 0


if __name__ == "__main__":
    sys.exit(main())
