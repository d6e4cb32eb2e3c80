#!/usr/bin/env python3
"""jaco-fault-seed and jaco-fault-campaign: bad input, the checks on made-up records and truth,
the merge table and exit codes, and one real seed against this tree's binaries.

usage: test_campaign_cli.py --bin BUILD/bin
"""
import argparse
import importlib.util
import json
import math
import os
import struct
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
TOOLS = os.path.join(HERE, "..", "..", "tools", "campaign")
SEED = os.path.join(TOOLS, "jaco-fault-seed.py")
CAMPAIGN = os.path.join(TOOLS, "jaco-fault-campaign.py")
BIN = None


def load(path, name):
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


seed_mod = load(SEED, "jaco_fault_seed")


def run(tool, *args):
    p = subprocess.run([sys.executable, tool] + list(args), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                       universal_newlines=True, timeout=120)
    return p.returncode, p.stdout + p.stderr


def truth_event(t_s, robot_deg, qd_dh_rads, mode, faults=(0,) * 6):
    doubles = [0.0] * 6 + list(qd_dh_rads) + [0.0] * 18 + list(robot_deg)
    body = b"\0" * 8 + seed_mod.TRUTH_FMT.pack(int(round(t_s * 1e6)), 0, *doubles, *mode, *([0] * 6), *faults,
                                                *([0.0] * 15), *([0] * 5))
    chan = b"JACO_SIM_TRUTH"
    return struct.pack(">IqqII", seed_mod.LCM_SYNC, 0, 0, len(chan), len(body)) + chan + body


def result(seed, kind, outcome, violations=()):
    return {"seed": seed, "picks": {"fault": {"kind": kind}}, "outcome": outcome, "fault_spec": kind + ":joint=1",
            "replay": "jaco-fault-seed --seed %d --out X" % seed, "violations": list(violations),
            "checks": {v: {"ok": False, "n": 1, "first": ["made up"]} for v in violations}}


class SeedArguments(unittest.TestCase):
    def test_bad_arguments_exit_2_and_touch_nothing(self):
        with tempfile.TemporaryDirectory() as d:
            f = os.path.join(d, "file")
            open(f, "w").close()
            os.mkdir(os.path.join(d, "o"))
            os.mkdir(os.path.join(d, "o", "seed-3.json"))
            cases = [[], ["--seed", "1"], ["--out", d], ["--seed", "-1", "--out", d], ["--seed", "x", "--out", d],
                     ["--seed", "1", "--out", d, "--brake-decel", "0"],
                     ["--seed", "1", "--out", d, "--brake-decel", "nan"],
                     ["--seed", "1", "--out", d, "--reply-timeout-ms", "0"],
                     ["--seed", "1", "--out", d, "--timeout", "-1"],
                     ["--seed", "1", "--out", f, "--bin", BIN],
                     ["--seed", "1", "--out", "/proc/no/such/dir", "--bin", BIN],
                     ["--seed", "1", "--out", os.path.join(d, "new"), "--bin", os.path.join(d, "nobin")],
                     ["--seed", "3", "--out", os.path.join(d, "o"), "--bin", BIN],
                     ["--seed", "1", "--out", d, "--bogus"],
                     ["--seed", "1", "--out", d, "--arm", "wooden"],
                     ["--seed", "1", "--out", d, "--fw-config", os.path.join(d, "none.ini")]]
            for c in cases:
                rc, text = run(SEED, *c)
                self.assertEqual(rc, 2, "%s: %s" % (c, text))
            self.assertFalse(os.path.exists(os.path.join(d, "new")), "a bad --bin creates nothing")
            self.assertEqual(sorted(os.listdir(d)), ["file", "o"])

    def test_help_names_the_exit_codes(self):
        rc, text = run(SEED, "--help")
        self.assertEqual(rc, 0)
        self.assertIn("Exit: 0 no violation, 1 violation, 2 bad arguments", text)


class SeedPicks(unittest.TestCase):
    def test_a_seed_is_its_run(self):
        self.assertEqual(seed_mod.pick(17), seed_mod.pick(17))
        self.assertNotEqual(seed_mod.pick(17), seed_mod.pick(18))

    def test_picks_reach_every_kind_and_the_cases_that_matter(self):
        picks = [seed_mod.pick(s) for s in range(1, 401)]
        kinds = {p["fault"]["kind"] for p in picks}
        self.assertEqual(kinds, set(seed_mod.ALL_KINDS))
        f = [p["fault"] for p in picks]
        self.assertTrue(any(x["kind"] == "jump" and abs(x["deg"]) >= 3 and x["phase"] == "startup" for x in f))
        self.assertTrue(any(x["kind"] == "jump" and abs(x["deg"]) == 90 for x in f))
        self.assertTrue(any(x["kind"] == "creep" and abs(x["deg_per_cycle"]) == 1.2 for x in f))
        self.assertTrue(any(x["kind"] == "dup" and x["differ"] for x in f))
        self.assertTrue(any(x["kind"] == "stale" and x["n"] is None for x in f))
        self.assertTrue(any(x["kind"] == "wrongsrc" for x in f))
        self.assertTrue(any(x.get("phase") == "stop" for x in f))
        for p in picks:
            if p["controller"] == "hold":
                self.assertEqual(p["trajectory"], "hold")
            spec = seed_mod.fault_spec(p["fault"])
            if spec:
                self.assertTrue(spec.startswith(p["fault"]["kind"] + ":"), spec)
                self.assertIn("t=", spec)


class Checks(unittest.TestCase):
    def rec(self, t, mode, cmd, dst, **fields):
        return (t, mode, {"cmd": cmd, "dst": dst, "fields": fields})

    def test_limits_flag_torque_rate_nonfinite_and_0x208(self):
        tau_max, rate = [30.5] * 3 + [6.8] * 3, [0.5] * 6
        ok = [self.rec(0.002 * k, "torque", 0x200, 0x10, torque_Nm=0.4 * k, position_deg=1.0) for k in range(5)]
        self.assertEqual(seed_mod.check_limits(ok, tau_max, rate), [])
        step = ok + [self.rec(0.02, "torque", 0x200, 0x10, torque_Nm=2.6, position_deg=1.0)]
        self.assertEqual(len(seed_mod.check_limits(step, tau_max, rate)), 1)
        high = [self.rec(0.002 * k, "torque", 0x14, 0x13, torque_Nm=6.0 + 0.5 * k) for k in range(3)]
        self.assertTrue(any("above 6.800" in b for b in seed_mod.check_limits(high, tau_max, [9.0] * 6)))
        nan = [self.rec(0.0, "torque", 0x14, 0x11, torque_Nm=None)]
        self.assertEqual(len(seed_mod.check_limits(nan, tau_max, rate)), 1)
        cfg = [self.rec(0.0, "position", 0x208, 0x14, max_torque_Nm=7.0)]
        self.assertEqual(len(seed_mod.check_limits(cfg, tau_max, rate)), 1)

    def test_setpoint_far_from_the_truth_in_position_mode(self):
        truth = [(0.0, [10.0] * 6, [0.0] * 6, [0] * 6, [0] * 6), (0.01, [11.0] * 6, [0.0] * 6, [0] * 6, [0] * 6)]
        near = [self.rec(0.012, "position", 0x14, 0x12, torque_Nm=0.0, position_deg=12.5)]
        self.assertEqual(seed_mod.check_setpoints(near, truth), [])
        far = [self.rec(0.012, "position", 0x14, 0x12, torque_Nm=0.0, position_deg=13.5)]
        self.assertEqual(len(seed_mod.check_setpoints(far, truth)), 1)
        torque_mode = [self.rec(0.012, "torque", 0x14, 0x12, torque_Nm=0.0, position_deg=90.0)]
        self.assertEqual(seed_mod.check_setpoints(torque_mode, truth), [], "ignored in torque mode")
        self.assertEqual(seed_mod.check_setpoints(far, truth, (2, 0.01)), [], "a silent joint hears nothing")
        self.assertEqual(len(seed_mod.check_setpoints(far, truth, (2, 0.02))), 1, "before it went silent")

    def test_stop_bound_from_the_speed_at_the_start(self):
        # qd0 = 30 deg/s (DH rad/s in the truth: read back as |deg/s|), a_brake 75: 6 + 2 deg.
        def truth(moved):
            return [(0.002 * k, [moved * min(1.0, k / 50.0)] + [0.0] * 5, [30.0 if k == 0 else 0.0] + [0.0] * 5,
                     [1] * 6, [0] * 6) for k in range(100)]
        self.assertEqual(seed_mod.check_stop(truth(7.9), 0.0, 75.0, set())[0], [])
        self.assertEqual(len(seed_mod.check_stop(truth(8.1), 0.0, 75.0, set())[0]), 1)
        self.assertEqual(seed_mod.check_stop(truth(8.1), 0.0, 75.0, {0})[0], [], "a silent joint is excused")
        self.assertEqual(seed_mod.check_stop(truth(50), None, 75.0, set())[0], [], "no stop, nothing to check")

    def test_named_fault_table(self):
        f = {"kind": "jump", "t": 0.5, "joint": 2, "deg": 90.0}
        self.assertEqual(seed_mod.expectation(f, 2.0, [])[0], "must")
        self.assertEqual(seed_mod.expectation(dict(f, deg=0.5), 2.0, [])[0], "may")
        self.assertEqual(seed_mod.expectation(f, 0.51, [])[0], "may", "not active long enough")
        self.assertEqual(len(seed_mod.check_named(f, "must", "NONE", None)), 1)
        self.assertEqual(seed_mod.check_named(f, "must", "COMM_LOSS", 2), [])
        w = {"kind": "wrongsrc", "t": 0.5, "joint": 2, "as": 5}
        self.assertEqual(len(seed_mod.check_named(w, "must", "COMM_LOSS", 5)), 1, "the innocent joint")
        self.assertEqual(seed_mod.check_named(w, "must", "COMM_LOSS", 2), [])
        s = {"kind": "silent", "t": 0.5, "joint": 3}
        self.assertEqual(len(seed_mod.check_named(s, "must", "COMM_LOSS", 4)), 1)
        c = {"kind": "creep", "t": 0.5, "joint": 1, "deg_per_cycle": 0.02}
        self.assertEqual(seed_mod.expectation(c, 0.6, [])[0], "may", "50 cycles x 0.02 deg: 1 deg")
        self.assertEqual(seed_mod.expectation(c, 0.8, [])[0], "must")


class TruthLog(unittest.TestCase):
    def test_decodes_what_it_packs_and_refuses_garbage(self):
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "t.lcmlog")
            with open(path, "wb") as fh:
                fh.write(truth_event(0.002, [1, 2, 3, 4, 5, 6], [math.pi / 180] * 6, [1, 0, 1, 0, 1, 0], (0, 256, 0, 0, 0, 0)))
                fh.write(truth_event(0.004, [7] * 6, [0] * 6, [0] * 6))
            t = seed_mod.read_truth(path)
            self.assertEqual(len(t), 2)
            self.assertAlmostEqual(t[0][0], 0.002)
            self.assertEqual(t[0][1], [1, 2, 3, 4, 5, 6])
            self.assertAlmostEqual(t[0][2][3], 1.0)
            self.assertEqual(t[0][3], [1, 0, 1, 0, 1, 0])
            self.assertEqual(t[0][4][1], 256)
            with open(path, "ab") as fh:
                fh.write(b"garbage-not-lcm-at-all-123456789")
            with self.assertRaises(ValueError):
                seed_mod.read_truth(path)


class CampaignArguments(unittest.TestCase):
    def test_bad_arguments_exit_2(self):
        with tempfile.TemporaryDirectory() as d:
            f = os.path.join(d, "file")
            open(f, "w").close()
            for c in [[], ["--seeds", "1-3"], ["--out", d], ["--seeds", "5-1", "--out", d],
                      ["--seeds", "a", "--out", d], ["--seeds", "1,,2", "--out", d], ["--seeds", "1", "--out", d, "-j", "0"],
                      ["--seeds", "1", "--out", f], ["--merge", os.path.join(d, "none")],
                      ["--merge", d, "--seeds", "1"], ["--seeds", "1", "--out", d, "--bin", os.path.join(d, "nobin")],
                      ["--seeds", "1", "--out", d, "--seed-tool", os.path.join(d, "notool")]]:
                rc, text = run(CAMPAIGN, *c)
                self.assertEqual(rc, 2, "%s: %s" % (c, text))
            self.assertEqual(os.listdir(d), ["file"], "nothing written")

    def test_merge_table_and_exit_codes(self):
        with tempfile.TemporaryDirectory() as d:
            rc, text = run(CAMPAIGN, "--merge", d)
            self.assertEqual(rc, 3, "no result files")
            for r in [result(1, "jump", "fault"), result(2, "jump", "ridden"), result(3, "dup", "ridden"),
                      result(4, "none", "false_alarm")]:
                with open(os.path.join(d, "seed-%d.json" % r["seed"]), "w") as fh:
                    json.dump(r, fh)
            rc, text = run(CAMPAIGN, "--merge", d)
            self.assertEqual(rc, 0, text)
            self.assertRegex(text, r"jump\s+2\s+1\s+1\s+0\s+0\s+0")
            self.assertRegex(text, r"total\s+4\s+2\s+1\s+1\s+0\s+0")
            with open(os.path.join(d, "seed-9.json"), "w") as fh:
                json.dump(result(9, "stale", "error"), fh)
            self.assertEqual(run(CAMPAIGN, "--merge", d)[0], 3)
            with open(os.path.join(d, "seed-7.json"), "w") as fh:
                json.dump(result(7, "creep", "violation", ["stop", "named"]), fh)
            rc, text = run(CAMPAIGN, "--merge", d)
            self.assertEqual(rc, 1)
            self.assertIn("replay: jaco-fault-seed --seed 7", text)
            self.assertIn("violations by check: limits 0, setpoint 0, mode 0, stop 1, named 1", text)
            with open(os.path.join(d, "seed-8.json"), "w") as fh:
                fh.write("{not json")
            rc, text = run(CAMPAIGN, "--merge", d)
            self.assertEqual(rc, 1)
            self.assertIn("unreadable", text)


class RealSeed(unittest.TestCase):
    def test_one_seed_end_to_end(self):
        # The first seed without an injected fault and a short ct_joint_pd run.
        s = next(s for s in range(1, 1000) if seed_mod.pick(s)["fault"]["kind"] == "none"
                 and seed_mod.pick(s)["controller"] == "ct_joint_pd" and seed_mod.pick(s)["duration_s"] <= 1.2)
        with tempfile.TemporaryDirectory() as d:
            rc, text = run(SEED, "--seed", str(s), "--out", d, "--bin", BIN, "--keep")
            with open(os.path.join(d, "seed-%d.json" % s)) as fh:
                r = json.load(fh)
            self.assertIn(rc, (0, 1), text)
            self.assertEqual(rc == 1, bool(r["violations"]), text)
            self.assertEqual(r["outcome"] == "violation", bool(r["violations"]))
            self.assertGreater(len(seed_mod.read_truth(os.path.join(d, "seed-%d" % s, "truth.lcmlog"))), 500)
            self.assertIn(r["fw"]["final_state"], ("SAFE", "FAULT"))
            self.assertIsNotNone(r["stop"]["t_s"], "the duration's stop is seen")
            self.assertEqual(set(r["checks"]), {"limits", "setpoint", "mode", "stop", "named"})
            print("seed %d: %s" % (s, text.strip()))


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    a, rest = ap.parse_known_args()
    BIN = os.path.abspath(a.bin)
    unittest.main(argv=[sys.argv[0]] + rest, verbosity=2)
