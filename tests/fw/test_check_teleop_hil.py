#!/usr/bin/env python3
"""check_teleop_hil's checks on runs made up here, without jaco-fw: a run that follows the
session passes every check, and each fault a real run could have (the arm holding still, a
tracking error, a reference over its bound, a flange too fast, a mode mask not applied, the
modes out of order, fingers that do not move, a stop that does not end SAFE, a path that does
not come back) fails the check that names it, and only checks it touches. The command line's
bad-input paths exit 2 and write nothing. The session generator's too.

usage: test_check_teleop_hil.py   (the venv's python: numpy, matplotlib)
"""
import argparse
import copy
import math
import os
import subprocess
import sys
import tempfile
import unittest

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "..", "tools"))
import check_teleop_hil as chk  # noqa: E402
import fake_spacenavd  # noqa: E402

GEN = os.path.join(HERE, "teleop_square_session.py")
CHECK = os.path.join(HERE, "check_teleop_hil.py")
DT = 0.002


def limits():
    ap = argparse.ArgumentParser()
    chk.add_limits(ap)
    a = ap.parse_args([])
    a.summary = "fw.out"
    return a


def simulate(events, a, a_max=1.0, alpha_max=5.0, finger0=(10.0, 10.0, 10.0), lag_s=0.01):
    """An ideal run of the session: the reference integrated at 500 Hz with the acceleration
    limits, the flange a lag_s late copy of it, the fingers a first-order lag of theirs."""
    mp = chk.Mapping(a)
    T = events[-1][0] + 0.5
    n = int(T / DT)
    p0 = np.array([0.21, -0.26, 0.51])
    R0 = chk.exp_so3(np.array([0.3, -2.0, 0.4]))
    run = chk.Run()
    run.t = np.arange(n) * DT
    run.cycle = np.arange(n) + 100
    x, R = p0.copy(), R0.copy()
    v, w = np.zeros(3), np.zeros(3)
    f = np.array(finger0, dtype=float)
    mode, before = chk.FREE, chk.FREE
    axes = (0,) * 6
    k = 0
    xs, Rs, vs, ws, ms, fs = [], [], [], [], [], []
    for i in range(n):
        t = run.t[i]
        while k < len(events) and events[k][0] <= t:
            _, kind, val = events[k]
            if kind == "motion":
                axes = val
            elif kind == "press":
                mode, before = mp.fsm(mode, before, val)
            k += 1
        tw, fv = mp.twist(axes, mode)
        for vec, cmd, lim in ((v, tw[:3], a_max), (w, tw[3:], alpha_max)):
            d = cmd - vec
            nd = np.linalg.norm(d)
            if nd > lim * DT:
                d *= lim * DT / nd
            vec += d
        x = x + v * DT
        R = chk.exp_so3(w * DT) @ R
        f = np.clip(f + fv * DT, a.finger_min, a.finger_max)
        xs.append(x.copy()), Rs.append(R.copy()), vs.append(v.copy()), ws.append(w.copy())
        ms.append(mode), fs.append(f.copy())
    run.have_ref = True
    run.ref_ok = np.ones(n, bool)
    run.x_ref, run.R_ref = np.array(xs), np.array(Rs)
    run.v_ref, run.w_ref = np.array(vs), np.array(ws)
    run.mode = np.array(ms)
    lag = int(lag_s / DT)
    idx = np.clip(np.arange(n) - lag, 0, n - 1)
    run.p_meas, run.R_meas = run.x_ref[idx].copy(), run.R_ref[idx].copy()
    run.t_truth = run.t.copy()
    run.p_truth, run.R_truth = run.p_meas.copy(), run.R_meas.copy()
    run.p_truth_at, run.R_truth_at = run.p_truth, run.R_truth
    fcmd = np.array(fs)
    ft = np.zeros_like(fcmd)
    ft[0] = fcmd[0]
    for i in range(1, n):
        ft[i] = ft[i - 1] + (fcmd[i] - ft[i - 1]) * DT / 0.05
    run.finger_truth, run.finger_fw, run.finger_cmd = ft, ft.copy(), fcmd
    run.last_state, run.fault = chk.STATE_SAFE, 0
    run.summary_state, run.summary_fault = "SAFE", "NONE"
    run.align_offset_ms = 0.0
    return run


class Checks(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="teleop-check-")
        cls.session = os.path.join(cls.dir, "session.txt")
        subprocess.run([sys.executable, GEN, "-o", cls.session], check=True, stdout=subprocess.PIPE)
        cls.events = fake_spacenavd.parse_session(cls.session)
        cls.a = limits()
        cls.good = simulate(cls.events, cls.a)

    def failed(self, run):
        c, metrics, _, _ = chk.evaluate(run, self.events, self.a)
        return {r[0]: r[2] for r in c.failed()}, metrics

    def assertFailsOnly(self, run, names):
        f, _ = self.failed(run)
        self.assertEqual(set(names), set(f), "expected exactly %s to fail, failed: %s" % (names, f))
        return f

    def test_a_run_that_follows_the_session_passes(self):
        f, m = self.failed(self.good)
        self.assertEqual(f, {})
        self.assertAlmostEqual(m["max_v_ref_m_s"], 0.2, places=6)
        self.assertEqual(m["modes"], ["FREE", "TRANSLATION", "ROTATION", "FINGERS", "ROTATION", "FREE"])
        self.assertGreater(m["max_pos_err_mm"], 0.5, "the lag must show as a (small) tracking error")
        self.assertLess(m["max_pos_err_mm"], 3.0)

    def test_the_png_is_written(self):
        c, _, wps, start = chk.evaluate(self.good, self.events, self.a)
        png = os.path.join(self.dir, "teleop_hil.png")
        chk.plot(self.good, wps, start, c, self.a, png)
        with open(png, "rb") as fh:
            self.assertEqual(fh.read(8), b"\x89PNG\r\n\x1a\n")

    def test_an_arm_that_holds_fails_the_path(self):
        r = copy.deepcopy(self.good)
        for arr in (r.x_ref, r.p_meas, r.p_truth):
            arr[:] = arr[0]
        for arr in (r.R_ref, r.R_meas, r.R_truth):
            arr[:] = arr[0]
        r.v_ref[:] = 0
        r.w_ref[:] = 0
        r.mode[:] = chk.FREE
        f = self.assertFailsOnly(r, ["square", "rotation", "modes", "v_ref reached the bound"])
        self.assertIn("corner 1", f["square"])
        self.assertNotIn("tracking (FK of measured q)", f)

    def test_a_tracking_error_fails(self):
        r = copy.deepcopy(self.good)
        r.p_meas[2000:2100, 1] += 0.012
        f = self.assertFailsOnly(r, ["tracking (FK of measured q)"])
        self.assertNotIn("tracking (hostsim's truth)", f)
        r = copy.deepcopy(self.good)
        r.R_truth_at = r.R_truth_at.copy()
        r.R_truth_at[3000] = chk.exp_so3(np.array([0, 0, math.radians(3.5)])) @ r.R_truth_at[3000]
        self.assertFailsOnly(r, ["tracking (hostsim's truth)"])

    def test_a_reference_over_its_bound_fails(self):
        r = copy.deepcopy(self.good)
        i = int(np.argmax(np.linalg.norm(r.v_ref, axis=1)))
        r.v_ref[i] *= 1.0 + 1e-6
        f = self.assertFailsOnly(r, ["v_ref bound"])
        self.assertNotIn("w_ref bound", f)
        r = copy.deepcopy(self.good)
        r.w_ref[4000] = [0, 0, 1.001]
        self.assertFailsOnly(r, ["w_ref bound"])

    def test_a_flange_too_fast_fails(self):
        r = copy.deepcopy(self.good)
        r.p_truth = r.p_truth.copy()
        r.p_truth[1500:] += [0.006, 0, 0]   # 6 mm in one cycle
        self.assertFailsOnly(r, ["flange speed"])

    def test_a_mode_mask_not_applied_fails(self):
        r = copy.deepcopy(self.good)
        tr = np.nonzero(r.mode == chk.TRANSLATION)[0]
        for k, i in enumerate(tr):
            r.R_ref[i] = chk.exp_so3(np.array([0, 0, 4e-6 * k])) @ r.R_ref[i]
        self.assertFailsOnly(r, ["mode masks"])
        r = copy.deepcopy(self.good)
        fi = np.nonzero(r.mode == chk.FINGERS)[0]
        r.x_ref[fi, 1] += np.linspace(0, 0.001, len(fi))
        self.assertFailsOnly(r, ["mode masks"])

    def test_the_dead_band_not_applied_fails(self):
        r = copy.deepcopy(self.good)
        tr = np.nonzero(r.mode == chk.TRANSLATION)[0]
        r.x_ref[tr[0]:, 2] += 0.001
        self.assertFailsOnly(r, ["dead band"])

    def test_modes_out_of_order_fail(self):
        r = copy.deepcopy(self.good)
        r.mode[r.mode == chk.ROTATION] = chk.FREE
        self.assertFailsOnly(r, ["modes"])

    def test_fingers_that_do_not_move_fail(self):
        r = copy.deepcopy(self.good)
        r.finger_truth[:] = r.finger_truth[0]
        f = self.assertFailsOnly(r, ["fingers"])
        self.assertIn("never within", f["fingers"])
        r = copy.deepcopy(self.good)
        r.finger_truth = None
        self.assertFailsOnly(r, ["fingers"])

    def test_a_run_that_does_not_end_safe_fails(self):
        r = copy.deepcopy(self.good)
        r.last_state, r.fault = 7, 12
        self.assertFailsOnly(r, ["final state"])
        r = copy.deepcopy(self.good)
        r.summary_state, r.summary_fault = "FAULT", "TRACKING"
        self.assertFailsOnly(r, ["summary"])

    def test_a_path_that_does_not_come_back_fails(self):
        r = copy.deepcopy(self.good)
        n = len(r.t)
        r.p_truth = r.p_truth.copy()
        ramp = np.clip((np.arange(n) - (n - 1500)) / 1000.0, 0, 1)[:, None]
        r.p_truth = r.p_truth + ramp * [0, 0.015, 0]
        self.assertFailsOnly(r, ["back at the start"])

    def test_no_reference_fails(self):
        r = copy.deepcopy(self.good)
        r.have_ref = False
        self.assertFailsOnly(r, ["tracking", "modes"])


class CommandLine(unittest.TestCase):
    def run_check(self, *args):
        p = subprocess.run([sys.executable, CHECK] + list(args), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                           text=True, timeout=60)
        return p.returncode, p.stdout, p.stderr

    def test_help(self):
        rc, out, _ = self.run_check("--help")
        self.assertEqual(rc, 0)
        self.assertIn("Exit: 0 every check passed", out)

    def test_bad_input_exits_2_and_writes_nothing(self):
        d = tempfile.mkdtemp(prefix="teleop-check-cli-")
        log = os.path.join(d, "x.lcmlog")
        open(log, "wb").close()
        ses = os.path.join(d, "s.txt")
        with open(ses, "w") as f:
            f.write("0 motion 0 0 0 0 0 0\n1 press 1\n")
        bad_ses = os.path.join(d, "bad.txt")
        with open(bad_ses, "w") as f:
            f.write("# jaco-teleop-session 1\n0 motion 0 0 0\n")
        metrics = os.path.join(d, "m.json")
        base = ["--fw-log", log, "--truth-log", log, "--session", ses, "--metrics", metrics, "--out-dir", d]
        cases = [
            ([], "required"),
            (base + ["--tol-mm", "0"], "--tol-mm"),
            (base + ["--tol-deg", "nan"], "--tol-deg"),
            (base + ["--dead-band", "1"], "--dead-band"),
            (["--fw-log", os.path.join(d, "missing"), "--truth-log", log, "--session", ses], "no such file"),
            (base + ["--out-dir", os.path.join(d, "nodir")], "not a directory"),
            (base[:-4] + ["--metrics", os.path.join(d, "nodir", "m.json")], "directory does not exist"),
            (["--fw-log", log, "--truth-log", log, "--session", bad_ses], bad_ses + ":2: motion needs 6 axes"),
            (base + ["--lcmtypes", d, "--jaco-model", "/nonexistent"], ""),
        ]
        for args, says in cases:
            rc, out, err = self.run_check(*args)
            self.assertEqual(rc, 2, (args, err))
            self.assertIn(says, err, args)
            self.assertFalse(os.path.exists(metrics), args)
            self.assertFalse(os.path.exists(os.path.join(d, "teleop_hil.png")), args)


class Generator(unittest.TestCase):
    def gen(self, *args):
        p = subprocess.run([sys.executable, GEN] + list(args), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                           text=True, timeout=60)
        return p.returncode, p.stdout, p.stderr

    def test_the_session(self):
        d = tempfile.mkdtemp(prefix="teleop-gen-")
        out = os.path.join(d, "s.txt")
        rc, length, _ = self.gen("-o", out)
        self.assertEqual(rc, 0)
        ev = fake_spacenavd.parse_session(out)
        self.assertAlmostEqual(float(length), ev[-1][0], places=3)
        self.assertTrue(20.0 <= ev[-1][0] <= 35.0, ev[-1][0])
        presses = [v for _, k, v in ev if k == "press"]
        self.assertEqual(presses, [1, 1, 0, 0, 1])
        self.assertEqual(len([v for _, k, v in ev if k == "release"]), len(presses))
        self.assertIn(350, [abs(v[2]) for _, k, v in ev if k == "motion"], "the y sides at full deflection")
        rc, _, _ = self.gen("-o", out, "--full-axis", "x")
        self.assertEqual(rc, 0)
        self.assertIn(350, [abs(v[0]) for _, k, v in fake_spacenavd.parse_session(out) if k == "motion"])
        rc, _, _ = self.gen("-o", out)
        self.assertGreaterEqual(ev[1][0], 1.5, "the lead-in")
        a = limits()
        modes, wps = chk.expected(ev, chk.Mapping(a), (0, 0, 0))
        corners = [w["p"] for w in wps if w["mode"] == chk.TRANSLATION]
        self.assertEqual(len(corners), 4)
        for c, want in zip(corners, ([0.16, 0, 0], [0.16, -0.16, 0], [0, -0.16, 0], [0, 0, 0])):
            np.testing.assert_allclose(c, want, atol=2e-4)
        rots = [np.linalg.norm(chk.rotvec(w["R"])) for w in wps if w["mode"] == chk.ROTATION]
        self.assertAlmostEqual(rots[0], 0.5, places=3)
        self.assertLess(rots[-1], 1e-3)
        fingers = [w["finger"] for w in wps if w["mode"] == chk.FINGERS]
        np.testing.assert_allclose(fingers[0], [72, 72, 72], atol=0.5)
        np.testing.assert_allclose(fingers[-1], [0, 0, 0], atol=0.5)

    def test_bad_input_exits_2_and_writes_nothing(self):
        d = tempfile.mkdtemp(prefix="teleop-gen-")
        out = os.path.join(d, "s.txt")
        for args, says in [([], "required"), (["-o", out, "--side-m", "0"], "--side-m"),
                           (["-o", out, "--side-m", "x"], "not a number"),
                           (["-o", out, "--pause-s", "0.1"], "--pause-s"),
                           (["-o", out, "--angle-rad", "inf"], "--angle-rad"),
                           (["-o", out, "--bogus"], "unrecognized"),
                           (["-o", out, "--full-axis", "z"], "--full-axis"),
                           (["-o", d], "is a directory"),
                           (["-o", os.path.join(d, "nodir", "s.txt")], "directory does not exist")]:
            rc, _, err = self.gen(*args)
            self.assertEqual(rc, 2, (args, err))
            self.assertIn(says, err, args)
            self.assertFalse(os.path.exists(out), args)
        rc, out_text, _ = self.gen("--help")
        self.assertEqual(rc, 0)
        self.assertIn("Exit: 0 written", out_text)


if __name__ == "__main__":
    unittest.main(verbosity=2)
