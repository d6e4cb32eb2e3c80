#!/usr/bin/env python3
"""jaco-fw-config-gen: its usage and output errors, a bad configuration failing with jaco-fw's
own message (text identical, the program name aside), and a build step made by
cmake/JacoMcuConfig.cmake that regenerates on a changed INI file and fails on a bad one.

usage: test_fw_config_gen_cli.py --gen GEN --fw JACO_FW --source SRC --cmake CMAKE --generator G
"""
import argparse
import os
import stat
import subprocess
import sys
import tempfile
import textwrap
import unittest

A = None  # the command line
GEN_PREFIX = "jaco-fw-config-gen:"
FW_PREFIX = "jaco-fw:"


def run(cmd, cwd=None):
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, universal_newlines=True,
                       timeout=120, cwd=cwd)
    return p.returncode, p.stdout, p.stderr


def gen(*args, cwd=None, prefix=()):
    return run(list(prefix) + [A.gen] + list(args), cwd=cwd)


def read(path):
    with open(path) as f:
        return f.read()


def write(path, text):
    with open(path, "w") as f:
        f.write(text)
    return path


class Usage(unittest.TestCase):
    def test_help_names_the_exit_codes(self):
        rc, out, _ = gen("--help")
        self.assertEqual(rc, 0)
        self.assertIn("--output FILE.c", out)
        self.assertIn("Exit: 0 written, 2 bad usage or configuration", out)
        self.assertIn("3 output not writable", out)

    def test_bad_usage_exits_2_and_writes_nothing(self):
        with tempfile.TemporaryDirectory() as d:
            out = os.path.join(d, "c.c")
            for args, msg in ((["--clock", "lockstep"], "--output FILE.c is required"),
                              (["--output"], "option --output needs a value"),
                              (["--output="], "--output FILE.c is required"),
                              (["--output", out, "--print-config"], "option --print-config"),
                              (["--output", out, "--no-such-option", "1"], "unknown option --no-such-option"),
                              (["--output", out, "--duration"], "option --duration needs a value"),
                              (["--output", out, "--dur", "3"], "write it in full (--duration)"),
                              (["--output", out, "stray"], "unexpected argument 'stray'")):
                rc, _, err = gen(*args)
                self.assertEqual(rc, 2, args)
                self.assertIn(msg, err, args)
                self.assertEqual(os.listdir(d), [], args)

    def test_unwritable_output_exits_3_before_the_configuration_is_read(self):
        with tempfile.TemporaryDirectory() as d:
            a_file = write(os.path.join(d, "f"), "x")
            os.mkdir(os.path.join(d, "sub"))
            bad_ini = write(os.path.join(d, "bad.ini"), "[nope]\nx = 1\n")
            before = sorted(os.listdir(d))
            for out, why in ((os.path.join(d, "missing", "c.c"), "directory"),
                             (os.path.join(a_file, "c.c"), "directory"),
                             (os.path.join(d, "sub"), "not a regular file"),
                             ("/dev/null", "not a regular file")):
                # A bad INI too: the output is checked first, so 3 and not 2.
                rc, _, err = gen("--output", out, "--config", bad_ini)
                self.assertEqual(rc, 3, out)
                self.assertIn("cannot write the output (option --output)", err)
                self.assertIn(why, err, out)
                self.assertEqual(sorted(os.listdir(d)), before)
            # A directory the generator may not write to. Root writes anywhere: as
            # root the generator runs as nobody, for whom ro (root's, 0755) is read-only.
            ro = os.path.join(d, "ro")
            os.mkdir(ro)
            if os.geteuid() == 0:
                prefix = ["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups"]
                os.chmod(d, 0o755)
                os.chmod(ro, 0o755)
            else:
                prefix = []
                os.chmod(ro, stat.S_IRUSR | stat.S_IXUSR)
            rc, _, err = gen("--output", os.path.join(ro, "c.c"), prefix=prefix)
            self.assertEqual(rc, 3, err)
            self.assertIn("cannot write the output (option --output)", err)
            self.assertEqual(os.listdir(ro), [])

    def test_good_configuration_is_written_whole_and_replaced(self):
        with tempfile.TemporaryDirectory() as d:
            out = os.path.join(d, "c.c")
            rc, _, err = gen("--output", out, "--clock", "lockstep", "--duration", "3")
            self.assertEqual(rc, 0, err)
            text = read(out)
            self.assertIn("const fw_options fw_config_builtin = {", text)
            self.assertIn(".duration_s = 0x1.8p+1,", text)
            self.assertIn("const char fw_config_builtin_ini[] =", text)
            self.assertTrue(text.endswith(";\n"))
            self.assertEqual(os.stat(out).st_mode & 0o777, 0o666 & ~current_umask())
            rc, _, err = gen("--output", out, "--duration", "4")
            self.assertEqual(rc, 0, err)
            self.assertIn(".duration_s = 0x1p+2,", read(out))
            self.assertEqual(os.listdir(d), ["c.c"])  # no temporary left behind


def current_umask():
    m = os.umask(0)
    os.umask(m)
    return m


class SameMessagesAsJacoFw(unittest.TestCase):
    """Every bad configuration: exit 2 from both, stderr identical but for the program name."""

    CASES = {
        "unknown key": "[control]\ncontroler = hold\n",
        "unknown section": "[contrl]\ncontroller = hold\n",
        "out-of-range value": "[joint2]\ntau_max_Nm = 99\n",
        "trailing junk": "[run]\nperiod_ms = 2ms\n",
        "bad section header": "[control\ncontroller = hold\n",
        "key twice": "[run]\nduration_s = 1\nduration_s = 2\n",
        "bad controller name": "[control]\ncontroller = no_such_law\n",
        "bad trajectory name": "[control]\ntrajectory = zigzag\n",
        "bad enum name": "[link]\nframing = fancy\n",
        "bad device name": "[link]\ndevice = sim:\n",
        "design refused": "[control]\ncontroller = jt_pid\n[design]\nbandwidth_rad_s = 20\n",
        "joint limits": "[joint3]\nq_min_deg = 10\nq_max_deg = 5\n",
        "runtime rejection": "[control]\ncontroller = hold\ntrajectory = sinusoid\n",
        "runtime rejection, watchdog": "[link]\nstartup_timeout_ms = 600\n",
    }

    def compare(self, name, args, d):
        out = os.path.join(d, "c.c")
        rc_fw, _, err_fw = run([A.fw] + args)
        rc_gen, _, err_gen = gen("--output", out, *args)
        self.assertEqual(rc_fw, 2, "%s: jaco-fw: %s" % (name, err_fw))
        self.assertEqual(rc_gen, 2, "%s: %s" % (name, err_gen))
        self.assertTrue(err_gen.startswith(GEN_PREFIX), err_gen)
        self.assertTrue(err_fw.startswith(FW_PREFIX), err_fw)
        self.assertEqual(FW_PREFIX + err_gen[len(GEN_PREFIX):], err_fw, name)
        self.assertFalse(os.path.exists(out), name)
        return err_fw

    def test_bad_ini_files(self):
        with tempfile.TemporaryDirectory() as d:
            seen = set()
            for name, text in self.CASES.items():
                ini = write(os.path.join(d, "bad.ini"), text)
                msg = self.compare(name, ["--config", ini, "--clock", "lockstep"], d)
                seen.add(msg)
                os.remove(ini)
            self.assertEqual(len(seen), len(self.CASES))  # each case its own message
            self.assertEqual(sorted(os.listdir(d)), [])

    def test_messages_name_the_file_line_and_key(self):
        with tempfile.TemporaryDirectory() as d:
            ini = write(os.path.join(d, "bad.ini"), "[run]\nduration_s = 5\n[joint2]\ntau_max_Nm = 99\n")
            msg = self.compare("range", ["--config", ini], d)
            self.assertIn("bad.ini:4", msg)
            self.assertIn("tau_max_Nm", msg)
            ini = write(os.path.join(d, "bad.ini"), "[control]\ncontroller = hold\ntrajectory = sinusoid\n")
            msg = self.compare("runtime", ["--config", ini], d)
            self.assertIn("configuration rejected by the runtime: trajectory (controller hold needs", msg)

    def test_bad_options_over_a_good_file(self):
        with tempfile.TemporaryDirectory() as d:
            ini = os.path.join(A.source, "config", "jaco-fw-hostsim.ini")
            for args in (["--joint1-kp", "-1"], ["--baud", "12x"], ["--controller", "nope"],
                         ["--clock", "sometimes"], ["--run-period-ms", "nan"], ["--missing-file-key", "1"]):
                self.compare(" ".join(args), ["--config", ini] + args, d)
            self.compare("missing file", ["--config", os.path.join(d, "none.ini")], d)


class BuildStep(unittest.TestCase):
    """jaco_mcu_config() in a scratch project: what a cross tree runs at build time."""

    def assertHas(self, needle, text):
        self.assertTrue(needle in text, "%s not in the generated file" % needle)

    def test_changed_ini_regenerates_and_bad_ini_fails_the_build(self):
        with tempfile.TemporaryDirectory() as d:
            src = os.path.join(d, "src")
            bld = os.path.join(d, "build")
            os.mkdir(src)
            ini = write(os.path.join(src, "mcu.ini"), "[run]\nduration_s = 5\n")
            write(os.path.join(src, "CMakeLists.txt"), textwrap.dedent("""\
                cmake_minimum_required(VERSION 3.20)
                project(scratch NONE)
                list(APPEND CMAKE_MODULE_PATH %s/cmake)
                include(JacoMcuConfig)
                jaco_mcu_config(scratch OUT_VAR out ARGS --config mcu.ini --clock lockstep DEPENDS mcu.ini)
                add_custom_target(config ALL DEPENDS ${out})
                """ % A.source))
            rc, out, err = run([A.cmake, "-S", src, "-B", bld, "-G", A.generator,
                                "-DJACO_FW_CONFIG_GEN=" + A.gen])
            self.assertEqual(rc, 0, out + err)
            c_file = os.path.join(bld, "fw_config_scratch.c")
            build = [A.cmake, "--build", bld]
            rc, out, err = run(build)
            self.assertEqual(rc, 0, out + err)
            self.assertHas(".duration_s = 0x1.4p+2,", read(c_file))

            write(ini, "[run]\nduration_s = 6\n")
            rc, out, err = run(build)
            self.assertEqual(rc, 0, out + err)
            self.assertHas(".duration_s = 0x1.8p+2,", read(c_file))

            write(ini, "[run]\nduration_s = 6\n[joint2]\ntau_max_Nm = 99\n")
            rc, out, err = run(build)
            self.assertNotEqual(rc, 0, out + err)
            # jaco-fw's message for the same file (the step runs in the source directory).
            _, _, fw_err = run([A.fw, "--config", "mcu.ini", "--clock", "lockstep"], cwd=src)
            first = fw_err.splitlines()[0]
            self.assertTrue(first.startswith(FW_PREFIX) and "mcu.ini:4" in first, fw_err)
            self.assertIn(GEN_PREFIX + first[len(FW_PREFIX):], out + err)
            # Still failing on the next build: nothing stale passes for generated.
            rc, out, err = run(build)
            self.assertNotEqual(rc, 0, out + err)

            write(ini, "[run]\nduration_s = 7\n")
            rc, out, err = run(build)
            self.assertEqual(rc, 0, out + err)
            self.assertHas(".duration_s = 0x1.cp+2,", read(c_file))


def main():
    global A
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    for opt in ("--gen", "--fw", "--source", "--cmake", "--generator"):
        p.add_argument(opt, required=True)
    A, rest = p.parse_known_args()
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)


if __name__ == "__main__":
    main()
