#!/usr/bin/env python3
"""jaco-uart-bridge against a fake MCU (a Unix socket server, as qemu's -chardev socket, and a
pty, as qemu's -serial pty): good frames, corrupted ones, sequence gaps and garbage go in; the
LCM log the bridge writes (file://LOG?mode=w) is read back with a reader written here from the
LCM log format, so channels and payload bytes are compared byte for byte; the summary's
counters are checked exactly; SIGINT must reach the fake MCU as one valid stop frame; every
bad input ends with the documented exit code.

The frames are made here with zlib's CRC-32, independently of the C encoder.
usage: test_uart_bridge.py --bin BUILD/bin
"""
import argparse
import os
import pty
import random
import re
import shutil
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import threading
import time
import tty
import unittest
import zlib

BIN = None
SYNC = b"\xa5\xc3"
LCM = 1
STOP = 2


def frame(kind, seq, channel, payload):
    body = bytes([kind, len(channel)]) + struct.pack("<HH", len(payload), seq & 0xFFFF) + channel + payload
    return SYNC + body + struct.pack("<I", zlib.crc32(body))


def payload(n, salt):
    # No 0xA5 inside: a payload byte never looks like a sync, so skipped bytes are exact.
    return bytes((salt * 7 + i) % 0xA0 for i in range(n))


def read_lcm_log(path):
    """(channel, data) of every event of an LCM log (lcm's eventlog format, big-endian)."""
    events = []
    with open(path, "rb") as f:
        data = f.read()
    off = 0
    while off < len(data):
        sync, _num, _utime, clen, dlen = struct.unpack_from(">IqqII", data, off)
        assert sync == 0xEDA1DA01, "bad event sync at %d" % off
        off += 28
        ch = data[off:off + clen].decode()
        off += clen
        events.append((ch, data[off:off + dlen]))
        off += dlen
    return events


def parse_summary(text):
    assert "jaco-uart-bridge summary" in text, text
    out = {}
    for line in text.splitlines():
        m = re.match(r"^  ([a-zA-Z ]+): (.*)$", line)
        if m:
            out[m.group(1)] = m.group(2)
    return out


class Bridge:
    """The bridge as a child process; stderr watched for its 'bridging' line."""

    def __init__(self, args, prefix=()):
        self.p = subprocess.Popen(list(prefix) + [os.path.join(BIN, "jaco-uart-bridge")] + args,
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.err = []
        self.ready = threading.Event()
        self.t = threading.Thread(target=self._drain, daemon=True)
        self.t.start()

    def _drain(self):
        for line in self.p.stderr:
            self.err.append(line)
            if "bridging" in line:
                self.ready.set()

    def wait_ready(self, timeout=10):
        if not self.ready.wait(timeout):
            raise AssertionError("bridge not ready: " + "".join(self.err))

    def finish(self, timeout=20):
        # stderr belongs to the drain thread; stdout holds only the summary.
        self.p.wait(timeout=timeout)
        out = self.p.stdout.read()
        self.t.join(5)
        return self.p.returncode, out, "".join(self.err)


def stream_with_faults():
    """A stream of frames with every fault the decoder must survive, and what must come out."""
    rnd = random.Random(5)
    good, parts, seq = [], [], 0

    def add(ch, pl):
        nonlocal seq
        f = frame(LCM, seq, ch, pl)
        seq += 1
        good.append((ch.decode(), pl))
        parts.append(f)

    channels = [b"JACO_FW_STATE", b"JACO_FW_JOINTS", b"JACO_FW_EVENT", b"C" * 63]
    for i in range(60):
        add(channels[i % 3], payload(rnd.randrange(0, 700), i))
    add(channels[3], payload(1024, 99))  # both maxima
    # Garbage (no sync byte) between frames.
    parts.append(bytes(rnd.randrange(0, 0xA0) for _ in range(37)))
    add(b"AFTER_GARBAGE", payload(40, 1))
    # A corrupted frame: one payload bit flipped, its CRC fails; its seq is lost (1 gap).
    bad = bytearray(frame(LCM, seq, b"CORRUPT", payload(50, 2)))
    bad[20] ^= 0x04
    parts.append(bytes(bad))
    seq += 1
    add(b"AFTER_CRC", payload(30, 3))
    # A sync with an impossible header (kind 7): one bad header.
    parts.append(SYNC + bytes([7, 1, 0, 0, 0, 0]))
    add(b"AFTER_HEADER", payload(30, 4))
    # Three frames never sent: 3 lost by the sequence numbers.
    seq += 3
    add(b"AFTER_GAP", payload(30, 5))
    for i in range(20):
        add(channels[i % 3], payload(200, 10 + i))
    # The last frame cut short: the stream ends inside it.
    cut = frame(LCM, seq, b"CUT", payload(300, 6))[:100]
    parts.append(cut)
    stream = b"".join(parts)
    good_bytes = sum(len(frame(LCM, 0, c.encode(), p)) for c, p in good)
    expect = {"good frames": len(good), "frames published": len(good), "CRC errors": 1, "bad headers": 1,
              "skipped bytes": len(stream) - good_bytes, "frames lost by sequence gaps": 1 + 3,
              "publish errors": 0, "stop requests sent": 0, "incomplete frame bytes at end": len(cut),
              "bytes read": len(stream), "frames not LCM": 0}
    return stream, good, expect


def parse_stop(data):
    """The stop frames in bytes read from the bridge: (seq, ok) each."""
    out = []
    i = data.find(SYNC)
    while i >= 0 and i + 12 <= len(data):
        body = data[i + 2:i + 8]
        kind, ch, pl, seq = body[0], body[1], struct.unpack_from("<H", body, 2)[0], struct.unpack_from("<H", body, 4)[0]
        crc = struct.unpack_from("<I", data, i + 8)[0]
        out.append((kind, ch, pl, seq, crc == zlib.crc32(body)))
        i = data.find(SYNC, i + 12)
    return out


class UartBridgeTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="uart-bridge-")

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def log_url(self, name="tele.log"):
        self.log = os.path.join(self.dir, name)
        return "file://%s?mode=w" % self.log

    def listen(self, name="mcu.sock"):
        path = os.path.join(self.dir, name)
        srv = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        srv.bind(path)
        srv.listen(1)
        srv.settimeout(10)
        return path, srv

    def check_log(self, good):
        events = read_lcm_log(self.log)
        self.assertEqual(len(events), len(good))
        for (ch, data), (gch, gdata) in zip(events, good):
            self.assertEqual(ch, gch)
            self.assertEqual(data, gdata)

    def test_socket_stream_with_faults_is_republished_unchanged(self):
        stream, good, expect = stream_with_faults()
        sock = os.path.join(self.dir, "mcu.sock")
        # The bridge starts first and waits for the listener, as for qemu's wait=on socket.
        b = Bridge(["--device", "unix:" + sock, "--lcm-url", self.log_url(), "--connect-timeout", "10"])
        time.sleep(0.3)
        srv = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        srv.bind(sock)
        srv.listen(1)
        srv.settimeout(10)
        conn, _ = srv.accept()
        # Odd chunk sizes: frames split across reads.
        for i in range(0, len(stream), 333):
            conn.sendall(stream[i:i + 333])
        conn.close()
        srv.close()
        rc, out, err = b.finish()
        self.assertEqual(rc, 0, err)
        s = parse_summary(out)
        self.assertEqual(s["ended by"], "end of stream")
        for k, v in expect.items():
            self.assertEqual(int(s[k]), v, "%s\n%s" % (k, out))
        self.check_log(good)

    def test_pty_sigint_sends_one_valid_stop_frame_and_keeps_bridging(self):
        master, slave = pty.openpty()
        path = os.ttyname(slave)
        tty.setraw(slave)
        os.close(slave)
        os.set_blocking(master, False)
        b = Bridge(["--device", path, "--baud", "115200", "--lcm-url", self.log_url(), "--stop-timeout", "10"])
        b.wait_ready()
        before = [(b"JACO_FW_STATE", payload(100, i)) for i in range(10)]
        after = [(b"JACO_FW_EVENT", payload(20, 50 + i)) for i in range(5)]
        seq = 0
        for ch, pl in before:
            os.write(master, frame(LCM, seq, ch, pl))
            seq += 1
        time.sleep(0.3)
        b.p.send_signal(signal.SIGINT)
        got = b""
        until = time.time() + 5
        while len(got) < 12 and time.time() < until:
            try:
                got += os.read(master, 64)
            except BlockingIOError:
                time.sleep(0.01)
        stops = parse_stop(got)
        self.assertEqual(stops, [(STOP, 0, 0, 0, True)], got.hex())
        # The MCU's controlled stop goes on being bridged, then the line closes.
        for ch, pl in after:
            os.write(master, frame(LCM, seq, ch, pl))
            seq += 1
        time.sleep(0.5)
        os.close(master)
        rc, out, err = b.finish()
        self.assertEqual(rc, 0, err)
        s = parse_summary(out)
        self.assertEqual(s["ended by"], "end of stream")
        self.assertEqual(int(s["stop requests sent"]), 1)
        self.assertEqual(int(s["frames published"]), len(before) + len(after))
        self.assertEqual(int(s["frames lost by sequence gaps"]), 0)
        self.check_log([(c.decode(), p) for c, p in before + after])

    def _serve_forever(self, srv, stop_evt, got):
        conn, _ = srv.accept()
        conn.settimeout(None)  # blocking sends; recv polls with MSG_DONTWAIT (no timeout wait inside)
        seq = 0
        while not stop_evt.is_set():
            try:
                conn.sendall(frame(LCM, seq, b"TICK", payload(64, seq)))
            except OSError:  # the bridge has gone
                break
            seq += 1
            try:
                got.extend(conn.recv(64, socket.MSG_DONTWAIT))
            except (BlockingIOError, InterruptedError):
                pass
            except OSError:
                break
            time.sleep(0.002)
        conn.close()

    def test_stop_timeout_and_second_signal_and_duration(self):
        for mode in ("stop-timeout", "second-signal", "duration"):
            with self.subTest(mode=mode):
                path, srv = self.listen("s-%s.sock" % mode)
                stop_evt, got = threading.Event(), bytearray()
                t = threading.Thread(target=self._serve_forever, args=(srv, stop_evt, got), daemon=True)
                t.start()
                args = ["--device", "unix:" + path, "--lcm-url", "none"]
                if mode == "stop-timeout":
                    args += ["--stop-timeout", "0.5"]
                elif mode == "second-signal":
                    args += ["--stop-timeout", "0"]
                else:
                    args += ["--duration", "0.5"]
                b = Bridge(args)
                b.wait_ready()
                time.sleep(0.3)
                t0 = time.time()
                if mode != "duration":
                    b.p.send_signal(signal.SIGINT)
                if mode == "second-signal":
                    time.sleep(0.5)
                    b.p.send_signal(signal.SIGTERM)
                rc, out, err = b.finish()
                took = time.time() - t0
                stop_evt.set()
                t.join(5)
                srv.close()
                self.assertEqual(rc, 0, err)
                s = parse_summary(out)
                self.assertEqual(s["ended by"], mode.replace("-", " ") if mode != "second-signal" else "second signal")
                self.assertGreater(int(s["good frames"]), 10)
                self.assertEqual(int(s["frames published"]), 0)  # none: count only
                self.assertLess(took, 5.0)
                if mode == "duration":
                    self.assertEqual(int(s["stop requests sent"]), 0)
                else:
                    self.assertEqual(int(s["stop requests sent"]), 1)
                    self.assertGreaterEqual(took, 0.45)
                    self.assertEqual(parse_stop(bytes(got)), [(STOP, 0, 0, 0, True)])

    def run_bad(self, args, prefix=()):
        p = subprocess.run(list(prefix) + [os.path.join(BIN, "jaco-uart-bridge")] + args,
                           capture_output=True, text=True, timeout=20)
        return p.returncode, p.stdout, p.stderr

    def test_help(self):
        rc, out, _ = self.run_bad(["--help"])
        self.assertEqual(rc, 0)
        for word in ("--device", "unix:", "--lcm-url", "--duration", "--stop-timeout", "--connect-timeout",
                     "SIGINT", "Exit:"):
            self.assertIn(word, out)

    def test_bad_arguments_exit_2(self):
        sock = "unix:" + os.path.join(self.dir, "none.sock")
        cases = [
            [],
            ["--bogus"],
            ["--device"],
            ["--device", ""],
            ["--lcm-url", "none"],
            ["--device", sock, "--baud", "abc"],
            ["--device", sock, "--baud", "0"],
            ["--device", sock, "--baud", "-9600"],
            ["--device", sock, "--baud"],
            ["--device", sock, "--duration", "-1"],
            ["--device", sock, "--duration", "nan"],
            ["--device", sock, "--duration", "2s"],
            ["--device", sock, "--stop-timeout", "x"],
            ["--device", sock, "--connect-timeout", "inf"],
            ["--device", sock, "--lcm-url", ""],
            ["--device", sock, "--lcm-url", "file://" + os.path.join(self.dir, "a.log")],  # read mode
            ["--device", sock, "--lcm-url", "file://" + os.path.join(self.dir, "a.log") + "?mode=r"],
            ["--device", sock, "--lcm-url", "file://?mode=w"],
        ]
        for args in cases:
            with self.subTest(args=args):
                rc, out, err = self.run_bad(args)
                self.assertEqual(rc, 2, err)
                self.assertIn("jaco-uart-bridge:", err)
                self.assertEqual(out, "")

    def test_baud_range_ends(self):
        # One range for every tool (rs485_proto's RS_BAUD_MIN/MAX): the ends pass the option check
        # (then the missing socket is a set-up error, 3), one beyond them is a bad argument (2).
        sock = "unix:" + os.path.join(self.dir, "none.sock")
        for baud, want in (("1199", 2), ("1200", 3), ("12000000", 3), ("12000001", 2)):
            with self.subTest(baud=baud):
                rc, _, err = self.run_bad(["--device", sock, "--baud", baud, "--connect-timeout", "0"])
                self.assertEqual(rc, want, err)
                if want == 2:
                    self.assertIn("[1200, 12000000]", err)

    def test_full_stdout_exits_4(self):
        with open("/dev/full", "w") as full:
            p = subprocess.run([os.path.join(BIN, "jaco-uart-bridge"), "--help"], stdout=full,
                               stderr=subprocess.PIPE, text=True, timeout=20)
        self.assertEqual(p.returncode, 4, p.stderr)
        self.assertIn("cannot write stdout", p.stderr)
        path, srv = self.listen()
        with open("/dev/full", "w") as full:
            b = subprocess.Popen([os.path.join(BIN, "jaco-uart-bridge"), "--device", "unix:" + path,
                                  "--lcm-url", "none"], stdout=full, stderr=subprocess.PIPE, text=True)
        conn, _ = srv.accept()
        conn.close()  # the stream ends at once: the summary goes to the full device
        srv.close()
        _, err = b.communicate(timeout=20)
        self.assertEqual(b.returncode, 4, err)
        self.assertIn("cannot write stdout", err)

    def test_set_up_errors_exit_3_before_reading(self):
        path, srv = self.listen()  # a live socket: a set-up error must come before any read
        regular = os.path.join(self.dir, "plain")
        open(regular, "w").close()
        ok_url = "file://%s?mode=w" % os.path.join(self.dir, "x.log")
        cases = [
            ["--device", os.path.join(self.dir, "no-such-tty")],
            ["--device", regular],  # not a tty
            ["--device", "unix:" + os.path.join(self.dir, "missing.sock"), "--connect-timeout", "0.2"],
            ["--device", "unix:" + "/" + "x" * 120],  # longer than sun_path
            ["--device", "unix:" + path, "--lcm-url", "file://%s/no-dir/x.log?mode=w" % self.dir],
            ["--device", "unix:" + path, "--lcm-url", "file://%s/x.log?mode=w" % regular],  # dir is a file
            ["--device", "unix:" + path, "--lcm-url", "file://%s?mode=w" % self.dir],  # log is a directory
            ["--device", "unix:" + path, "--lcm-url", "bogus://nowhere"],  # lcm_create fails
            ["--device", os.path.join(self.dir, "no-such-tty"), "--lcm-url", ok_url],
        ]
        for args in cases:
            with self.subTest(args=args):
                t0 = time.time()
                rc, out, err = self.run_bad(args)
                self.assertEqual(rc, 3, err)
                self.assertIn("jaco-uart-bridge:", err)
                self.assertNotIn("summary", out)
                self.assertLess(time.time() - t0, 5)
        # Nothing connected to the live socket: every check came first.
        srv.setblocking(False)
        with self.assertRaises(BlockingIOError):
            srv.accept()
        srv.close()

    def test_unwritable_log_directory_exits_3(self):
        ro = os.path.join(self.dir, "ro")
        os.mkdir(ro)
        os.chmod(self.dir, 0o755)
        if os.geteuid() == 0:
            # root writes anywhere: run the bridge as nobody, for whom ro (root's, 0755) is read-only.
            prefix = ["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups"]
            os.chmod(ro, 0o755)
        else:
            prefix = []
            os.chmod(ro, 0o555)
        rc, out, err = self.run_bad(["--device", "unix:" + os.path.join(self.dir, "x.sock"),
                                     "--lcm-url", "file://%s/x.log?mode=w" % ro], prefix)
        self.assertEqual(rc, 3, err)
        self.assertIn("not writable", err)
        # An existing log file that is not writable.
        log = os.path.join(ro, "old.log")
        open(log, "w").close()
        os.chmod(log, 0o444)
        os.chmod(ro, 0o777)
        rc, out, err = self.run_bad(["--device", "unix:" + os.path.join(self.dir, "x.sock"),
                                     "--lcm-url", "file://%s?mode=w" % log], prefix)
        self.assertEqual(rc, 3, err)
        self.assertIn("not writable", err)
        os.chmod(ro, 0o755)

    def test_socket_reset_is_the_end_of_the_stream(self):
        # qemu ending with the stop request unread resets the socket: still the end (exit 0).
        path, srv = self.listen()
        b = Bridge(["--device", "unix:" + path, "--lcm-url", "none"])
        conn, _ = srv.accept()
        b.wait_ready()
        conn.sendall(frame(LCM, 0, b"A", b"x"))
        conn.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, struct.pack("ii", 1, 0))  # RST on close
        time.sleep(0.2)
        conn.close()
        rc, out, err = b.finish()
        self.assertEqual(rc, 0, err)
        s = parse_summary(out)
        self.assertEqual(s["ended by"], "end of stream")
        self.assertEqual(int(s["good frames"]), 1)
        srv.close()


def main():
    global BIN
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    args, rest = ap.parse_known_args()
    BIN = args.bin
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)


if __name__ == "__main__":
    main()
