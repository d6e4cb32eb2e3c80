#!/usr/bin/env python3
"""jaco-fw's command line as a user meets it: the short --help, --help-all and --help SECTION,
--version, output that cannot be written (/dev/full: exit 3, the reason on stderr), the boolean
forms, and files of the wrong kind refused before the device is opened.

usage: test_fw_cli.py JACO_FW
"""
import os
import re
import subprocess
import sys
import tempfile
import unittest

FW = None


def run(*args, stdout=subprocess.PIPE):
    p = subprocess.run([FW] + list(args), stdout=stdout, stderr=subprocess.PIPE, universal_newlines=True,
                       timeout=30)
    return p.returncode, p.stdout or "", p.stderr


class Help(unittest.TestCase):
    def test_short_help_is_short_and_lists_the_exit_status(self):
        rc, out, err = run("--help")
        self.assertEqual(rc, 0, err)
        self.assertLess(len(out.splitlines()), 60, out)
        for opt in ("--config FILE", "--device", "--controller", "--trajectory", "--clock", "--lcm-url",
                    "--print-config", "--version", "--help-all", "--help SECTION"):
            self.assertIn(opt, out)
        for code in ("0 stopped on request", "1 ended in FAULT", "2 bad option", "3 device"):
            self.assertIn(code, out)

    def test_help_all_names_every_key_once(self):
        rc, out, err = run("--help-all")
        self.assertEqual(rc, 0, err)
        names = []
        for line in out.splitlines():
            m = re.match(r"  (--\S+(?:, --\S+)?)  \(", line)
            if m:
                names += m.group(1).split(", ")
        self.assertEqual(len(names), len(set(names)), [n for n in set(names) if names.count(n) > 1])
        self.assertNotIn("--lcm-url, --lcm-url", out)
        # Every key --print-config prints is in --help-all as --section-key.
        rc, ini, err = run("--print-config")
        self.assertEqual(rc, 0, err)
        section, keys = None, []
        for line in ini.splitlines():
            if line.startswith("["):
                section = line.strip("[]")
            elif "=" in line and not line.startswith(";"):
                keys.append((section + "-" + line.split("=")[0].strip()).replace("_", "-"))
        self.assertGreater(len(keys), 100)
        for k in keys:
            self.assertIn("--" + k, names)

    def test_help_section(self):
        rc, out, err = run("--help", "link")
        self.assertEqual(rc, 0, err)
        self.assertIn("--link-baud", out)
        self.assertNotIn("--control-controller", out)
        rc, out, err = run("--help", "nosuchsection")
        self.assertEqual(rc, 2)
        self.assertEqual(out, "")
        self.assertIn("nosuchsection", err)

    def test_version(self):
        rc, out, err = run("--version")
        self.assertEqual(rc, 0, err)
        self.assertRegex(out, r"^jaco-fw \d+\.\d+\.\d+\n$")

    def test_unwritable_output_is_exit_3(self):
        for args in (["--print-config"], ["--help"], ["--help-all"], ["--help", "run"], ["--version"]):
            with open("/dev/full", "w") as full:
                rc, _, err = run(*args, stdout=full)
            self.assertEqual(rc, 3, args)
            self.assertIn("cannot write the output to stdout: No space left on device", err, args)


class Values(unittest.TestCase):
    def limiter(self, *args):
        rc, out, err = run(*args, "--print-config")
        self.assertEqual(rc, 0, err)
        return re.search(r"^speed_limiter = (\w+)$", out, re.M).group(1)

    def test_boolean_forms(self):
        for w in ("false", "0", "no", "off", "False"):
            self.assertEqual(self.limiter("--control-speed-limiter", w), "false", w)
            self.assertEqual(self.limiter("--control-speed-limiter=" + w), "false", w)
        self.assertEqual(self.limiter("--control-speed-limiter=false", "--control-speed-limiter"), "true")
        self.assertEqual(self.limiter("--control-speed-limiter=false", "--control-speed-limiter", "on"), "true")
        rc, _, err = run("--control-speed-limiter", "maybe", "--print-config")
        self.assertEqual(rc, 2)
        self.assertIn("'maybe'", err)

    def test_files_of_the_wrong_kind_before_the_device(self):
        with tempfile.TemporaryDirectory() as d:
            fifo = os.path.join(d, "fifo")
            os.mkfifo(fifo)
            bad = os.path.join(d, "bad.ini")
            with open(bad, "w") as f:
                f.write("[link]\nbaud = 3000000\n[control\ncontroller = hold\n")
            dev = ["--device", os.path.join(d, "no-such-tty")]
            for args, says in ((["--config", d], d + ": configuration file is a directory"),
                               (["--config", fifo], fifo + ": configuration file is a FIFO"),
                               (["--config", bad], bad + ":3: malformed section header '[control'"),
                               (["--fault-dump", d], "run.fault_dump (--fault-dump) '%s': is a directory" % d),
                               (["--lcm-url", "file://%s/no/x.log?mode=w" % d], "directory '%s/no' does not exist" % d)):
                rc, _, err = run(*(dev + args))
                self.assertEqual(rc, 2, args)
                self.assertIn(says, err)
                self.assertNotIn("no-such-tty", err, "the device was tried")


if __name__ == "__main__":
    FW = sys.argv.pop(1)
    unittest.main()
