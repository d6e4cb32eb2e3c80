#!/usr/bin/env python3
"""rs485-sniff: usage errors, the bit-level UART synthesis, detection scores,
and live listening over a pty pair (a writer playing the bus and the dongle).

Detection is tested with bytes a UART receiver at the wrong baud would
deliver, synthesised bit by bit (uart_synth.py), never with bytes that are
already right. Exits non-zero if any check failed.
"""
import argparse
import fcntl
import json
import os
import signal
import struct
import subprocess
import sys
import tempfile
import threading
import time
import tty

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import uart_synth as us  # noqa: E402

FAILURES = []
TRUE_BAUD = 3000000
CANDIDATES = [1000000, 2000000, 2500000, 3000000, 4000000, 6000000, 12000000]


def check(cond, what):
    if not cond:
        FAILURES.append(what)
        print("FAIL:", what)
    return cond


def tool(name):
    return os.path.join(BIN, name)


def run(name, args, stdin=b"", timeout=60):
    p = subprocess.run([tool(name)] + args, input=stdin, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                       timeout=timeout)
    return p.returncode, p.stdout.decode(errors="replace"), p.stderr.decode(errors="replace")


def capture_text(chunks, baud=None, framing=None):
    """A capture file (docs/text-format.md) of (t_us, bytes) reads."""
    out = ["# rs485-capture 1"]
    if baud:
        out.append("baud %d" % baud)
    if framing:
        out.append("framing %s" % framing)
    out += ["%d %s" % (t, b.hex()) for t, b in chunks]
    return ("\n".join(out) + "\n").encode()


def share(summary_line, framing):
    w = summary_line.split()
    nb, nm = int(w[3]), int(w[5])
    return nm * (20 if framing == "raw" else 25) * 1000 // nb if nb else 0


class Pty:
    """A pty pair: the test holds the master (the bus side) and keeps the slave
    open so the sniffer's opens and closes never hang the line up."""

    TCGETS2 = 0x802C542A

    def __init__(self):
        self.master, self.slave = os.openpty()
        tty.setraw(self.slave)  # no echo from the line discipline before the sniffer sets it
        self.path = os.ttyname(self.slave)

    def baud(self):
        buf = bytearray(44)
        fcntl.ioctl(self.master, self.TCGETS2, buf)
        return struct.unpack("<I", buf[40:44])[0]

    def written_by_sniffer(self):
        fl = fcntl.fcntl(self.master, fcntl.F_GETFL)
        fcntl.fcntl(self.master, fcntl.F_SETFL, fl | os.O_NONBLOCK)
        try:
            return os.read(self.master, 4096)
        except BlockingIOError:
            return b""
        finally:
            fcntl.fcntl(self.master, fcntl.F_SETFL, fl)

    def close(self):
        os.close(self.master)
        os.close(self.slave)


# ------------------------------------------------------------------ usage
def test_help_and_bad_args():
    rc, out, _ = run("rs485-sniff", ["--help"])
    check(rc == 0 and out.startswith("usage:"), "--help exits 0 with usage")
    for want in ("latency timer", "125 us", "logic analyser", "Exit: 0 ok", "3 device error", "6 stdout could not be written", "--baud-candidates"):
        check(want in out, "--help mentions '%s'" % want)
    d = tempfile.mkdtemp(prefix="sniff-args-")
    missing = os.path.join(d, "no-such-tty")
    for args, code, opt in [
        (["--baud", "3000000"], 2, "--device"),
        (["--device", missing], 2, "--baud"),
        (["--device", missing, "--baud", "fast"], 2, "--baud"),
        (["--device", missing, "--baud", "0"], 2, "--baud"),
        (["--device", missing, "--baud", "3000000", "--framing", "weird"], 2, "--framing"),
        (["--device", missing, "--baud", "auto", "--baud-candidates", "1000000,x"], 2, "--baud-candidates"),
        (["--device", missing, "--baud", "3000000", "--bogus"], 2, "--bogus"),
        (["--device", missing, "--baud", "3000000"], 3, missing),
        (["--device", "/dev/null", "--baud", "3000000"], 3, "/dev/null"),
        # Output paths are checked before the device is opened: exit 4, not 3.
        (["--device", missing, "--baud", "3000000", "--capture", os.path.join(d, "nodir", "c.cap")], 4, "--capture"),
        (["--device", missing, "--baud", "3000000", "--capture", d], 4, "--capture"),
    ]:
        rc, _, err = run("rs485-sniff", args)
        check(rc == code and opt in err, "rs485-sniff %s -> exit %d naming %s (rc %d, %s)" % (args, code, opt, rc,
                                                                                           err.strip()))
    check(not os.path.exists(os.path.join(d, "nodir")), "nothing created for a bad capture path")
    rc, _, err = run("rs485-decode", ["--input", "capture"], b"00 14\n")
    check(rc == 1 and "rs485-capture" in err, "decode --input capture rejects a file without the magic line")
    rc, _, err = run("rs485-decode", ["--input", "capture"], b"# rs485-capture 1\n12 0g\n")
    check(rc == 1 and "line 2" in err, "decode --input capture names a bad line")


# ---------------------------------------------------------- synthesis
def synth_reads(framing, n_cycles=20):
    frames = [us.frame(m, framing) for m in us.torque_cycles(n_cycles)]
    line = us.transmit(frames, TRUE_BAUD, cycle_s=0.002)
    return b"".join(frames), {b: us.receive(line, b) for b in CANDIDATES}


def test_synthesis_and_scores():
    for framing in ("raw", "framed"):
        true, reads = synth_reads(framing)
        got, fe = reads[TRUE_BAUD]
        check(got == true and fe == 0, "%s: the receiver at the true baud reads the sent bytes" % framing)
        for b in CANDIDATES:
            if b == TRUE_BAUD:
                continue
            got, fe = reads[b]
            # The test only means something if the wrong-baud bytes are wrong.
            check(got != true and fe > len(got) // 10,
                  "%s at %d: bytes differ from the sent ones, with framing errors (%d of %d)" %
                  (framing, b, fe, len(got)))
        # Scores through the stream decoder, from captures of the synthesised reads.
        scores = {}
        for b in CANDIDATES:
            got = reads[b][0]
            chunks = [(1000 + i, got[i:i + 62]) for i in range(0, len(got), 62)]
            for f in ("raw", "framed"):
                rc, out, err = run("rs485-decode", ["--input", "capture", "--framing", f], capture_text(chunks, b))
                summ = [l for l in out.splitlines() if l.startswith("# summary:")]
                check(rc == 0 and len(summ) == 1, "decode capture %d/%s (%s)" % (b, f, err))
                scores[(b, f)] = share(summ[0], f) if summ else 0
        best = max(scores, key=lambda k: (scores[k], k[1] == "framed"))
        ranked = sorted(scores.values(), reverse=True)
        check(best == (TRUE_BAUD, framing), "%s: the true baud and framing score best (%s: %s)" %
              (framing, best, scores))
        wrong_baud = max(v for (b, _), v in scores.items() if b != TRUE_BAUD)
        check(scores[(TRUE_BAUD, framing)] == 1000 and wrong_baud <= 100,
              "%s: true baud 1000 permille, every wrong baud <= 100 (%d)" % (framing, wrong_baud))
        check(ranked[0] - ranked[1] >= 150, "%s: clear margin over the runner-up (%s)" % (framing, ranked[:2]))


# ---------------------------------------------------------- live over a pty
def start_sniffer(args):
    # stdout to a file: a pipe nobody reads while the bus runs would fill and stall the sniffer.
    out = tempfile.TemporaryFile()
    p = subprocess.Popen([tool("rs485-sniff")] + args, stdout=out, stderr=subprocess.PIPE)
    p.out_file = out
    line = p.stderr.readline().decode()
    return p, line


def stop_sniffer(p):
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=30)
    p.out_file.seek(0)
    return p.out_file.read(), err


def test_live_fixed_baud():
    pty = Pty()
    d = tempfile.mkdtemp(prefix="sniff-live-")
    cap = os.path.join(d, "bus.cap")
    p, first = start_sniffer(["--device", pty.path, "--baud", str(TRUE_BAUD), "--json", "--capture", cap,
                              "--summary-every", "0"])
    check("listening on" in first, "sniffer reports the line it listens on (%s)" % first.strip())
    n_cycles = 50
    msgs = us.torque_cycles(n_cycles, seed=3)
    for c in range(n_cycles):
        os.write(pty.master, b"".join(msgs[12 * c:12 * c + 6]))   # the master's commands
        time.sleep(0.001)
        os.write(pty.master, b"".join(msgs[12 * c + 6:12 * c + 12]))  # the replies, later
        time.sleep(0.002)
    time.sleep(0.3)
    out, err = stop_sniffer(p)
    check(p.returncode == 0, "SIGINT ends the sniffer with exit 0 (rc %s, %s)" % (p.returncode, err.decode()))
    lines = [json.loads(l) for l in out.decode().splitlines() if l.strip()]
    got = [l for l in lines if "msg" in l]
    summ = [l for l in lines if "summary" in l]
    check(len(got) == len(msgs), "every message decoded (%d of %d)" % (len(got), len(msgs)))
    check(all(list(l) == ["t_us", "msg"] for l in got), "log lines are {\"t_us\":T,\"msg\":{...}}")
    check([struct.pack("<HBB4I", m["msg"]["cmd"], m["msg"]["src"], m["msg"]["dst"], *m["msg"]["words"])
           for m in got] == msgs, "decoded messages equal the written ones")
    ts = [l["t_us"] for l in got]
    check(ts == sorted(ts) and ts[-1] - ts[0] > 50 * 2500, "timestamps rise over the run")
    if check(len(summ) == 1, "one summary at exit"):
        s = summ[0]["summary"]
        pairs, gaps = s["pairs"], s["reply_gap_us"]
        check(s["messages"] == len(msgs) and s["skipped"] == 0, "summary counts messages, no bad bytes")
        ids = {i["cmd"]: i["n"] for i in s["ids"]}
        check(ids == {0x15: 6 * n_cycles, 0x200: 6 * n_cycles}, "messages per ID (%s)" % ids)
        check(pairs["commands"] == 6 * n_cycles and pairs["answered"] == 6 * n_cycles and
              pairs["matched"] == 6 * n_cycles and pairs["unmatched"] == 0 and pairs["unanswered"] == 0,
              "every 0x200 paired with its 0x15 (%s)" % pairs)
        # Replies were written 1 ms after their commands, so most come in a later read; how
        # many depends on scheduling (the read times are when read() returned, not the bus).
        check(gaps["resolved"] + gaps["same_read"] == 6 * n_cycles and gaps["resolved"] > 0 and
              0 < gaps["min"] <= gaps["p50"] <= gaps["max"] < 1000000,
              "reply gaps resolved where replies came in a later read (%s)" % gaps)
    check(pty.written_by_sniffer() == b"", "the sniffer wrote nothing to the line")

    # The capture reads back through rs485-decode with the same times and messages.
    rc, dout, derr = run("rs485-decode", ["--input", "capture", "--json"], open(cap, "rb").read())
    dl = [json.loads(l) for l in dout.splitlines() if l.strip()]
    check(rc == 0 and [l for l in dl if "msg" in l] == got, "decode of the capture = the live lines (%s)" % derr)
    ds = [l for l in dl if "summary" in l]
    check(len(ds) == 1 and summ and ds[0]["summary"]["pairs"] == summ[0]["summary"]["pairs"],
          "decode of the capture pairs the same")
    # Text lines with their time prefix are rs485-encode input.
    rc, tout, _ = run("rs485-decode", ["--input", "capture"], open(cap, "rb").read())
    check(rc == 0 and tout.startswith("(") and "# reply gaps" in tout, "text lines carry the time prefix")
    rc, hexout, err = run("rs485-encode", [], tout.encode())
    check(rc == 0 and bytes.fromhex(hexout) == b"".join(msgs), "timed text lines re-encode to the bytes (%s)" % err)
    pty.close()


class FakeDongle(threading.Thread):
    """Plays a bus at TRUE_BAUD seen through a dongle at whatever rate the
    sniffer set on the pty: writes the bit-level resampled bytes for it."""

    def __init__(self, pty, reads):
        super().__init__(daemon=True)
        self.pty, self.reads, self.pos = pty, reads, {}
        self.stop = False

    def run(self):
        while not self.stop:
            b = self.pty.baud()
            data = self.reads.get(b, (b"", 0))[0]
            if data:
                at = self.pos.get(b, 0)
                chunk = (data + data)[at:at + 256]
                self.pos[b] = (at + 256) % len(data)
                try:
                    os.write(self.pty.master, chunk)
                except OSError:
                    return
            time.sleep(0.002)


def test_live_full_stdout():
    """stdout on a full device: the decoded lines are lost, so the sniffer stops with exit 6."""
    with open("/dev/full", "wb") as full:
        rc = subprocess.run([tool("rs485-sniff"), "--help"], stdout=full, stderr=subprocess.PIPE, timeout=30)
    check(rc.returncode == 6 and b"cannot write stdout" in rc.stderr, "--help > /dev/full -> exit 6 (%s)" % rc)
    pty = Pty()
    full = open("/dev/full", "wb")
    p = subprocess.Popen([tool("rs485-sniff"), "--device", pty.path, "--baud", str(TRUE_BAUD), "--duration", "20",
                          "--summary-every", "0"], stdout=full, stderr=subprocess.PIPE)
    full.close()
    msgs = us.torque_cycles(20, seed=5)
    deadline = time.time() + 15
    while p.poll() is None and time.time() < deadline:
        os.write(pty.master, b"".join(msgs))
        time.sleep(0.05)
    try:
        _, err = p.communicate(timeout=10)
    except subprocess.TimeoutExpired:
        p.kill()
        _, err = p.communicate()
    check(p.returncode == 6 and b"cannot write stdout" in err,
          "live sniffer with stdout on /dev/full -> exit 6 long before --duration (rc %s, %s)" % (p.returncode, err))
    pty.close()


def test_live_auto():
    for framing in ("raw", "framed"):
        _, reads = synth_reads(framing, n_cycles=40)
        pty = Pty()
        dongle = FakeDongle(pty, reads)
        dongle.start()
        args = ["--device", pty.path, "--baud", "auto", "--baud-candidates", ",".join(map(str, CANDIDATES)),
                "--framing", "auto", "--window-ms", "250", "--duration", "1", "--summary-every", "0"]
        rc, out, err = run("rs485-sniff", args, timeout=60)
        dongle.stop = True
        dongle.join()
        scores = [l for l in err.splitlines() if ": score baud" in l]
        check(len(scores) == len(CANDIDATES), "%s: one score line per candidate (%s)" % (framing, err))
        det = [l for l in err.splitlines() if "detected baud" in l]
        check(rc == 0 and det and ("detected baud %d framing %s" % (TRUE_BAUD, framing)) in det[0],
              "%s: auto detection picks %d %s (rc %d, %s)" % (framing, TRUE_BAUD, framing, rc, err))
        if det:
            w = det[0].split()
            best, second = int(w[w.index("(score") + 1]), int(w[w.index("runner-up") + 1].rstrip(")"))
            check(best >= 900 and best - second >= 150, "%s: clear margin (%d vs %d)" % (framing, best, second))
        n = len([l for l in out.splitlines() if l.startswith("(")])
        check(n > 100, "%s: after detection the sniffer decodes at the detected rate (%d messages)" % (framing, n))
        check(pty.written_by_sniffer() == b"", "%s: nothing written during detection" % framing)
        pty.close()
    # Nothing decodable at any candidate: exit 5 with the scores.
    pty = Pty()
    dongle = FakeDongle(pty, {b: (bytes(range(256)) * 4, 0) for b in CANDIDATES})
    dongle.start()
    rc, _, err = run("rs485-sniff", ["--device", pty.path, "--baud", "auto", "--baud-candidates", "1000000,3000000",
                                     "--window-ms", "100"])
    dongle.stop = True
    dongle.join()
    check(rc == 5 and "no candidate" in err, "no decodable candidate -> exit 5 (rc %d, %s)" % (rc, err))
    pty.close()


def main():
    global BIN
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    BIN = ap.parse_args().bin
    for t in (test_help_and_bad_args, test_synthesis_and_scores, test_live_fixed_baud, test_live_full_stdout,
              test_live_auto):
        t()
    if FAILURES:
        print("%d check(s) failed" % len(FAILURES))
        return 1
    print("all sniffer checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
