#!/usr/bin/env python3
"""scripts/main-job.sh --live on loopback: its bad inputs exit 2 and touch nothing; with
tcpq://127.0.0.1:PORT (Debian's LCM TCP server, lcm.lcm.TCPService) a subscriber receives
every JACO_FW_JOINTS cycle the log holds, in order, and the STATUS and EVENT messages, while
the log is as complete as without --live (consecutive cycles, no drop, no publish error).
Runs with the project's venv (lcm): without it, java or the server it fails.

  test_main_job_live.py --main-job scripts/main-job.sh --build build --lcmtypes build/lcmgen/python
"""
import argparse
import os
import re
import shutil
import socket
import subprocess
import sys
import tempfile
import threading
import time

failures = []
CHANNELS = ("JACO_FW_JOINTS", "JACO_FW_STATUS", "JACO_FW_EVENT")


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL: " + what)
    return cond


def free_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    p = s.getsockname()[1]
    s.close()
    return p


def listening(port):
    try:
        socket.create_connection(("127.0.0.1", port), timeout=0.5).close()
        return True
    except OSError:
        return False


def run_job(script, env, *args, timeout=300):
    return subprocess.run(["bash", script] + list(args), env=env, capture_output=True, text=True,
                          timeout=timeout)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--main-job", required=True)
    ap.add_argument("--build", required=True)
    ap.add_argument("--lcmtypes", required=True)
    a = ap.parse_args()
    sys.path.insert(0, a.lcmtypes)
    import lcm
    from jaco import fw_joint_state_t

    tmp = tempfile.mkdtemp(prefix="main-job-live-")
    out = os.path.join(tmp, "out")
    os.mkdir(out)
    keep = os.path.join(out, "telemetry.lcmlog")
    open(keep, "w").close()
    env = dict(os.environ, JACO_BUILD_DIR=os.path.abspath(a.build), JACO_OUT_DIR=out,
               JACO_FW_ARGS="--duration 2")
    env.pop("JACO_LIVE_URL", None)

    # Bad inputs: exit 2, nothing run, the previous outputs left alone.
    closed = free_port()
    for args, why in ((["--live"], "needs a URL"), (["--bogus"], "unknown argument"),
                      (["--live", "memq://"], "not udpm or tcpq"),
                      (["--live", "file:///tmp/x.lcmlog?mode=w"], "not udpm or tcpq"),
                      (["--live", "tcpq://127.0.0.1"], "tcpq wants"),
                      (["--live", "tcpq://127.0.0.1:%d" % closed], "no LCM TCP server")):
        p = run_job(a.main_job, env, *args, timeout=60)
        check(p.returncode == 2, "main-job %s: exit %d, want 2: %s" % (args, p.returncode, p.stderr.strip()))
        check(why in p.stderr, "main-job %s: no '%s' in: %s" % (args, why, p.stderr.strip()))
        check(os.listdir(out) == ["telemetry.lcmlog"], "main-job %s touched %s" % (args, os.listdir(out)))
    p = run_job(a.main_job, dict(env, JACO_LIVE_URL="memq://"), timeout=60)
    check(p.returncode == 2, "JACO_LIVE_URL=memq://: exit %d, want 2" % p.returncode)
    p = run_job(a.main_job, env, "--help", timeout=60)
    check(p.returncode == 0 and "--live URL" in p.stdout, "--help: exit %d: %s" % (p.returncode, p.stdout))

    # The server, on a free loopback port.
    port = free_port()
    srv = subprocess.Popen(["java", "-cp", "/usr/share/java/lcm.jar", "lcm.lcm.TCPService", str(port)],
                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        for _ in range(200):
            if listening(port) or srv.poll() is not None:
                break
            time.sleep(0.05)
        if not check(listening(port), "TCPService did not listen on %d" % port):
            return finish(tmp)
        url = "tcpq://127.0.0.1:%d" % port

        # The subscriber, ready once its own probe came back through the server.
        lc = lcm.LCM(url)
        got = {c: [] for c in CHANNELS}
        probe = threading.Event()
        stop = threading.Event()
        for c in CHANNELS:
            lc.subscribe(c, lambda ch, data: got[ch].append(data))
        lc.subscribe("LIVE_TEST_PROBE", lambda ch, data: probe.set())

        def pump():
            while not stop.is_set():
                lc.handle_timeout(50)
        th = threading.Thread(target=pump, daemon=True)
        th.start()
        for _ in range(100):
            lc.publish("LIVE_TEST_PROBE", b"x")
            if probe.wait(0.1):
                break
        if not check(probe.is_set(), "no probe back through %s" % url):
            stop.set()
            return finish(tmp)

        p = run_job(a.main_job, env, "--live", url)
        check(p.returncode == 0, "main-job --live %s: exit %d: %s\n%s" % (url, p.returncode, p.stdout[-2000:],
                                                                         p.stderr[-2000:]))
        # The last messages may still be on their way through the server.
        n_prev = -1
        for _ in range(100):
            n = sum(len(v) for v in got.values())
            if n == n_prev:
                break
            n_prev = n
            time.sleep(0.1)
        stop.set()
        th.join(2)
        del lc  # closed before its server goes
    finally:
        srv.terminate()
        srv.wait(10)

    log = {c: [] for c in CHANNELS}
    for ev in lcm.EventLog(keep, "r"):
        if ev.channel in log:
            log[ev.channel].append(ev.data)
    log_cycles = [fw_joint_state_t.decode(d).cycle for d in log["JACO_FW_JOINTS"]]
    live_cycles = [fw_joint_state_t.decode(d).cycle for d in got["JACO_FW_JOINTS"]]
    # 2 s at 500 Hz, plus the stop.
    check(len(log_cycles) >= 1000, "the log holds %d JOINTS messages" % len(log_cycles))
    check(all(b - a_ == 1 for a_, b in zip(log_cycles, log_cycles[1:])), "the log's cycles have gaps")
    check(live_cycles == log_cycles, "live JOINTS: %d messages, the log %d (first live %s, first logged %s)" % (
        len(live_cycles), len(log_cycles), live_cycles[:1], log_cycles[:1]))
    for c in ("JACO_FW_STATUS", "JACO_FW_EVENT"):
        check(len(log[c]) > 0 and got[c] == log[c], "%s: %d live, %d logged" % (c, len(got[c]), len(log[c])))
    summary = open(os.path.join(out, "summary.txt")).read()
    m = re.search(r"telemetry +published (\d+), dropped (\d+), publish errors (\d+)", summary)
    check(m is not None and m.group(2) == "0" and m.group(3) == "0", "summary: %s" % (m.group(0) if m else summary))
    check("published live on %s" % url in p.stdout, "main-job does not say it published live")
    check("not published" not in open(os.path.join(out, "jaco-fw.log")).read(), "live publish errors reported")
    print("live: %d JOINTS cycles received over %s, the same as logged" % (len(live_cycles), url))
    return finish(tmp)


def finish(tmp):
    shutil.rmtree(tmp, ignore_errors=True)
    if failures:
        print("%d failed" % len(failures))
        return 1
    print("main-job --live: bad inputs refused, every logged cycle seen live")
    return 0


if __name__ == "__main__":
    sys.exit(main())
