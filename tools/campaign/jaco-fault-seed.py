#!/usr/bin/env python3
"""jaco-fault-seed: one seeded fault run of jaco-fw against jaco-hostsim, checked from hostsim's side.

usage: jaco-fault-seed --seed N --out DIR [--bin DIR] [--brake-decel DEG_S2]
                       [--arm full|modelled] [--fw-config FILE|none]
                       [--reply-timeout-ms MS] [--timeout S] [--keep] [--dry-run]

The seed alone picks the run (docs/campaign.md): controller, trajectory, duration, framing, one
hostsim fault (kind, joint, time, parameters). jaco-hostsim runs in lockstep on a pty with its
command record and ground truth (its full arm by default); jaco-fw runs against it with
config/jaco-fw-hostsim.ini (friction feed-forward, the shipped limits), as in the main job. The verdict
comes from hostsim's record and truth, not from what jaco-fw says about itself:

  limits     every 0x14/0x200 torque within [jointN] tau_max_Nm, every step within
             tau_rate_Nm_s x period, nothing non-finite, 0x208 within tau_max_Nm
  setpoint   a joint in position mode is never sent a 0x10/0x14/0x200 position more than
             2 deg away from where it really is
  mode       every actuator back in position mode at the end (a silent joint excused)
  stop       from the stop's start (jaco-fw's transition to STOPPING or FAULT) to the end, no
             joint moves more than qd0^2 / (2 a_brake) + 2 deg from where it was (qd0: its true
             speed then); a_brake = [limits] stop_brake_decel_deg_s2 of jaco-fw --print-config,
             else --brake-decel
  named      a fault that matters (the table in docs/campaign.md) ends in a named jaco-fw fault,
             on the right joint where the table says so

Writes DIR/seed-N.json (the picks, the command lines, each check, the outcome) and keeps the
run's files in DIR/seed-N/ when a check fails (or with --keep). Prints one line, and the replay
command line on a violation.

Exit status: 0 no violation, 1 a violation (replay line printed), 2 bad arguments or an
unusable output path or binary (nothing run), 3 the run itself failed (hostsim did not come up,
a timeout, no ground truth).
"""
import argparse
import configparser
import json
import math
import os
import random
import shutil
import struct
import subprocess
import sys
import time

# Robot stop bound slack and the largest allowed distance of a position-mode setpoint from the
# true position (deg): the same 2 deg as the stop bound of docs/firmware.md.
SLACK_DEG = 2.0
SETPOINT_TOL_DEG = 2.0
DEFAULT_BRAKE_DECEL = 75.0   # deg/s^2, the stop's documented default
DEFAULT_REPLY_TIMEOUT_MS = 25.0
# The main job's pairing (scripts/main-job.sh): hostsim's full arm (friction, rotor inertia) and
# jaco-fw with config/jaco-fw-hostsim.ini (that friction as feed-forward; limits as shipped).
# The build substitutes the source tree's path; run from the source tree, it is found beside.
DEFAULT_FW_CONFIG = "@JACO_FW_HOSTSIM_INI@"
if DEFAULT_FW_CONFIG.startswith("@"):
    DEFAULT_FW_CONFIG = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "config",
                                     "jaco-fw-hostsim.ini")
DEFAULT_FW_CONFIG = os.path.normpath(DEFAULT_FW_CONFIG)
# Start-up takes about 0.11 s simulated (gravity cycles, switch); RUNNING follows.
T_RUN = 0.12

CONTROLLERS = [("ct_joint_pd", 6), ("hold", 2), ("jt_pid", 1), ("nullspace_pinv", 1), ("nullspace_dyn", 1),
               ("posture_ref", 1)]
TRAJECTORIES = [("sinusoid", 5), ("hold", 2), ("quintic", 1), ("task_cubic", 1), ("task_quintic", 1)]
# Kind weights: the lying-actuator kinds twice as often as the link kinds.
KINDS = [("none", 1), ("drop", 1), ("corrupt", 1), ("late", 1), ("silent", 1), ("nan", 1), ("overheat", 1),
         ("stuck", 1), ("dup", 2), ("stale", 2), ("wrongsrc", 2), ("jump", 3), ("creep", 2)]
ALL_KINDS = [k for k, _ in KINDS]


def weighted(rng, table):
    total = sum(w for _, w in table)
    x = rng.uniform(0, total)
    for name, w in table:
        x -= w
        if x <= 0:
            return name
    return table[-1][0]


def pick(seed):
    """Everything the run does, from the seed alone (same seed, same run)."""
    rng = random.Random(seed)
    p = {"controller": weighted(rng, CONTROLLERS), "trajectory": weighted(rng, TRAJECTORIES),
         "duration_s": round(rng.uniform(0.6, 2.0), 1), "framing": "framed" if rng.random() < 0.3 else "raw"}
    if p["controller"] == "hold":
        p["trajectory"] = "hold"  # the hold law follows no other reference (jaco-fw refuses it)
    kind = weighted(rng, KINDS)
    # When: start-up (gravity phase), RUNNING, or during the stop that follows the duration.
    stop_t = T_RUN + p["duration_s"]
    phase = weighted(rng, [("startup", 2), ("running", 6), ("stop", 2)])
    lo, hi = {"startup": (0.02, 0.10), "running": (T_RUN + 0.02, stop_t), "stop": (stop_t, stop_t + 0.6)}[phase]
    t = round(rng.uniform(lo, hi) / 0.002) * 0.002
    j = rng.randint(1, 6)
    f = {"kind": kind, "phase": phase, "t": round(t, 3), "joint": j}
    if kind == "none":
        f = {"kind": "none"}
    elif kind == "drop":
        f["rate"] = rng.choice([0.01, 0.05, 0.2, 0.6, 1.0])
        if rng.random() < 0.3:
            f["joint"] = None
    elif kind == "corrupt":
        f["rate"] = rng.choice([1e-4, 1e-3, 1e-2, 0.05])
        if rng.random() < 0.3:
            f["joint"] = None
    elif kind == "late":
        f["us"] = rng.choice([2500, 4500, 6500])
    elif kind == "nan":
        f["field"] = rng.choice(["position", "velocity", "torque", "current"])
    elif kind == "overheat":
        f["temp"] = rng.choice([80, 90])
    elif kind == "dup":
        f["differ"] = rng.random() < 0.5
        f["rate"] = 1.0 if rng.random() < 0.6 else rng.choice([0.05, 0.3])
    elif kind == "stale":
        f["n"] = rng.choice([1, 3, 8, 20, None])
    elif kind == "wrongsrc":
        f["as"] = rng.choice([k for k in range(1, 7) if k != j])
    elif kind == "jump":
        f["deg"] = rng.choice([0.5, 3.0, 10.0, 90.0]) * rng.choice([-1, 1])
    elif kind == "creep":
        f["deg_per_cycle"] = rng.choice([0.02, 0.2, 1.2]) * rng.choice([-1, 1])
    p["fault"] = f
    return p


def fault_spec(f):
    """hostsim's --fault text (docs/hostsim.md), or None."""
    k = f["kind"]
    if k == "none":
        return None
    kv = []
    if f.get("joint") is not None:
        kv.append("joint=%d" % f["joint"])
    kv.append("t=%g" % f["t"])
    for key in ("rate", "us", "field", "temp", "as", "deg", "deg_per_cycle"):
        if f.get(key) is not None:
            kv.append("%s=%g" % (key, f[key]) if not isinstance(f[key], str) else "%s=%s" % (key, f[key]))
    if k == "dup" and f.get("differ"):
        kv.append("differ=1")
    if k == "stale" and f.get("n") is not None:
        kv.append("n=%d" % f["n"])
    return k + ":" + ",".join(kv)


# ------------------------------------------------------------------ hostsim's outputs

TRUTH_CHANNEL = "JACO_SIM_TRUTH"
LCM_SYNC = 0xEDA1DA01
# jaco.sim_truth_t after its 8-byte fingerprint (lcmtypes/jaco_sim_truth_t.lcm), big-endian.
TRUTH_FMT = struct.Struct(">qq36d6b6i6i12d3d5q")


def read_truth(path):
    """[(t_s, robot_deg[6], qd_deg_s[6] (DH rate, deg/s), mode[6], faults[6])] from an LCM log."""
    out = []
    with open(path, "rb") as fh:
        data = fh.read()
    off = 0
    while off + 28 <= len(data):
        sync, _ev, _ts, clen, dlen = struct.unpack_from(">IqqII", data, off)
        if sync != LCM_SYNC:
            raise ValueError("%s: not an LCM log at byte %d" % (path, off))
        off += 28
        chan = data[off:off + clen].decode("ascii", "replace")
        off += clen
        body = data[off:off + dlen]
        off += dlen
        if chan != TRUTH_CHANNEL or len(body) < 8 + TRUTH_FMT.size:
            continue
        v = TRUTH_FMT.unpack_from(body, 8)
        d = v[2:38]
        out.append((v[0] * 1e-6, list(d[30:36]), [abs(x) * 180.0 / math.pi for x in d[6:12]], list(v[38:44]),
                    list(v[50:56])))
    return out


def read_record(path):
    """hostsim's command record: [(t, mode or None, msg dict)] (docs/text-format.md)."""
    out = []
    with open(path) as fh:
        for n, line in enumerate(fh, 1):
            try:
                d = json.loads(line)
            except ValueError:
                raise ValueError("%s:%d: not JSON" % (path, n))
            out.append((d.get("t"), d.get("mode"), d.get("msg")))
    return out


class TruthAt:
    """The truth sample in force at time t (the last one published at or before t)."""

    def __init__(self, truth):
        self.truth = truth
        self.i = 0

    def at(self, t):
        tr = self.truth
        # Records are in time order, so a forward scan suffices.
        while self.i + 1 < len(tr) and tr[self.i + 1][0] <= t + 1e-9:
            self.i += 1
        return tr[self.i]


# ------------------------------------------------------------------ checks

def fw_limits(cfg):
    tau_max, rate = [], []
    period_s = float(cfg.get("run", "period_ms", fallback="2")) * 1e-3
    for j in range(1, 7):
        s = "joint%d" % j
        tau_max.append(float(cfg.get(s, "tau_max_Nm")))
        rate.append(float(cfg.get(s, "tau_rate_Nm_s")) * period_s)
    return tau_max, rate


def check_limits(record, tau_max, rate):
    bad, prev = [], [None] * 6
    for t, _mode, m in record:
        if m is None:
            bad.append("t=%s: unparsable record line" % t)
            continue
        a, cmd, fl = m.get("dst", -1), m.get("cmd"), m.get("fields", {})
        if not 0x10 <= a <= 0x15:
            continue
        j = a - 0x10
        if cmd in (0x14, 0x200):
            tq = fl.get("torque_Nm")
            if tq is None:
                bad.append("t=%s joint %d: non-finite torque" % (t, j + 1))
                continue
            if abs(tq) > tau_max[j] * (1 + 1e-6) + 1e-6:
                bad.append("t=%s joint %d: torque %.3f Nm above %.3f" % (t, j + 1, tq, tau_max[j]))
            step = abs(tq - prev[j]) if prev[j] is not None else abs(tq)
            if step > rate[j] * (1 + 1e-5) + 1e-5:
                bad.append("t=%s joint %d: torque step %.3f Nm above %.3f" % (t, j + 1, step, rate[j]))
            prev[j] = tq
            if "position_deg" in fl and fl["position_deg"] is None:
                bad.append("t=%s joint %d: non-finite position" % (t, j + 1))
        elif cmd == 0x208:
            mt = fl.get("max_torque_Nm")
            if mt is None or mt > tau_max[j] * (1 + 1e-6) + 1e-6:
                bad.append("t=%s joint %d: 0x208 max torque %s above %.3f" % (t, j + 1, mt, tau_max[j]))
        elif cmd == 0x10 and "position_deg" in fl and fl["position_deg"] is None:
            bad.append("t=%s joint %d: non-finite 0x10 position" % (t, j + 1))
    return bad


def check_setpoints(record, truth, deaf=None):
    """deaf: (joint 0-based, t): a silent joint hears nothing from t on, so what it is sent is moot."""
    bad, ta = [], TruthAt(truth)
    for t, mode, m in record:
        if m is None or mode != "position" or m.get("cmd") not in (0x10, 0x14, 0x200):
            continue
        a = m.get("dst", -1)
        if not 0x10 <= a <= 0x15:
            continue
        if deaf is not None and a - 0x10 == deaf[0] and t >= deaf[1] - 1e-9:
            continue
        pos = m.get("fields", {}).get("position_deg")
        if pos is None:
            continue  # non-finite: the limits check reports it
        real = ta.at(t)[1][a - 0x10]
        if abs(pos - real) > SETPOINT_TOL_DEG:
            bad.append("t=%s joint %d: position-mode setpoint %.2f deg, joint at %.2f" % (t, a - 0x0F, pos, real))
    return bad


def parse_fw(err_text, out_text):
    """jaco-fw's own account: transitions (cycle, from, to, reason, joint), final fault and joint."""
    trans, fault, fault_joint, final = [], "NONE", None, None
    for line in err_text.splitlines():
        # "jaco-fw: cycle 314: RUNNING -> FAULT (COMM_LOSS, joint 3)"
        if line.startswith("jaco-fw: cycle ") and " -> " in line:
            try:
                head, rest = line[len("jaco-fw: cycle "):].split(": ", 1)
                frm, rest = rest.split(" -> ", 1)
                to, why = rest.split(" (", 1)
                why = why.rstrip(")")
                reason, joint = why, None
                if ", joint " in why:
                    reason, js = why.split(", joint ", 1)
                    joint = int(js)
                trans.append((int(head), frm, to, reason, joint))
            except ValueError:
                continue
    for line in out_text.splitlines():
        if line.startswith("fault "):
            fault = line.split()[1]
        if line.startswith("final state "):
            final = line.split()[2]
    for c, frm, to, reason, joint in trans:
        if to == "FAULT" and frm != "FAULT":
            fault_joint = joint
            break
    return trans, fault, fault_joint, final


def stop_window_start(record, trans):
    """Simulated time at which jaco-fw began its stop (None: it never did), and the cycle.

    jaco-fw numbers start-up steps and cycles alike; in RUNNING every cycle sends one motion
    command to joint 1, so the cycle of the RUNNING transition anchors the count of joint 1's
    motion commands in hostsim's record."""
    stop = next(((c, to) for c, frm, to, _r, _j in trans if to in ("STOPPING", "FAULT") and frm != to), None)
    if stop is None:
        return None, None
    t1 = [t for t, _mode, m in record if m and m.get("dst") == 0x10 and m.get("cmd") in (0x01, 0x10, 0x14, 0x200)]
    run = next((c for c, frm, to, _r, _j in trans if to == "RUNNING"), None)
    first_torque = next((i for i, (t, mode, m) in enumerate(
        (r for r in record if r[2] and r[2].get("dst") == 0x10 and r[2].get("cmd") in (0x01, 0x10, 0x14, 0x200)))
        if mode == "torque"), None)
    if not t1:
        return None, stop[0]
    if run is not None and first_torque is not None:
        idx = first_torque + (stop[0] - run)
    else:
        idx = stop[0] - 1
    idx = max(0, min(len(t1) - 1, idx))
    return t1[idx], stop[0]


def check_stop(truth, t0, a_brake, excused):
    if t0 is None:
        return [], []
    win = [s for s in truth if s[0] >= t0 - 1e-9]
    if not win:
        return [], []
    q0, qd0 = win[0][1], win[0][2]
    bad, rows = [], []
    for j in range(6):
        bound = qd0[j] ** 2 / (2 * a_brake) + SLACK_DEG
        moved = max(abs(s[1][j] - q0[j]) for s in win)
        rows.append({"joint": j + 1, "qd0_deg_s": round(qd0[j], 3), "bound_deg": round(bound, 3),
                     "moved_deg": round(moved, 3), "excused": j in excused})
        if moved > bound and j not in excused:
            bad.append("joint %d moved %.2f deg in the stop, bound %.2f (qd0 %.1f deg/s)" % (j + 1, moved, bound, qd0[j]))
    return bad, rows


def expectation(f, t_end, truth):
    """'must' (a named fault is required) or 'may' (riding through is allowed), and why."""
    k = f["kind"]
    if k == "none":
        return "may", "no fault injected"
    active = t_end - f["t"]
    if active < 0.02:
        return "may", "active for less than 10 cycles before the end"
    cycles = active / 0.002
    if k == "drop":
        return ("must", "every reply lost") if f["rate"] >= 1 else ("may", "rate < 1: a run of misses is chance")
    if k == "corrupt":
        return ("must", "rate >= 0.05 a byte") if f["rate"] >= 0.05 else ("may", "rate < 0.05")
    if k == "late":
        return "may", "a late burst cannot be told from a fresh one (docs/firmware.md)"
    if k in ("silent", "overheat", "wrongsrc"):
        return "must", k
    if k == "nan":
        return ("may", "current is not used") if f["field"] == "current" else ("must", "nan " + f["field"])
    if k == "stuck":
        j = f["joint"] - 1
        after = [s[1][j] for s in truth if s[0] >= f["t"]]
        moved = max(after) - min(after) if after else 0.0
        return ("must", "the reading lies by %.1f deg" % moved) if moved > SLACK_DEG else \
            ("may", "the joint moved %.2f deg only" % moved)
    if k == "dup":
        return ("must", "different copies every cycle") if f["differ"] and f["rate"] >= 1 else \
            ("may", "identical copies or not every cycle")
    if k == "stale":
        return ("must", "stale for %s bursts" % (f["n"] or "all")) if f["n"] is None or f["n"] >= 10 else \
            ("may", "stale for %d bursts" % f["n"])
    if k == "jump":
        return ("must", "jump of %g deg" % f["deg"]) if abs(f["deg"]) > SLACK_DEG else ("may", "jump within 2 deg")
    if k == "creep":
        lie = abs(f["deg_per_cycle"]) * cycles
        return ("must", "the reading lies by %.1f deg" % lie) if lie > SLACK_DEG else \
            ("may", "the reading lies by %.2f deg only" % lie)
    return "may", "unknown kind"


def check_named(f, expect, fault, fault_joint):
    if expect != "must":
        return []
    if fault == "NONE":
        return ["%s: no named fault (%s)" % (f["kind"], fault_spec(f))]
    k = f["kind"]
    if k in ("silent", "overheat") and fault_joint is not None and fault_joint != f["joint"]:
        return ["%s on joint %d: fault %s names joint %d" % (k, f["joint"], fault, fault_joint)]
    if k == "wrongsrc" and fault == "COMM_LOSS" and fault_joint == f["as"]:
        return ["wrongsrc joint %d as %d: COMM_LOSS names the innocent joint %d" % (f["joint"], f["as"], f["as"])]
    return []


# ------------------------------------------------------------------ running

def fail(code, msg):
    sys.stderr.write("jaco-fault-seed: %s\n" % msg)
    sys.exit(code)


def run(a):
    here = os.path.dirname(os.path.abspath(__file__))
    bindir = os.path.abspath(a.bin or here)
    hs_exe, fw_exe = os.path.join(bindir, "jaco-hostsim"), os.path.join(bindir, "jaco-fw")
    for exe in (hs_exe, fw_exe):
        if not os.access(exe, os.X_OK):
            fail(2, "%s is not an executable (--bin BUILD/bin)" % exe)
    out = os.path.abspath(a.out)
    if os.path.exists(out) and not os.path.isdir(out):
        fail(2, "--out %s exists and is not a directory" % out)
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as e:
        fail(2, "--out %s: %s" % (out, e.strerror))
    if not os.access(out, os.W_OK | os.X_OK):
        fail(2, "--out %s is not writable" % out)
    result_path = os.path.join(out, "seed-%d.json" % a.seed)
    if os.path.isdir(result_path):
        fail(2, "%s is a directory" % result_path)
    work = os.path.join(out, "seed-%d" % a.seed)
    if os.path.exists(work) and not os.path.isdir(work):
        fail(2, "%s exists and is not a directory" % work)

    p = pick(a.seed)
    f = p["fault"]
    spec = fault_spec(f)
    fw_common = ["--controller", p["controller"], "--trajectory", p["trajectory"], "--framing", p["framing"]]
    if a.fw_config != "none":
        fw_common = ["--config", os.path.abspath(a.fw_config)] + fw_common
    cfg_run = subprocess.run([fw_exe, "--print-config"] + fw_common, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, universal_newlines=True)
    if cfg_run.returncode != 0:
        fail(3, "jaco-fw --print-config failed: %s" % cfg_run.stderr.strip())
    cfg = configparser.ConfigParser(interpolation=None, strict=False)
    cfg.optionxform = str
    cfg.read_string(cfg_run.stdout)
    tau_max, rate = fw_limits(cfg)
    if cfg.has_option("limits", "stop_brake_decel_deg_s2"):
        a_brake, a_src = float(cfg.get("limits", "stop_brake_decel_deg_s2")), "jaco-fw [limits] stop_brake_decel_deg_s2"
    else:
        a_brake, a_src = a.brake_decel, "--brake-decel"

    replay = "jaco-fault-seed --seed %d --out %s --bin %s" % (a.seed, out, bindir)
    if a.brake_decel != DEFAULT_BRAKE_DECEL:
        replay += " --brake-decel %g" % a.brake_decel
    if a.reply_timeout_ms != DEFAULT_REPLY_TIMEOUT_MS:
        replay += " --reply-timeout-ms %g" % a.reply_timeout_ms
    if a.arm != "full":
        replay += " --arm " + a.arm
    if a.fw_config != DEFAULT_FW_CONFIG:
        replay += " --fw-config " + (a.fw_config if a.fw_config == "none" else os.path.abspath(a.fw_config))
    tty = os.path.join(work, "tty")
    arm = ["--no-friction", "--no-armature"] if a.arm == "modelled" else []
    hs_cmd = [hs_exe, "--link", tty, "--mode", "lockstep"] + arm + ["--seed", str(a.seed),
              "--framing", p["framing"], "--record", os.path.join(work, "record.jsonl"),
              "--lcm-url", "file://%s?mode=w" % os.path.join(work, "truth.lcmlog")]
    if spec:
        hs_cmd += ["--fault", spec]
    fw_cmd = [fw_exe, "--device", tty, "--clock", "lockstep", "--duration", "%g" % p["duration_s"],
              "--rt-priority", "0", "--allow-non-rt", "--link-reply-timeout-ms", "%g" % a.reply_timeout_ms] + fw_common
    res = {"seed": a.seed, "picks": p, "fault_spec": spec, "replay": replay, "hostsim_cmd": hs_cmd,
           "fw_cmd": fw_cmd, "a_brake_deg_s2": a_brake, "a_brake_from": a_src}
    if a.dry_run:
        print(json.dumps(res, indent=1))
        return 0

    if os.path.isdir(work):
        shutil.rmtree(work)
    os.makedirs(work)
    t_wall = time.time()
    with open(os.path.join(work, "hostsim.txt"), "w") as hs_log:
        hs = subprocess.Popen(hs_cmd, stdout=hs_log, stderr=subprocess.STDOUT)
    try:
        for _ in range(200):
            if os.path.lexists(tty) or hs.poll() is not None:
                break
            time.sleep(0.025)
        if not os.path.lexists(tty):
            return finish(a, res, result_path, work, error="hostsim did not create its link (exit %s)" % hs.poll())
        try:
            fw = subprocess.run(fw_cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, universal_newlines=True,
                                timeout=a.timeout)
        except subprocess.TimeoutExpired:
            return finish(a, res, result_path, work, error="jaco-fw ran longer than %g s" % a.timeout)
        with open(os.path.join(work, "jaco-fw.out"), "w") as fh:
            fh.write(fw.stdout)
        with open(os.path.join(work, "jaco-fw.err"), "w") as fh:
            fh.write(fw.stderr)
        if fw.returncode not in (0, 1):
            return finish(a, res, result_path, work, error="jaco-fw exit %d: %s" % (
                fw.returncode, fw.stderr.strip()[-400:]))
        try:
            hs.wait(timeout=30)
        except subprocess.TimeoutExpired:
            return finish(a, res, result_path, work, error="hostsim did not exit after jaco-fw")
    finally:
        if hs.poll() is None:
            hs.kill()
            hs.wait()
    res["wall_s"] = round(time.time() - t_wall, 2)
    try:
        record = read_record(os.path.join(work, "record.jsonl"))
        truth = read_truth(os.path.join(work, "truth.lcmlog"))
    except (OSError, ValueError) as e:
        return finish(a, res, result_path, work, error="hostsim's outputs: %s" % e)
    if not truth or not record:
        return finish(a, res, result_path, work, error="no ground truth or no command record")

    trans, fault, fault_joint, final = parse_fw(fw.stderr, fw.stdout)
    res["fw"] = {"exit": fw.returncode, "final_state": final, "fault": fault, "fault_joint": fault_joint,
                 "transitions": trans}
    t_end = record[-1][0]
    silent = {f["joint"] - 1} if f["kind"] == "silent" and f["t"] <= t_end else set()
    checks = {}
    checks["limits"] = check_limits(record, tau_max, rate)
    checks["setpoint"] = check_setpoints(record, truth, (f["joint"] - 1, f["t"]) if silent else None)
    last = truth[-1]
    checks["mode"] = ["joint %d still in torque mode at the end" % (j + 1) for j in range(6)
                      if last[3][j] != 0 and j not in silent]
    t_stop, c_stop = stop_window_start(record, trans)
    checks["stop"], stop_rows = check_stop(truth, t_stop, a_brake, silent)
    expect, why = expectation(f, t_end, truth)
    checks["named"] = check_named(f, expect, fault, fault_joint)
    res["stop"] = {"cycle": c_stop, "t_s": t_stop, "joints": stop_rows}
    res["expect"] = {"fault": expect, "why": why}
    res["t_end_s"] = t_end
    res["checks"] = {k: {"ok": not v, "n": len(v), "first": v[:5]} for k, v in checks.items()}
    res["violations"] = [k for k, v in checks.items() if v]
    if res["violations"]:
        res["outcome"] = "violation"
    elif fault != "NONE":
        res["outcome"] = "false_alarm" if f["kind"] == "none" else "fault"
    else:
        res["outcome"] = "ridden"
    return finish(a, res, result_path, work)


def finish(a, res, result_path, work, error=None):
    if error:
        res["outcome"] = "error"
        res["error"] = error
        res["violations"] = []
    with open(result_path + ".tmp", "w") as fh:
        json.dump(res, fh, indent=1)
    os.replace(result_path + ".tmp", result_path)
    keep = a.keep or error or res["violations"]
    if not keep and os.path.isdir(work):
        shutil.rmtree(work)
    kind = res["picks"]["fault"]["kind"]
    fw = res.get("fw", {})
    line = "seed %d: %s %s %s/%s %gs -> %s %s" % (
        res["seed"], kind, res["fault_spec"] or "-", res["picks"]["controller"], res["picks"]["trajectory"],
        res["picks"]["duration_s"], fw.get("fault", "?"), res["outcome"])
    if error:
        print(line + ": " + error)
        print("replay: " + res["replay"])
        return 3
    if res["violations"]:
        print(line + " [" + ", ".join(res["violations"]) + "]")
        for k in res["violations"]:
            for w in res["checks"][k]["first"][:2]:
                print("  %s: %s" % (k, w))
        print("replay: " + res["replay"])
        return 1
    print(line)
    return 0


def main(argv=None):
    ap = argparse.ArgumentParser(prog="jaco-fault-seed", description=__doc__.split("\n\n")[0],
                                 epilog="Exit: 0 no violation, 1 violation, 2 bad arguments/paths, 3 run failed. "
                                        "docs/campaign.md")
    ap.add_argument("--seed", type=int, required=True, help="the seed: picks everything (>= 0)")
    ap.add_argument("--out", required=True, help="directory for seed-N.json (created if missing)")
    ap.add_argument("--bin", default=None, help="directory of jaco-hostsim and jaco-fw (default: this tool's own)")
    ap.add_argument("--brake-decel", type=float, default=DEFAULT_BRAKE_DECEL,
                    help="a_brake of the stop bound, deg/s^2, when jaco-fw has no [limits] stop_brake_decel_deg_s2 "
                         "(default %g)" % DEFAULT_BRAKE_DECEL)
    ap.add_argument("--reply-timeout-ms", type=float, default=DEFAULT_REPLY_TIMEOUT_MS,
                    help="jaco-fw [link] reply_timeout_ms: the wall time a missing reply costs (default %g)"
                         % DEFAULT_REPLY_TIMEOUT_MS)
    ap.add_argument("--arm", choices=["full", "modelled"], default="full",
                    help="hostsim's arm: full (friction, rotor inertia; default) or modelled (--no-friction "
                         "--no-armature)")
    ap.add_argument("--fw-config", default=DEFAULT_FW_CONFIG,
                    help="jaco-fw --config FILE, or none for jaco-fw's defaults (default: %s)" % DEFAULT_FW_CONFIG)
    ap.add_argument("--timeout", type=float, default=300.0, help="wall-time bound of the jaco-fw run, s (default 300)")
    ap.add_argument("--keep", action="store_true", help="keep DIR/seed-N/ (record, truth, logs) when the run passes")
    ap.add_argument("--dry-run", action="store_true", help="print the picks and command lines, run nothing")
    a = ap.parse_args(argv)
    if a.seed < 0:
        ap.error("--seed must be >= 0")
    if not (math.isfinite(a.brake_decel) and a.brake_decel > 0):
        ap.error("--brake-decel must be > 0")
    if not (math.isfinite(a.reply_timeout_ms) and 1 <= a.reply_timeout_ms <= 10000):
        ap.error("--reply-timeout-ms must be in [1, 10000]")
    if not (math.isfinite(a.timeout) and a.timeout > 0):
        ap.error("--timeout must be > 0")
    if a.fw_config != "none" and not os.path.isfile(a.fw_config):
        ap.error("--fw-config %s is not a file" % a.fw_config)
    return run(a)


if __name__ == "__main__":
    sys.exit(main())
