#!/usr/bin/env python3
"""jaco-ros-bridge's command line: --help, and every bad input ends promptly with its
documented exit code and a message naming the problem (2: bad option or value, an LCM URL
LCM refuses; 3: no ROS master within --master-wait), never a hang.

usage: test_ros_bridge_cli.py --bin BUILD/bin
"""
import argparse
import os
import socket
import subprocess
import sys
import time
import unittest

BIN = None


def free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def run(args, env_extra=None, timeout=20):
    env = dict(os.environ)
    # A master URI where nothing listens: no test may find some other roscore.
    env["ROS_MASTER_URI"] = f"http://127.0.0.1:{free_port()}"
    env["ROS_HOSTNAME"] = "127.0.0.1"
    env.update(env_extra or {})
    t0 = time.monotonic()
    p = subprocess.run([os.path.join(BIN, "jaco-ros-bridge")] + args, env=env, capture_output=True, text=True,
                       timeout=timeout)
    return p.returncode, p.stdout, p.stderr, time.monotonic() - t0


class Cli(unittest.TestCase):
    def test_help(self):
        rc, out, err, _ = run(["--help"])
        self.assertEqual(rc, 0, err)
        for word in ("/joint_states", "/diagnostics", "takes no commands", "Exit codes", "--lcm-url",
                     "--master-wait", "j2n6s300"):
            self.assertIn(word, out)

    def test_help_write_error(self):
        with open("/dev/full", "w") as full:
            p = subprocess.run([os.path.join(BIN, "jaco-ros-bridge"), "--help"], stdout=full, timeout=10)
        self.assertEqual(p.returncode, 1)

    def test_bad_options(self):
        cases = [
            (["--bogus"], "unknown argument '--bogus'"),
            (["--lcm-url"], "--lcm-url needs a value"),
            (["--lcm-url="], "bad value '' for --lcm-url"),
            (["--status-rate", "0"], "bad value '0' for --status-rate"),
            (["--status-rate", "11"], "bad value '11' for --status-rate"),
            (["--status-rate=abc"], "bad value 'abc' for --status-rate"),
            (["--master-wait", "-1"], "bad value '-1' for --master-wait"),
            (["--finger-scale", "nan"], "bad value 'nan' for --finger-scale"),
            (["--prefix", "9arm"], "bad value '9arm' for --prefix"),
            (["--prefix", "j2/n6"], "bad value 'j2/n6' for --prefix"),
            (["positional"], "unknown argument 'positional'"),
        ]
        for args, msg in cases:
            with self.subTest(args=args):
                rc, _, err, dt = run(args + ["--lcm-url", "memq://"] if args[0] != "--lcm-url" else args)
                self.assertEqual(rc, 2, err)
                self.assertIn(msg, err)
                self.assertLess(dt, 5.0)

    def test_bad_lcm_url(self):
        for url in ("nope://x", "file:///nonexistent/dir/log.lcm"):
            with self.subTest(url=url):
                rc, _, err, dt = run(["--lcm-url", url, "--master-wait", "0"])
                self.assertEqual(rc, 2, err)
                self.assertIn(f"cannot open LCM URL '{url}'", err)
                self.assertLess(dt, 5.0)

    def test_no_master(self):
        port = free_port()
        rc, _, err, dt = run(["--lcm-url", "memq://", "--master-wait", "1"],
                             {"ROS_MASTER_URI": f"http://127.0.0.1:{port}"})
        self.assertEqual(rc, 3, err)
        self.assertIn(f"no ROS master at http://127.0.0.1:{port} within 1 s", err)
        self.assertGreaterEqual(dt, 0.9)  # it did wait ...
        self.assertLess(dt, 6.0)          # ... and did not hang

    def test_no_master_wait_zero(self):
        rc, _, err, dt = run(["--lcm-url", "memq://", "--master-wait", "0"])
        self.assertEqual(rc, 3, err)
        self.assertLess(dt, 5.0)


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    a, rest = ap.parse_known_args()
    BIN = a.bin
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)
