#!/usr/bin/env python3
"""fake_spacenavd.py as a program: a session replayed to libspnav itself (Debian's libspnav 1.0,
through ctypes, SPNAV_SOCKET) arrives in order, paced by wall time from the connection, with
--repeat-ms resending non-zero motion only, --start-after, --loop and --hold; requests are
answered; the connection closes at the session's end; every bad-input path exits with its
documented code and says where (FILE:LINE for a session).

usage: test_fake_spacenavd.py
"""
import json
import re
import os
import socket
import struct
import subprocess
import sys
import tempfile
import time
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
DAEMON = os.path.join(HERE, "fake_spacenavd.py")
sys.path.insert(0, HERE)
import fake_spacenavd as fsd  # noqa: E402

# A libspnav client in a process of its own (libspnav keeps one connection per process):
# prints one JSON line per event with its arrival time from the connection, and "closed"
# when the daemon went away.
CLIENT = r"""
import ctypes, json, select, sys, time
lib = ctypes.CDLL("libspnav.so.0")
dur = float(sys.argv[1])
if lib.spnav_open() != 0:
    print(json.dumps({"open": "failed"})); sys.exit(3)
t0 = time.monotonic()
print(json.dumps({"protocol": lib.spnav_protocol()}), flush=True)
fd = lib.spnav_fd()
buf = ctypes.create_string_buffer(128)
while time.monotonic() - t0 < dur:
    r, _, _ = select.select([fd], [], [], 0.01)
    if not r:
        continue
    n = lib.spnav_poll_event(buf)
    if n == 0:
        # readable with nothing decoded: the daemon closed the connection
        peek = __import__("socket").socket(fileno=__import__("os").dup(fd))
        try:
            data = peek.recv(1, __import__("socket").MSG_PEEK | __import__("socket").MSG_DONTWAIT)
        except BlockingIOError:
            data = b"x"
        if data == b"":
            print(json.dumps({"closed": time.monotonic() - t0}), flush=True)
            break
        continue
    v = __import__("struct").unpack_from("=8i", buf.raw)
    t = time.monotonic() - t0
    if v[0] == 1:
        print(json.dumps({"t": t, "motion": list(v[1:7]), "period": v[7]}), flush=True)
    elif v[0] == 2:
        print(json.dumps({"t": t, "press" if v[1] else "release": v[2]}), flush=True)
"""


def client(sock, dur):
    env = dict(os.environ, SPNAV_SOCKET=sock)
    return subprocess.Popen([sys.executable, "-c", CLIENT, str(dur)], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def lines(p, timeout=30):
    out, err = p.communicate(timeout=timeout)
    return [json.loads(x) for x in out.splitlines() if x.strip()], err


class Tmp(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="fake-spnav-")
        self.sock = os.path.join(self.dir, "spnav.sock")
        self.procs = []

    def tearDown(self):
        for p in self.procs:
            if p.poll() is None:
                p.kill()
                p.wait()
            p.stdout.close()
            p.stderr.close()

    def session(self, text, name="s.txt"):
        path = os.path.join(self.dir, name)
        with open(path, "w") as f:
            f.write(text)
        return path

    def daemon(self, *args):
        p = subprocess.Popen([sys.executable, DAEMON, "--socket", self.sock] + list(args),
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.procs.append(p)
        deadline = time.monotonic() + 10
        while not os.path.exists(self.sock) and time.monotonic() < deadline and p.poll() is None:
            time.sleep(0.01)
        self.assertTrue(os.path.exists(self.sock), p.stderr.read() if p.poll() is not None else "no socket")
        return p

    def run_daemon(self, *args, timeout=30):
        p = subprocess.run([sys.executable, DAEMON] + list(args), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                           text=True, timeout=timeout)
        return p.returncode, p.stderr


SESSION = """# jaco-teleop-session 1
0.000 motion 0 0 0 0 0 0
0.300 press 1
0.350 release 1
0.500 motion 350 0 -20 0 0 0
1.000 motion 0 0 0 0 0 0
1.200 motion 0 0 0 0 184 0
1.500 motion 0 0 0 0 0 0
"""


class Replay(Tmp):
    def test_paced_in_order_then_closed(self):
        s = self.session(SESSION)
        d = self.daemon("--session", s)
        evs, err = lines(client(self.sock, 5))
        self.assertEqual(d.wait(10), 0, d.stderr.read())
        self.assertEqual(evs[0], {"protocol": 1}, err)
        got = evs[1:]
        self.assertIn("closed", got[-1], "the daemon closes at the session's end")
        body = got[:-1]
        want = fsd.parse_session(s)
        self.assertEqual(len(body), len(want))
        for e, (t, kind, val) in zip(body, want):
            if kind == "motion":
                self.assertEqual(e["motion"], list(val))
                self.assertEqual(e["period"], fsd.MOTION_PERIOD_MS)
            else:
                self.assertEqual(e[kind], val)
            # paced from the connection: never early, and late by no more than scheduling
            self.assertGreaterEqual(e["t"], t - 0.02, (e, t))
            self.assertLess(e["t"], t + 0.25, (e, t))
        self.assertGreaterEqual(got[-1]["closed"], 1.45)

    def test_repeat_resends_non_zero_motion_only(self):
        s = self.session(SESSION)
        self.daemon("--session", s, "--repeat-ms", "100")
        evs, _ = lines(client(self.sock, 5))
        full = [e for e in evs if e.get("motion") == [350, 0, -20, 0, 0, 0]]
        # 0.5 s held: the change and about 4 repeats, each ~100 ms apart
        self.assertTrue(4 <= len(full) <= 6, len(full))
        gaps = [b["t"] - a["t"] for a, b in zip(full, full[1:])]
        self.assertTrue(all(0.07 < g < 0.2 for g in gaps), gaps)
        zero = [e for e in evs if e.get("motion") == [0, 0, 0, 0, 0, 0]]
        self.assertEqual(len(zero), 3, "zero motion is not repeated")

    def test_start_after_counts_from_the_daemon(self):
        s = self.session("0 motion 1 2 3 4 5 6\n0.8 press 0\n")
        self.daemon("--session", s, "--start-after", "0.5")
        time.sleep(0.3)
        t_conn = time.monotonic()
        evs, _ = lines(client(self.sock, 3))
        first = [e for e in evs if "motion" in e][0]
        press = [e for e in evs if "press" in e][0]
        # time 0 is 0.5 s after the daemon listened, about 0.2 s after this client connected
        self.assertLess(first["t"], 0.45)
        self.assertGreater(press["t"], 0.75)
        self.assertLess(press["t"], 1.3)
        self.assertGreater(time.monotonic() - t_conn, 0.8)

    def test_hold_keeps_the_connection_and_loop_replays(self):
        s = self.session("0 press 1\n0.2 release 1\n")
        self.daemon("--session", s, "--hold")
        evs, _ = lines(client(self.sock, 1.0))
        self.assertFalse(any("closed" in e for e in evs), evs)
        self.assertEqual(len([e for e in evs if "press" in e]), 1)
        os.unlink(self.sock) if os.path.exists(self.sock) else None
        time.sleep(0.3)
        self.sock = os.path.join(self.dir, "loop.sock")
        d = self.daemon("--session", s, "--loop")
        evs, _ = lines(client(self.sock, 1.1))
        self.assertGreaterEqual(len([e for e in evs if "press" in e]), 4, evs)
        self.assertFalse(any("closed" in e for e in evs))
        self.assertEqual(d.wait(10), 0, "a client leaving a looped session is how it ends")

    def test_requests_are_answered(self):
        s = self.session("0 motion 0 0 0 0 0 0\n1.0 motion 0 0 0 0 0 0\n")
        self.daemon("--session", s)
        c = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        c.connect(self.sock)
        c.settimeout(5)
        c.sendall(struct.pack("=I", fsd.REQ_TAG | fsd.REQ_CHANGE_PROTO | 1))
        self.assertEqual(struct.unpack("=I", c.recv(4))[0], fsd.REQ_TAG | fsd.REQ_CHANGE_PROTO | 1)
        req = fsd.REQ_TAG | 0x2002   # number of axes
        c.sendall(struct.pack("=8i", req, 0, 0, 0, 0, 0, 0, 0))
        got = []
        while len(got) < 2:
            data = b""
            while len(data) < 32:
                data += c.recv(32 - len(data))
            got.append(struct.unpack("=8i", data))
        self.assertIn((req, 0, 0, 0, 0, 0, 0, 0), got)
        c.close()

    def test_a_client_that_breaks_the_protocol_exits_5(self):
        s = self.session("0 motion 0 0 0 0 0 0\n")
        d = self.daemon("--session", s)
        c = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        c.connect(self.sock)
        c.sendall(b"HELO")
        self.assertEqual(d.wait(10), 5)
        self.assertIn("not a protocol request", d.stderr.read())
        c.close()

    def test_a_client_that_leaves_early_exits_5(self):
        s = self.session("0 motion 0 0 0 0 0 0\n2 motion 0 0 0 0 0 0\n")
        d = self.daemon("--session", s)
        lines(client(self.sock, 0.3))
        self.assertEqual(d.wait(10), 5)
        self.assertIn("went away before the session's end", d.stderr.read())


class BadInput(Tmp):
    def test_help(self):
        p = subprocess.run([sys.executable, DAEMON, "--help"], stdout=subprocess.PIPE, text=True)
        self.assertEqual(p.returncode, 0)
        for word in ("--session", "--repeat-ms", "--start-after", "--loop", "--hold", "Exit: 0"):
            self.assertIn(word, p.stdout)

    def test_bad_sessions_name_file_and_line(self):
        for text, line, says in [
            ("0 motion 0 0 0 0 0\n", 1, "motion needs 6 axes"),
            ("# jaco-teleop-session 2\n0 press 1\n", 1, "session format version '2'"),
            ("\n# c\n0 motion 0 0 0 0 0 x\n", 3, "axis 6 'x' is not an integer"),
            ("0 motion 0 0 0 0 0 40000\n", 1, "beyond +-32767"),
            ("0 press\n", 1, "press needs one button number"),
            ("0 press 32\n", 1, "button 32 is not 0..31"),
            ("1 press 0\n0.5 release 0\n", 2, "before the previous event"),
            ("-1 press 0\n", 1, "not a time in seconds >= 0"),
            ("nan press 0\n", 1, "not a time"),
            ("zero press 0\n", 1, "'zero' is not a number"),
            ("0 wiggle 1\n", 1, "unknown event 'wiggle'"),
            ("0\n", 1, "missing the event"),
            ("# nothing\n", 1, "the session has no event"),
        ]:
            s = self.session(text)
            rc, err = self.run_daemon("--socket", self.sock, "--session", s)
            self.assertEqual(rc, 2, (text, err))
            self.assertRegex(err, r"%s:%d: [^\n]*%s" % (re.escape(s), line, re.escape(says)), text)
            self.assertFalse(os.path.exists(self.sock), "a socket was made for a refused session")
        rc, err = self.run_daemon("--socket", self.sock, "--session", os.path.join(self.dir, "missing"))
        self.assertEqual(rc, 2)
        self.assertIn("cannot read", err)

    def test_usage_errors(self):
        s = self.session("0 press 0\n")
        for args, says in [
            ([], "required"),
            (["--socket", self.sock], "--session"),
            (["--socket", self.sock, "--session", s, "--repeat-ms", "-1"], "--repeat-ms"),
            (["--socket", self.sock, "--session", s, "--repeat-ms", "x"], "--repeat-ms"),
            (["--socket", self.sock, "--session", s, "--start-after", "-1"], "--start-after"),
            (["--socket", self.sock, "--session", s, "--clients", "-2"], "--clients"),
            (["--socket", self.sock, "--session", s, "--accept-timeout", "0"], "--accept-timeout"),
            (["--socket", self.sock, "--session", s, "--loop", "--hold"], "only one of"),
            (["--socket", self.sock, "--session", s, "--bogus"], "unrecognized"),
        ]:
            rc, err = self.run_daemon(*args)
            self.assertEqual(rc, 2, (args, err))
            self.assertIn(says, err, args)
            self.assertFalse(os.path.exists(self.sock))

    def test_socket_set_up_errors_exit_3(self):
        s = self.session("0 press 0\n")
        rc, err = self.run_daemon("--socket", os.path.join(self.dir, "nodir", "x.sock"), "--session", s)
        self.assertEqual(rc, 3)
        self.assertIn("does not exist", err)
        taken = os.path.join(self.dir, "file")
        open(taken, "w").close()
        rc, err = self.run_daemon("--socket", taken, "--session", s)
        self.assertEqual(rc, 3)
        self.assertIn("is not a socket", err)
        self.assertTrue(os.path.isfile(taken), "a file in the way is never removed")
        rc, err = self.run_daemon("--socket", os.path.join(self.dir, "x" * 120), "--session", s)
        self.assertEqual(rc, 3)
        self.assertIn("longer than", err)

    def test_no_client_exits_4(self):
        s = self.session("0 press 0\n")
        t0 = time.monotonic()
        rc, err = self.run_daemon("--socket", self.sock, "--session", s, "--accept-timeout", "0.5")
        self.assertEqual(rc, 4)
        self.assertIn("no client within 0.5 s", err)
        self.assertLess(time.monotonic() - t0, 5)
        self.assertFalse(os.path.exists(self.sock), "the socket is removed at exit")
        d = self.daemon("--session", s)
        d.send_signal(15)
        self.assertEqual(d.wait(10), 4, "stopped before its client came")
        self.assertIn("stopped after 0 of 1 clients", d.stderr.read())
        self.assertFalse(os.path.exists(self.sock))


if __name__ == "__main__":
    unittest.main(verbosity=2)
