#!/usr/bin/env python3
"""jaco-pendant on the host (no CAN needed): every bad-input path ends with the documented exit
code before anything is sent; without AF_CAN (or without the interface) the set-up fails with
exit 3 and says why; --dry-run's frames (candump -l on stdout) are checked by pendant_check with
the core's CRC-8: period, counters and their wrap, `heartbeat off`, exactly one bad frame per
`corrupt ... 1`; a wait with no controller times out with exit 4; the keys; the space mouse
through libspnav against a fake spacenavd (tests/tools/fake_spacenavd.py).

usage: test_pendant_cli.py --bin BUILD/bin   (pendant_check is in BUILD/tests)
"""
import argparse
import errno
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from fake_spacenavd import FakeSpacenavd, REQ_TAG, REQ_CHANGE_PROTO  # noqa: E402

BIN = None
CHECK = None


def pendant(*args, env=None, stdin=subprocess.DEVNULL, timeout=60):
    p = subprocess.run([os.path.join(BIN, "jaco-pendant")] + list(args), stdin=stdin, stdout=subprocess.PIPE,
                       stderr=subprocess.PIPE, text=True, timeout=timeout, env=env)
    return p.returncode, p.stdout, p.stderr


def frames(text):
    return [ln for ln in text.splitlines() if ln.startswith("(")]


def check(text, node=16):
    """pendant_check's numbers per id: {0x190: {'frames': .., 'bad_crc': .., ...}}."""
    p = subprocess.run([CHECK, str(node)], input="\n".join(frames(text)) + "\n", stdout=subprocess.PIPE, text=True,
                       check=True)
    out = {}
    for ln in p.stdout.splitlines():
        w = ln.split()
        vals = dict(zip(w[2::2], w[3::2]))
        out[int(w[1], 16)] = {k: (float(v) if "." in v else int(v)) for k, v in vals.items()}
    return out


def frame_data(line):
    ident, data = line.split()[2].split("#")
    return int(ident, 16), bytes.fromhex(data)


class Tmp(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="pendant-")

    def script(self, text, name="s.txt"):
        path = os.path.join(self.dir, name)
        with open(path, "w") as f:
            f.write(text)
        return path


class BadInput(Tmp):
    def test_help(self):
        rc, out, _ = pendant("--help")
        self.assertEqual(rc, 0)
        for word in ("--script", "--keyboard", "--spacemouse", "--log", "Exit: 0", "4 a wait timed out",
                     "5 stdout or the --log file could not be written"):
            self.assertIn(word, out)

    def test_usage_errors(self):
        s = self.script("0 end\n")
        cases = [
            ([], "one of --script FILE, --keyboard, --spacemouse is required"),
            (["--interface", "vcan0"], "is required"),
            (["--interface", "vcan0", "--keyboard", "--spacemouse"], "only one of"),
            (["--interface", "vcan0", "--script", s, "--keyboard"], "only one of"),
            (["--interface", "vcan0", "--keyboard", "--node", "0"], "--node: not a node id"),
            (["--interface", "vcan0", "--keyboard", "--node", "128"], "--node: not a node id"),
            (["--interface", "vcan0", "--keyboard", "--node", "x"], "--node: not a node id"),
            (["--interface", "vcan0", "--keyboard", "--node"], "--node: not a node id"),
            (["--interface", "vcan0", "--keyboard", "--controller-node", "300"], "--controller-node"),
            (["--interface", "vcan0", "--keyboard", "--node", "1"], "the pendant's node id is the controller's"),
            (["--interface", "vcan0", "--keyboard", "--period-ms", "0"], "--period-ms"),
            (["--interface", "vcan0", "--keyboard", "--period-ms", "5ms"], "--period-ms"),
            (["--interface", "vcan0", "--keyboard", "--duration", "-1"], "--duration"),
            (["--interface", "a-very-long-interface-name", "--keyboard"], "longer than 15"),
            (["--keyboard"], "--interface: required"),
            (["--interface", "vcan0", "--keyboard", "--bogus"], "unknown option"),
            (["--interface", "vcan0", "--script"], "missing file"),
            (["--interface", "vcan0", "--keyboard", "--log"], "missing file"),
        ]
        for args, says in cases:
            rc, out, err = pendant(*args)
            self.assertEqual(rc, 2, (args, err))
            self.assertIn(says, err, args)
            self.assertEqual(frames(out), [], args)

    def test_bad_script_refused_before_anything(self):
        log = os.path.join(self.dir, "bus.log")
        for text, line, says in [
            ("0 enable enabled\n# ok\n\n1 fly away\n", 4, "unknown action 'fly'"),
            ("0 axes 0 0 0 0 0 351\n", 1, "axes: value 6 '351'"),
            ("0 buttons 0xZZ\n", 1, "buttons: '0xZZ' is not a mask"),
            ("0 wait state\n", 1, "wait state: missing name"),
            ("0 enable enabled\n1 wait\n", 2, "wait: missing what"),
            ("zero end\n", 1, "delay 'zero' is not a number"),
            ("# nothing\n", 1, "the script has no action"),
        ]:
            s = self.script(text)
            rc, out, err = pendant("--dry-run", "--script", s, "--log", log)
            self.assertEqual(rc, 2, text)
            self.assertIn("%s:%d: %s" % (s, line, says), err, text)
            self.assertEqual(frames(out), [], text)
            self.assertFalse(os.path.exists(log), "the log was opened for a refused script")
        rc, _, err = pendant("--dry-run", "--script", os.path.join(self.dir, "missing.txt"))
        self.assertEqual(rc, 2)
        self.assertIn("cannot open the script", err)

    def test_unwritable_log_is_setup_error(self):
        s = self.script("0 enable enabled\n1 end\n")
        rc, out, err = pendant("--dry-run", "--script", s, "--log", os.path.join(self.dir, "no", "dir", "x.log"))
        self.assertEqual(rc, 3)
        self.assertIn("--log", err)
        self.assertEqual(frames(out), [])
        os.chmod(self.dir, 0o500)
        try:
            if os.geteuid() != 0:  # root writes anyway
                rc, out, err = pendant("--dry-run", "--script", s, "--log", os.path.join(self.dir, "x.log"))
                self.assertEqual(rc, 3)
                self.assertEqual(frames(out), [])
        finally:
            os.chmod(self.dir, 0o700)

    def test_full_device_stops_with_exit_5(self):
        # stdout (the dry-run frames) or the --log on a full device: the frames are lost, so the
        # pendant stops at the first failed write with exit 5 instead of playing on to exit 0.
        s = self.script("0 enable enabled\n30 end\n")
        for args, out, says in [(["--dry-run", "--script", s], "/dev/full", "cannot write stdout"),
                                (["--dry-run", "--script", s, "--log", "/dev/full"], "/dev/null", "--log /dev/full"),
                                (["--help"], "/dev/full", "cannot write stdout")]:
            t0 = time.time()
            with open(out, "w") as f:
                p = subprocess.run([os.path.join(BIN, "jaco-pendant")] + args, stdin=subprocess.DEVNULL, stdout=f,
                                   stderr=subprocess.PIPE, text=True, timeout=60)
            self.assertEqual(p.returncode, 5, (args, p.stderr))
            self.assertIn(says, p.stderr, args)
            self.assertLess(time.time() - t0, 10, args)  # not the script's 30 s

    def test_no_can_is_setup_error(self):
        s = self.script("0 enable enabled\n1 end\n")
        log = os.path.join(self.dir, "bus.log")
        rc, out, err = pendant("--interface", "nocan9", "--script", s, "--log", log)
        self.assertEqual(rc, 3, err)
        try:
            socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW).close()
            have_can = True
        except OSError as e:
            self.assertEqual(e.errno, errno.EAFNOSUPPORT)
            have_can = False
        if have_can:
            self.assertIn("no CAN interface 'nocan9'", err)
        else:
            self.assertIn("this kernel has no AF_CAN (SocketCAN)", err)
        self.assertEqual(os.path.getsize(log), 0)  # checked (opened), nothing written

    def test_spacenavd_missing_is_setup_error(self):
        env = dict(os.environ, SPNAV_SOCKET=os.path.join(self.dir, "none.sock"))
        rc, out, err = pendant("--dry-run", "--spacemouse", "--duration", "1", env=env)
        self.assertEqual(rc, 3)
        self.assertIn("spacenavd not reachable", err)
        self.assertEqual(frames(out), [])


class DryRun(Tmp):
    def test_periodic_frames_counters_crc_wrap(self):
        # 5 ms period, 1.6 s: about 320 periods, so every counter wraps at least once.
        s = self.script("0 enable enabled\n0 axes 10 -20 30 -40 50 -60\n1.6 end\n")
        log = os.path.join(self.dir, "bus.log")
        rc, out, err = pendant("--dry-run", "--quiet", "--period-ms", "5", "--script", s, "--log", log,
                               "--interface", "vcan0")
        self.assertEqual(rc, 0, err)
        st = check(out)
        self.assertEqual(sorted(st), [0x190, 0x290, 0x390, 0x710])
        for ident, v in st.items():
            self.assertGreater(v["frames"], 260, hex(ident))
            self.assertAlmostEqual(v["mean_ms"], 5.0, delta=1.0, msg=hex(ident))  # +-20 %
            self.assertEqual(v["bad_len"], 0)
            if ident != 0x710:
                self.assertEqual(v["bad_crc"], 0, hex(ident))
                self.assertEqual(v["bad_counter"], 0, hex(ident))
                self.assertGreaterEqual(v["wraps"], 1, hex(ident))
        with open(log) as f:
            logged = f.read().splitlines()
        self.assertEqual(logged, frames(out))  # the log holds exactly the frames sent
        self.assertTrue(all(" vcan0 " in ln for ln in logged))
        ident, data = frame_data([ln for ln in logged if " 290#" in ln][-1])
        self.assertEqual([int.from_bytes(data[i:i + 2], "little", signed=True) for i in (0, 2, 4)], [10, -20, 30])
        ident, data = frame_data([ln for ln in logged if " 190#" in ln][-1])
        self.assertEqual(data[0], 1)  # enabled

    def test_heartbeat_off_and_corruptions(self):
        s = self.script("0 enable enabled\n0.1 corrupt crc 1\n0.1 heartbeat off\n0.3 heartbeat on\n"
                        "0.1 corrupt counter 1\n0.1 corrupt dlc 1\n0.1 nmt preop\n0.05 end\n")
        rc, out, err = pendant("--dry-run", "--script", s)
        self.assertEqual(rc, 0, err)
        st = check(out)
        for ident in (0x190, 0x290, 0x390, 0x710):
            self.assertGreater(st[ident]["max_gap_ms"], 280, hex(ident))  # all fell silent
            self.assertLess(st[ident]["max_gap_ms"], 400, hex(ident))
        self.assertEqual(st[0x190]["bad_crc"], 1)
        self.assertEqual(st[0x190]["bad_counter"], 1)
        self.assertEqual(st[0x190]["bad_len"], 1)
        for ident in (0x290, 0x390):
            self.assertEqual(st[ident]["bad_crc"] + st[ident]["bad_counter"] + st[ident]["bad_len"], 0)
        hb = [frame_data(ln)[1] for ln in frames(out) if " 710#" in ln]
        self.assertEqual(hb[0], b"\x05")
        self.assertEqual(hb[-1], b"\x7f")
        for word in ("sent enable=enabled", "sent corrupt=crc*1", "sent heartbeat=off", "sent nmt=preop", "end"):
            self.assertIn(word, out)

    def test_other_node_and_period(self):
        s = self.script("0.3 end\n")
        rc, out, err = pendant("--dry-run", "--quiet", "--node", "0x22", "--controller-node", "5",
                               "--period-ms", "25", "--script", s)
        self.assertEqual(rc, 0, err)
        st = check(out, node=0x22)
        self.assertEqual(sorted(st), [0x1A2, 0x2A2, 0x3A2, 0x722])
        self.assertAlmostEqual(st[0x1A2]["mean_ms"], 25.0, delta=5.0)

    def test_wait_times_out(self):
        s = self.script("0 enable enabled\n# the controller never answers here\n0 wait state RUNNING 0.3\n0 end\n")
        t0 = time.monotonic()
        rc, out, err = pendant("--dry-run", "--script", s)
        self.assertEqual(rc, 4, err)
        self.assertGreater(time.monotonic() - t0, 0.25)
        self.assertIn("%s:3: wait state=RUNNING timed out after 0.3 s; last seen: no controller status frame" % s, err)

    def test_signal_stops_a_script(self):
        s = self.script("0 enable enabled\n60 end\n")
        p = subprocess.Popen([os.path.join(BIN, "jaco-pendant"), "--dry-run", "--script", s],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        time.sleep(0.3)
        p.send_signal(signal.SIGTERM)
        out, err = p.communicate(timeout=10)
        self.assertEqual(p.returncode, 1)
        self.assertIn("SIGTERM", err)

    def test_keys(self):
        r, w = os.pipe()
        p = subprocess.Popen([os.path.join(BIN, "jaco-pendant"), "--dry-run", "--keyboard", "--period-ms", "5"],
                             stdin=r, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        os.close(r)
        for key in b"esrhhpq":
            time.sleep(0.1)
            os.write(w, bytes([key]))
        out, err = p.communicate(timeout=10)
        os.close(w)
        self.assertEqual(p.returncode, 0, err)
        for word in ("sent enable=enabled", "sent estop=pressed", "sent enable=released", "sent heartbeat=off",
                     "sent heartbeat=on", "sent enable=panic"):
            self.assertIn(word, out)
        safety = [frame_data(ln)[1] for ln in frames(out) if " 190#" in ln]
        seen = []
        for d in safety:
            if not seen or seen[-1] != (d[0], d[1]):
                seen.append((d[0], d[1]))
        self.assertEqual(seen, [(0, 0), (1, 0), (1, 1), (0, 1), (2, 1)])
        self.assertGreater(check(out)[0x190]["max_gap_ms"], 60)  # h: silent for about 100 ms


class SpaceMouse(Tmp):
    def run_mouse(self, events, proto=1, duration="1.2"):
        path = os.path.join(self.dir, "spnav.sock")
        d = FakeSpacenavd(path, events, proto=proto).start()
        env = dict(os.environ, SPNAV_SOCKET=path)
        try:
            rc, out, err = pendant("--dry-run", "--spacemouse", "--duration", duration, "--period-ms", "10", env=env)
        finally:
            d.close()
        self.assertIsNone(d.error)
        return rc, out, err, d

    def axes_seen(self, out):
        seen = []
        lin = None
        for ln in frames(out):
            ident, data = frame_data(ln)
            if ident == 0x290:
                lin = [int.from_bytes(data[i:i + 2], "little", signed=True) for i in (0, 2, 4)]
            elif ident == 0x390 and lin is not None:
                a = tuple(lin + [int.from_bytes(data[i:i + 2], "little", signed=True) for i in (0, 2, 4)])
                if not seen or seen[-1] != a:
                    seen.append(a)
        return seen

    def test_motion_buttons_and_hang_up(self):
        rc, out, err, d = self.run_mouse([("sleep", 0.2), ("motion", (10, -20, 400, -500, 5, 0)), ("press", 0),
                                          ("press", 3), ("sleep", 0.2), ("release", 0),
                                          ("motion", (1, 2, 3, 4, 5, 6)), ("sleep", 0.2), ("close",)])
        self.assertEqual(rc, 0, err)
        self.assertEqual(d.handshake, REQ_TAG | REQ_CHANGE_PROTO | 1)  # libspnav 1.0 asks for protocol 1
        self.assertEqual(self.axes_seen(out), [(0, 0, 0, 0, 0, 0), (10, -20, 350, -350, 5, 0), (1, 2, 3, 4, 5, 6),
                                               (0, 0, 0, 0, 0, 0)])
        buttons = []
        for ln in frames(out):
            ident, data = frame_data(ln)
            if ident == 0x190 and (not buttons or buttons[-1] != data[2] | data[3] << 8):
                buttons.append(data[2] | data[3] << 8)
        self.assertEqual(buttons, [0x0000, 0x0009, 0x0008, 0x0000])
        self.assertIn("spacemouse axes=10,-20,350,-350,5,0", out)
        self.assertIn("spacenavd closed the connection", err)
        st = check(out)
        self.assertEqual(st[0x290]["bad_crc"] + st[0x390]["bad_crc"], 0)

    def test_old_daemon_without_protocol_answer(self):
        # An old spacenavd does not answer the protocol request: libspnav waits 300 ms and speaks protocol 0.
        rc, out, err, d = self.run_mouse([("sleep", 0.5), ("motion", (7, 0, 0, 0, 0, -7)), ("sleep", 0.3)],
                                         proto=None, duration="1.2")
        self.assertEqual(rc, 0, err)
        self.assertIn((7, 0, 0, 0, 0, -7), self.axes_seen(out))


def main():
    global BIN, CHECK
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    args, rest = ap.parse_known_args()
    BIN = os.path.abspath(args.bin)
    CHECK = os.path.join(os.path.dirname(BIN), "tests", "pendant_check")
    for exe in (os.path.join(BIN, "jaco-pendant"), CHECK):
        if not os.access(exe, os.X_OK):
            sys.exit("missing %s (build it first)" % exe)
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)


if __name__ == "__main__":
    main()
