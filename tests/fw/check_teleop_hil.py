#!/usr/bin/env python3
"""check_teleop_hil: the checks and the PNG of the teleoperation HIL (docs/teleop.md, "The HIL").

Reads jaco-fw's LCM log (JACO_FW_JOINTS, JACO_FW_STATUS, JACO_FW_TELEOP), hostsim's truth log
(jaco.sim_truth_t), jaco-fw's summary (its stdout) and the session that was replayed, and checks:
  tracking   every RUNNING cycle: the flange (FK of the measured q, jaco-model) within --tol-mm
             and --tol-deg of the integrated reference (JACO_FW_TELEOP); the true flange
             (hostsim's p_base_flange_m and FK of its true q, aligned in time with jaco-fw's
             cycles) within the same bounds
  bounds     |v_ref| <= --v-max and |w_ref| <= --w-max in every message (+1e-9 and one float
             ulp: the cycle record carries floats)
  speed      the true flange's speed and angular speed, differentiated over --speed-window-ms,
             <= --speed-factor times those bounds
  square     the true flange passes each corner the session puts the reference on (eq 6.1/6.2
             integrated over the session's segments, from the start pose) within
             --corner-tol-mm, in order, and ends within it of the start
  masks      the reference keeps its orientation in TRANSLATION, its position in ROTATION and
             both in FINGERS (the mode masks of Fig 6.4), and its height (the dead band)
  rotation   the true flange reaches each orientation of the session within --tol-deg, in order
  fingers    hostsim's fingers reach each position of the session within --finger-tol-deg in
             order, and closed by at least --finger-rise-deg
  modes      the modes seen are the session's (Fig 6.4), in order
  end        the last JACO_FW_STATUS state and the summary's final state are SAFE, no fault

  check_teleop_hil.py --fw-log FW.lcmlog --truth-log TRUTH.lcmlog --session FILE
                      [--summary FW.out] [--out-dir DIR] [--metrics FILE] [--jaco-model BIN]
                      [--lcmtypes DIR] [limits ...]

Writes DIR/teleop_hil.png (reference vs measured flange path in x-y and z(t), rotation angle,
speeds with their bounds, the mode timeline, finger positions, tracking errors) and, with
--metrics, the measured numbers as JSON. Run with the project's venv python.
Exit: 0 every check passed; 1 a check failed (each failure on stderr, "FAIL name: why");
2 usage error or an input missing or unreadable (nothing written).
"""
import argparse
import json
import math
import os
import shutil
import subprocess
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tools"))
import fake_spacenavd  # noqa: E402  (the session reader)

STATE_RUNNING, STATE_SAFE = 4, 6
MODES = ("FREE", "TRANSLATION", "ROTATION", "FINGERS")
FREE, TRANSLATION, ROTATION, FINGERS = range(4)
FLOAT_ULP = 2.0 ** -23


class InputError(Exception):
    pass


# ------------------------------------------------------------------------------ math

def quat_to_R(q):
    w, x, y, z = q / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def rot_angle(Ra, Rb):
    c = 0.5 * (np.trace(Ra.T @ Rb) - 1.0)
    return math.acos(max(-1.0, min(1.0, c)))


def rotvec(R):
    """The rotation vector (axis * angle, rad) of R."""
    ang = math.acos(max(-1.0, min(1.0, 0.5 * (np.trace(R) - 1.0))))
    v = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    if ang < 1e-9:
        return 0.5 * v
    return v * (ang / (2.0 * math.sin(ang)))


def exp_so3(v):
    ang = np.linalg.norm(v)
    if ang < 1e-12:
        return np.eye(3)
    k = v / ang
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(ang) * K + (1 - math.cos(ang)) * (K @ K)


# ------------------------------------------------------------------------------ session

class Mapping:
    """Eq 6.1 / 6.2 and Fig 6.4 as jc_tp_cfg's defaults state them (docs/teleop.md)."""

    def __init__(self, a):
        self.range = 350.0
        self.dead_band = a.dead_band
        self.v_max, self.w_max = a.v_max, a.w_max
        self.map = (0, 2, 1, 3, 5, 4)
        self.finger_axis, self.finger_v_max = 4, a.finger_v_max
        self.button_fingers, self.button_mode = 0, 1

    def axis(self, s, vmax):
        db = self.dead_band * self.range
        m = min(abs(s), self.range)
        return 0.0 if m <= db else math.copysign((m - db) / (self.range - db) * vmax, s)

    def twist(self, axes, mode):
        t = [self.axis(axes[self.map[i]], self.v_max if i < 3 else self.w_max) for i in range(6)]
        if mode == TRANSLATION:
            t[3:] = [0.0] * 3
        elif mode == ROTATION:
            t[:3] = [0.0] * 3
        elif mode == FINGERS:
            t = [0.0] * 6
        fv = self.axis(axes[self.finger_axis], self.finger_v_max) if mode == FINGERS else 0.0
        return np.array(t), fv

    def fsm(self, mode, before, b):
        if mode == FINGERS:
            return (before, before) if b in (self.button_fingers, self.button_mode) else (mode, before)
        if b == self.button_fingers:
            return FINGERS, mode
        if b == self.button_mode:
            return {FREE: TRANSLATION, TRANSLATION: ROTATION, ROTATION: FREE}[mode], before
        return mode, before


def expected(events, mp, finger_start=None, finger_range=(0.0, 120.0)):
    """What the session puts the reference on: the modes in order and the waypoints, each at
    the end of a segment of non-zero command (the reference is at rest there, whatever its
    acceleration limits did on the way, as the session pauses after each segment).
    Positions relative to the start, rotations as R_rel = R R0^T (base-frame twist)."""
    mode, before = FREE, FREE
    modes = [mode]
    p = np.zeros(3)
    R = np.eye(3)
    fing = None if finger_start is None else np.array(finger_start, dtype=float)
    axes = (0,) * 6
    waypoints = []
    for k, (t, kind, val) in enumerate(events):
        t_next = events[k + 1][0] if k + 1 < len(events) else t
        if kind in ("press",):
            mode, before = mp.fsm(mode, before, val)
            if mode != modes[-1]:
                modes.append(mode)
        elif kind == "motion":
            axes = val
        tw, fv = mp.twist(axes, mode)
        dt = t_next - t
        moving = np.any(tw != 0.0) or fv != 0.0
        p = p + tw[:3] * dt
        R = exp_so3(tw[3:] * dt) @ R
        if fing is not None:
            fing = np.clip(fing + mp_finger_sign() * fv * dt, *finger_range)
        if moving:
            waypoints.append({"t": t_next, "mode": mode, "p": p.copy(), "R": R.copy(),
                              "finger": None if fing is None else fing.copy()})
    return modes, waypoints


def mp_finger_sign():
    return 1.0   # jc_tp_cfg.finger_sign: + twist closes


# ------------------------------------------------------------------------------ logs

def find_types(explicit):
    cands = ([explicit] if explicit else []) + [
        os.path.join(HERE, "..", "..", "build", "lcmgen", "python")]
    for c in cands:
        if c and os.path.isfile(os.path.join(c, "jaco", "fw_joint_state_t.py")):
            sys.path.insert(0, c)
            return c
    raise InputError("cannot find the generated LCM types (jaco/fw_joint_state_t.py): build the tree or "
                     "pass --lcmtypes DIR")


def find_model(explicit):
    cands = ([explicit] if explicit else []) + [os.path.join(HERE, "..", "..", "build", "bin", "jaco-model"),
                                               shutil.which("jaco-model") or ""]
    for c in cands:
        if c and os.path.isfile(c) and os.access(c, os.X_OK):
            return c
    raise InputError("cannot find jaco-model (build it or pass --jaco-model BIN)")


def fk(model_bin, qs):
    """Flange poses (p (n,3), R (n,3,3)) of DH joint vectors, from the project's model."""
    if len(qs) == 0:
        return np.zeros((0, 3)), np.zeros((0, 3, 3))
    inp = "".join(json.dumps({"q": [float(v) for v in q]}) + "\n" for q in qs)
    r = subprocess.run([model_bin], input=inp, capture_output=True, text=True)
    if r.returncode != 0:
        raise InputError("jaco-model failed: %s" % r.stderr.strip()[:400])
    Ts = [json.loads(line)["T"] for line in r.stdout.splitlines() if line.strip()]
    if len(Ts) != len(qs):
        raise InputError("jaco-model answered %d of %d poses" % (len(Ts), len(qs)))
    T = np.array(Ts).reshape(-1, 4, 4)
    return T[:, :3, 3].copy(), T[:, :3, :3].copy()


class Run:
    """What the checks read; every array is indexed by sample. Built from the logs (load) or
    by a test."""

    def __init__(self):
        self.t = np.zeros(0)            # s, RUNNING cycles of jaco-fw (from the first one)
        self.cycle = np.zeros(0, int)
        self.p_meas = np.zeros((0, 3))  # FK of measured q
        self.R_meas = np.zeros((0, 3, 3))
        self.have_ref = False           # JACO_FW_TELEOP seen
        self.ref_ok = np.zeros(0, bool)  # the cycle has a reference
        self.x_ref = np.zeros((0, 3))
        self.R_ref = np.zeros((0, 3, 3))
        self.v_ref = np.zeros((0, 3))
        self.w_ref = np.zeros((0, 3))
        self.mode = np.zeros(0, int)
        self.t_truth = np.zeros(0)      # s, on jaco-fw's time axis above
        self.p_truth = np.zeros((0, 3))
        self.R_truth = np.zeros((0, 3, 3))
        self.p_truth_at = None          # truth interpolated at self.t (None: not aligned)
        self.R_truth_at = None
        self.finger_truth = None        # (n, 3) deg on t_truth, None if hostsim has no fingers
        self.finger_fw = None           # (n, 3) deg on t
        self.finger_cmd = None
        self.last_state = None
        self.fault = 0
        self.summary_state = None
        self.summary_fault = None
        self.align_offset_ms = None
        self.p_qref = None              # FK of jaco-fw's joint reference (diagnostic)
        self.qd_ref_max_deg_s = None
        self.align_q_err_deg = None


def read_log(path):
    import lcm
    try:
        return list(lcm.EventLog(path, "r"))
    except IOError as e:
        raise InputError("%s: %s" % (path, e))


def load(a):
    find_types(a.lcmtypes)
    model_bin = find_model(a.jaco_model)
    from jaco import fw_joint_state_t, fw_status_t, sim_truth_t
    try:
        from jaco import fw_teleop_t
    except ImportError:
        fw_teleop_t = None
    run = Run()
    joints, tele = {}, {}
    fw_wall = []
    for ev in read_log(a.fw_log):
        if ev.channel == "JACO_FW_JOINTS":
            m = fw_joint_state_t.decode(ev.data)
            if m.state == STATE_RUNNING:
                joints[m.cycle] = m
                fw_wall.append(ev.timestamp - m.utime)
        elif ev.channel == "JACO_FW_STATUS":
            s = fw_status_t.decode(ev.data)
            run.last_state = s.state
            if s.fault:
                run.fault = s.fault
        elif ev.channel == "JACO_FW_TELEOP" and fw_teleop_t is not None:
            m = fw_teleop_t.decode(ev.data)
            tele[m.cycle] = m
    if not joints:
        raise InputError("%s holds no RUNNING JACO_FW_JOINTS messages" % a.fw_log)
    cycles = sorted(joints)
    run.cycle = np.array(cycles)
    utime0 = joints[cycles[0]].utime
    run.t = np.array([(joints[c].utime - utime0) * 1e-6 for c in cycles])
    q = np.array([joints[c].q_rad for c in cycles])
    run.p_meas, run.R_meas = fk(model_bin, q)
    # Diagnostics of the joint reference the generator derived (not checked: the supervisor
    # bounds it): how far FK(q_ref) is from the pose reference, and its joint speeds.
    qref = np.array([joints[c].q_ref_rad for c in cycles])
    run.p_qref, _ = fk(model_bin, qref)
    run.qd_ref_max_deg_s = np.degrees(np.abs(np.array([joints[c].qd_ref_rad_s for c in cycles])).max(axis=0))
    j0 = joints[cycles[0]]
    if hasattr(j0, "finger_pos_deg"):
        run.finger_fw = np.array([joints[c].finger_pos_deg for c in cycles])
        run.finger_cmd = np.array([joints[c].finger_cmd_deg for c in cycles])
    run.have_ref = bool(tele)
    n = len(cycles)
    run.ref_ok = np.array([c in tele for c in cycles])
    run.x_ref, run.v_ref, run.w_ref = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, 3))
    run.R_ref = np.tile(np.eye(3), (n, 1, 1))
    run.mode = np.full(n, -1)
    for i, c in enumerate(cycles):
        m = tele.get(c)
        if m is None:
            continue
        run.x_ref[i], run.v_ref[i], run.w_ref[i] = m.x_ref_m, m.v_ref_m_s, m.w_ref_rad_s
        run.R_ref[i] = quat_to_R(np.array(m.quat_ref, dtype=float))
        run.mode[i] = m.mode

    tr = [(ev.timestamp, sim_truth_t.decode(ev.data)) for ev in read_log(a.truth_log)]
    tr = [(ts, m) for ts, m in tr if m.utime >= 0]
    if not tr:
        raise InputError("%s holds no jaco.sim_truth_t messages" % a.truth_log)
    ut = np.array([m.utime for _, m in tr], dtype=float)
    qt = np.array([m.q_dh_rad for _, m in tr])
    # The two logs share the wall clock of their LCM timestamps; the smallest gap between a
    # message's timestamp and its own time stamp is its clock's offset (publishing only delays).
    off0 = (min(ts - m.utime for ts, m in tr) - min(fw_wall)) * 1e-6
    ut_rel = (ut - utime0) * 1e-6
    off = refine_offset(run.t, q, ut_rel, qt, off0)
    run.align_offset_ms = 1e3 * (off - off0)
    run.t_truth = ut_rel + off
    run.p_truth = np.array([m.p_base_flange_m for _, m in tr])
    _, run.R_truth = fk(model_bin, qt)
    if hasattr(tr[0][1], "finger_pos_deg"):
        run.finger_truth = np.array([m.finger_pos_deg for _, m in tr])
    inside = (run.t >= run.t_truth[0]) & (run.t <= run.t_truth[-1])
    if np.all(inside):
        run.p_truth_at = np.stack([np.interp(run.t, run.t_truth, run.p_truth[:, k]) for k in range(3)], 1)
        idx = np.clip(np.searchsorted(run.t_truth, run.t), 0, len(run.t_truth) - 1)
        run.R_truth_at = run.R_truth[idx]
        qi = np.stack([np.interp(run.t, run.t_truth, qt[:, k]) for k in range(6)], 1)
        run.align_q_err_deg = float(np.degrees(np.max(np.abs(qi - q))))
    if a.summary:
        try:
            text = open(a.summary).read()
        except OSError as e:
            raise InputError("%s: %s" % (a.summary, e.strerror))
        for line in text.splitlines():
            w = line.split()
            if line.startswith("final state") and len(w) >= 3:
                run.summary_state = w[2]
            elif line.startswith("fault") and len(w) >= 2:
                run.summary_fault = w[1]
    return run


def refine_offset(t_fw, q_fw, t_truth, q_truth, off0, span=0.03, step=0.0005):
    """The offset (s) that puts truth time on jaco-fw's axis (t = t_truth + off), refined
    around off0 (from the LCM timestamps) by the joint angles both logs hold: jaco-fw's
    measured q is hostsim's true q of the same instant, give or take a reply's latency.
    An arm at rest leaves it at off0."""
    sel = np.arange(0, len(t_fw), max(1, len(t_fw) // 2000))
    best, best_err = off0, None
    for off in off0 + np.arange(-span, span + step / 2, step):
        tt = t_truth + off
        inside = (t_fw[sel] >= tt[0]) & (t_fw[sel] <= tt[-1])
        if inside.sum() < 0.9 * len(sel):
            continue
        s = sel[inside]
        err = sum(np.mean(np.abs(np.interp(t_fw[s], tt, q_truth[:, k]) - q_fw[s, k])) for k in range(6))
        if best_err is None or err < best_err - 1e-12:
            best, best_err = off, err
    return best


# ------------------------------------------------------------------------------ checks

class Checks:
    def __init__(self):
        self.results = []   # (name, ok, detail)

    def add(self, name, ok, detail):
        self.results.append((name, bool(ok), detail))

    def failed(self):
        return [r for r in self.results if not r[1]]


def first_reach(path, target, tol, start):
    """Index of the first sample from start whose distance to target is <= tol, and the
    smallest distance seen from start."""
    if start >= len(path):
        return None, float("inf")
    d = np.linalg.norm(path[start:] - target, axis=1)
    hit = np.nonzero(d <= tol)[0]
    return (start + int(hit[0]) if len(hit) else None), float(d.min())


def speed(t, p, window):
    """|dp/dt| by the central difference over window s (samples window/2 either side)."""
    if len(t) < 3:
        return np.zeros(0), np.zeros(0)
    dt = np.median(np.diff(t))
    h = max(1, int(round(0.5 * window / dt)))
    if len(t) <= 2 * h:
        return np.zeros(0), np.zeros(0)
    v = np.linalg.norm(p[2 * h:] - p[:-2 * h], axis=1) / (t[2 * h:] - t[:-2 * h])
    return t[h:-h], v


def ang_speed(t, R, window):
    if len(t) < 3:
        return np.zeros(0), np.zeros(0)
    dt = np.median(np.diff(t))
    h = max(1, int(round(0.5 * window / dt)))
    if len(t) <= 2 * h:
        return np.zeros(0), np.zeros(0)
    w = np.array([rot_angle(R[i], R[i + 2 * h]) for i in range(len(t) - 2 * h)]) / (t[2 * h:] - t[:-2 * h])
    return t[h:-h], w


def evaluate(run, events, a):
    c = Checks()
    mp = Mapping(a)
    tol_m, tol_rad = a.tol_mm * 1e-3, math.radians(a.tol_deg)
    metrics = {"cycles": int(len(run.t)), "duration_s": float(run.t[-1]) if len(run.t) else 0.0}

    # tracking
    if not run.have_ref:
        c.add("tracking", False, "no JACO_FW_TELEOP reference in jaco-fw's log")
        c.add("modes", False, "no JACO_FW_TELEOP reference: no mode seen")
    else:
        ok = run.ref_ok
        c.add("reference", np.all(ok), "%d of %d RUNNING cycles without a JACO_FW_TELEOP reference"
              % (int(np.sum(~ok)), len(ok)))
        ep = np.linalg.norm(run.p_meas - run.x_ref, axis=1)[ok]
        eo = np.array([rot_angle(run.R_meas[i], run.R_ref[i]) for i in np.nonzero(ok)[0]])
        metrics.update(max_pos_err_mm=1e3 * float(ep.max()), rms_pos_err_mm=1e3 * float(np.sqrt(np.mean(ep ** 2))),
                       max_ori_err_deg=math.degrees(float(eo.max())))
        i = int(np.argmax(ep))
        c.add("tracking (FK of measured q)", ep.max() <= tol_m and eo.max() <= tol_rad,
              "max %.2f mm (t %.3f s), max %.2f deg; bounds %g mm, %g deg"
              % (1e3 * ep.max(), run.t[np.nonzero(ok)[0][i]], math.degrees(eo.max()), a.tol_mm, a.tol_deg))
        if run.p_truth_at is None:
            c.add("tracking (hostsim's truth)", False, "the truth log does not cover jaco-fw's RUNNING cycles")
        else:
            et = np.linalg.norm(run.p_truth_at - run.x_ref, axis=1)[ok]
            eto = np.array([rot_angle(run.R_truth_at[i], run.R_ref[i]) for i in np.nonzero(ok)[0]])
            metrics.update(max_pos_err_truth_mm=1e3 * float(et.max()), max_ori_err_truth_deg=math.degrees(eto.max()))
            c.add("tracking (hostsim's truth)", et.max() <= tol_m and eto.max() <= tol_rad,
                  "max %.2f mm, max %.2f deg (truth aligned by the LCM timestamps, refined by %s ms)"
                  % (1e3 * et.max(), math.degrees(eto.max()),
                     "?" if run.align_offset_ms is None else "%+.1f" % run.align_offset_ms))

        # bounds (the record carries floats: one ulp of the bound on top of 1e-9)
        vn = np.linalg.norm(run.v_ref[ok], axis=1)
        wn = np.linalg.norm(run.w_ref[ok], axis=1)
        metrics.update(max_v_ref_m_s=float(vn.max()), max_w_ref_rad_s=float(wn.max()))
        c.add("v_ref bound", vn.max() <= a.v_max * (1 + FLOAT_ULP) + 1e-9,
              "max |v_ref| %.9f m/s, bound %g" % (vn.max(), a.v_max))
        c.add("w_ref bound", wn.max() <= a.w_max * (1 + FLOAT_ULP) + 1e-9,
              "max |w_ref| %.9f rad/s, bound %g" % (wn.max(), a.w_max))
        c.add("v_ref reached the bound", vn.max() >= 0.95 * a.v_max,
              "max |v_ref| %.4f m/s; the full-deflection sides must drive it to 0.95 x %g"
              % (vn.max(), a.v_max))

        # masks: what each mode keeps still, measured from the mode's entry
        worst = {"TRANSLATION ori": 0.0, "ROTATION pos": 0.0, "FINGERS pos": 0.0, "FINGERS ori": 0.0}
        idx = np.nonzero(ok)[0]
        seg_start = None
        for k, i in enumerate(idx):
            if seg_start is None or run.mode[i] != run.mode[seg_start]:
                seg_start = i
            m = run.mode[i]
            dp = np.linalg.norm(run.x_ref[i] - run.x_ref[seg_start])
            do = rot_angle(run.R_ref[i], run.R_ref[seg_start])
            if m == TRANSLATION:
                worst["TRANSLATION ori"] = max(worst["TRANSLATION ori"], do)
            elif m == ROTATION:
                worst["ROTATION pos"] = max(worst["ROTATION pos"], dp)
            elif m == FINGERS:
                worst["FINGERS pos"] = max(worst["FINGERS pos"], dp)
                worst["FINGERS ori"] = max(worst["FINGERS ori"], do)
        dz = np.abs(run.x_ref[ok][:, 2] - run.x_ref[ok][0, 2]).max()
        c.add("mode masks", worst["TRANSLATION ori"] <= math.radians(0.1) and worst["ROTATION pos"] <= 0.5e-3
              and worst["FINGERS pos"] <= 0.5e-3 and worst["FINGERS ori"] <= math.radians(0.1),
              "reference moved where its mode holds it: TRANSLATION %.3f deg, ROTATION %.3f mm, FINGERS %.3f mm "
              "%.3f deg (bounds 0.1 deg, 0.5 mm)" % (math.degrees(worst["TRANSLATION ori"]), 1e3 * worst["ROTATION pos"],
                                                      1e3 * worst["FINGERS pos"], math.degrees(worst["FINGERS ori"])))
        c.add("dead band", dz <= 0.5e-3, "reference height moved %.3f mm (the vertical axis stayed inside the "
              "dead band; bound 0.5 mm)" % (1e3 * dz))

        # modes
        exp_modes, _ = expected(events, mp)
        seen = []
        for m in run.mode[ok]:
            if not seen or seen[-1] != m:
                seen.append(int(m))
        c.add("modes", seen == exp_modes, "seen %s, session %s" % ("->".join(MODES[m] if 0 <= m < 4 else str(m)
                                                                             for m in seen),
                                                                 "->".join(MODES[m] for m in exp_modes)))
        metrics["modes"] = [MODES[m] if 0 <= m < 4 else str(m) for m in seen]

    # speed of the true flange
    tv, vt = speed(run.t_truth, run.p_truth, a.speed_window_ms * 1e-3)
    tw, wt = ang_speed(run.t_truth, run.R_truth, a.speed_window_ms * 1e-3)
    if len(vt) == 0:
        c.add("flange speed", False, "too few truth samples to differentiate")
    else:
        metrics.update(max_flange_speed_m_s=float(vt.max()), max_flange_ang_speed_rad_s=float(wt.max()))
        c.add("flange speed", vt.max() <= a.speed_factor * a.v_max and wt.max() <= a.speed_factor * a.w_max,
              "true flange max %.4f m/s (bound %.3f), %.4f rad/s (bound %.3f), over %g ms"
              % (vt.max(), a.speed_factor * a.v_max, wt.max(), a.speed_factor * a.w_max, a.speed_window_ms))

    # the path: corners, rotation, fingers, from the true flange (start = its pose at RUN)
    f0 = None
    if run.finger_truth is not None:
        f0 = run.finger_truth[np.searchsorted(run.t_truth, 0.0).clip(0, len(run.t_truth) - 1)]
    _, wps = expected(events, mp, f0, (a.finger_min, a.finger_max))
    i0 = int(np.searchsorted(run.t_truth, 0.0).clip(0, len(run.t_truth) - 1))
    p0, R0 = run.p_truth[i0], run.R_truth[i0]
    corner_tol = a.corner_tol_mm * 1e-3
    start = i0
    corners = [w for w in wps if w["mode"] == TRANSLATION]
    bad = []
    reached = []
    for k, w in enumerate(corners):
        hit, dmin = first_reach(run.p_truth, p0 + w["p"], corner_tol, start)
        if hit is None:
            bad.append("corner %d (%+.3f %+.3f %+.3f m from the start) never within %g mm (closest %.1f mm)"
                       % (k + 1, *w["p"], a.corner_tol_mm, 1e3 * dmin))
            break
        reached.append(hit)
        start = hit
    c.add("square", len(corners) >= 4 and not bad, "; ".join(bad) if bad else
          "%d corners reached in order" % len(corners) if corners else "the session has no translation")
    end_d = float(np.linalg.norm(run.p_truth[-1] - p0))
    metrics["end_from_start_mm"] = 1e3 * end_d
    c.add("back at the start", end_d <= corner_tol, "true flange ends %.2f mm from its start (bound %g mm)"
          % (1e3 * end_d, a.corner_tol_mm))

    rots = [w for w in wps if w["mode"] == ROTATION]
    start = reached[-1] if reached else i0
    bad = []
    peak = 0.0
    for k, w in enumerate(rots):
        target = w["R"] @ R0
        d = np.array([rot_angle(run.R_truth[i], target) for i in range(start, len(run.t_truth))])
        hit = np.nonzero(d <= tol_rad)[0]
        peak = max(peak, float(np.linalg.norm(rotvec(w["R"]))))
        if len(hit) == 0:
            bad.append("orientation %d (%.3f rad from the start) never within %g deg (closest %.2f deg)"
                       % (k + 1, np.linalg.norm(rotvec(w["R"])), a.tol_deg, math.degrees(d.min())))
            break
        start += int(hit[0])
    ang = np.array([rot_angle(R, R0) for R in run.R_truth])
    metrics["max_rotation_rad"] = float(ang.max())
    c.add("rotation", len(rots) >= 2 and peak >= 0.2 and not bad, "; ".join(bad) if bad else
          "%d orientations reached in order, largest %.3f rad; true flange rotated at most %.3f rad"
          % (len(rots), peak, ang.max()))
    c.add("rotation back", math.degrees(ang[-1]) <= a.tol_deg, "true flange ends %.2f deg from its start "
          "orientation (bound %g deg)" % (math.degrees(ang[-1]), a.tol_deg))

    if run.finger_truth is None:
        c.add("fingers", False, "hostsim's truth has no finger positions")
    else:
        fw = [w for w in wps if w["mode"] == FINGERS]
        start = i0
        bad = []
        for k, w in enumerate(fw):
            d = np.abs(run.finger_truth[start:] - w["finger"]).max(axis=1)
            hit = np.nonzero(d <= a.finger_tol_deg)[0]
            if len(hit) == 0:
                bad.append("finger positions %d (%s deg) never within %g deg (closest %.1f deg)"
                           % (k + 1, " ".join("%.1f" % v for v in w["finger"]), a.finger_tol_deg, d.min()))
                break
            start += int(hit[0])
        rise = float((run.finger_truth[i0:] - f0).max(axis=0).min())
        end = float(np.abs(run.finger_truth[-1] - (fw[-1]["finger"] if fw else f0)).max())
        metrics.update(finger_rise_deg=rise, finger_start_deg=[float(v) for v in f0],
                       finger_end_deg=[float(v) for v in run.finger_truth[-1]])
        c.add("fingers", len(fw) >= 2 and not bad and rise >= a.finger_rise_deg,
              "; ".join(bad) if bad else "%d finger positions reached; every finger closed by %.1f deg at least "
              "(bound %g), ends %.1f deg from the session's last" % (len(fw), rise, a.finger_rise_deg, end))

    # the end
    c.add("final state", run.last_state == STATE_SAFE and run.fault == 0,
          "last JACO_FW_STATUS state %s, fault %s (SAFE is %d)" % (run.last_state, run.fault, STATE_SAFE))
    if a.summary:
        c.add("summary", run.summary_state == "SAFE" and run.summary_fault in (None, "NONE"),
              "jaco-fw's summary: final state %s, fault %s" % (run.summary_state, run.summary_fault))
    if run.p_qref is not None and run.have_ref:
        metrics["max_fk_qref_minus_x_ref_mm"] = 1e3 * float(np.linalg.norm(run.p_qref - run.x_ref, axis=1)[run.ref_ok].max())
    if run.qd_ref_max_deg_s is not None:
        metrics["max_qd_ref_deg_s"] = [float(v) for v in run.qd_ref_max_deg_s]
    metrics["align_offset_ms"] = run.align_offset_ms
    metrics["align_q_err_deg"] = run.align_q_err_deg
    return c, metrics, wps, (p0, R0)


# ------------------------------------------------------------------------------ plot

def plot(run, wps, start, checks, a, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    p0, R0 = start
    ok = run.ref_ok if run.have_ref else np.zeros(len(run.t), bool)
    fig, ax = plt.subplots(4, 2, figsize=(14, 15))
    a0 = ax[0][0]
    if ok.any():
        a0.plot(run.x_ref[ok, 0], run.x_ref[ok, 1], "k--", lw=1.4, label="reference (JACO_FW_TELEOP)")
    a0.plot(run.p_meas[:, 0], run.p_meas[:, 1], "C0", lw=1.0, label="FK of measured q")
    a0.plot(run.p_truth[:, 0], run.p_truth[:, 1], "C1", lw=0.8, alpha=0.8, label="hostsim truth")
    cs = [p0 + w["p"] for w in wps if w["mode"] == TRANSLATION]
    if cs:
        cs = np.array(cs)
        a0.plot(cs[:, 0], cs[:, 1], "rs", mfc="none", ms=9, label="session's corners")
    a0.set_xlabel("x (m)")
    a0.set_ylabel("y (m)")
    a0.set_aspect("equal", adjustable="datalim")
    a0.legend(fontsize=7)
    a0.set_title("flange path, base x-y")
    a1 = ax[0][1]
    if ok.any():
        a1.plot(run.t[ok], run.x_ref[ok, 2], "k--", lw=1.4, label="reference")
    a1.plot(run.t, run.p_meas[:, 2], "C0", lw=1.0, label="FK of measured q")
    a1.plot(run.t_truth, run.p_truth[:, 2], "C1", lw=0.8, label="truth")
    a1.set_ylabel("z (m)")
    a1.set_title("flange height")
    a1.legend(fontsize=7)
    a2 = ax[1][0]
    if ok.any():
        a2.plot(run.t[ok], [math.degrees(rot_angle(R, run.R_ref[np.argmax(ok)])) for R in run.R_ref[ok]], "k--",
                lw=1.4, label="reference")
    a2.plot(run.t, [math.degrees(rot_angle(R, R0)) for R in run.R_meas], "C0", lw=1.0, label="FK of measured q")
    a2.plot(run.t_truth, [math.degrees(rot_angle(R, R0)) for R in run.R_truth], "C1", lw=0.8, label="truth")
    a2.set_ylabel("rotation from the start (deg)")
    a2.legend(fontsize=7)
    a3 = ax[1][1]
    if ok.any():
        a3.plot(run.t[ok], np.linalg.norm(run.v_ref[ok], axis=1), "k--", lw=1.2, label="|v_ref| (m/s)")
        a3.plot(run.t[ok], np.linalg.norm(run.w_ref[ok], axis=1), "g--", lw=1.2, label="|w_ref| (rad/s)")
    tv, vt = speed(run.t_truth, run.p_truth, a.speed_window_ms * 1e-3)
    tw, wt = ang_speed(run.t_truth, run.R_truth, a.speed_window_ms * 1e-3)
    a3.plot(tv, vt, "C1", lw=0.8, label="true flange speed (m/s)")
    a3.plot(tw, wt, "C2", lw=0.8, label="true angular speed (rad/s)")
    a3.axhline(a.speed_factor * a.v_max, color="C1", ls=":", lw=1)
    a3.axhline(a.speed_factor * a.w_max, color="C2", ls=":", lw=1)
    a3.set_title("speeds, bounds %g x (%g m/s, %g rad/s) dotted" % (a.speed_factor, a.v_max, a.w_max))
    a3.legend(fontsize=7)
    a4 = ax[2][0]
    if ok.any():
        a4.step(run.t[ok], run.mode[ok], where="post", color="k")
    a4.set_yticks(range(4))
    a4.set_yticklabels(MODES)
    a4.set_title("mode (Fig 6.4)")
    a5 = ax[2][1]
    if run.finger_truth is not None:
        for k in range(3):
            a5.plot(run.t_truth, run.finger_truth[:, k], "C%d" % k, lw=1.0, label="finger %d truth" % (k + 1))
    if run.finger_cmd is not None:
        for k in range(3):
            a5.plot(run.t, run.finger_cmd[:, k], "C%d--" % k, lw=0.8, label="finger %d command" % (k + 1))
    a5.set_ylabel("finger position (deg)")
    a5.legend(fontsize=7)
    a6 = ax[3][0]
    if ok.any():
        a6.plot(run.t[ok], 1e3 * np.linalg.norm(run.p_meas - run.x_ref, axis=1)[ok], "C0", lw=0.8,
                label="FK of measured q")
        if run.p_truth_at is not None:
            a6.plot(run.t[ok], 1e3 * np.linalg.norm(run.p_truth_at - run.x_ref, axis=1)[ok], "C1", lw=0.8,
                    label="truth")
    a6.axhline(a.tol_mm, color="r", ls=":")
    a6.set_ylabel("position error (mm)")
    a6.legend(fontsize=7)
    a7 = ax[3][1]
    if ok.any():
        idx = np.nonzero(ok)[0]
        a7.plot(run.t[idx], [math.degrees(rot_angle(run.R_meas[i], run.R_ref[i])) for i in idx], "C0", lw=0.8)
    a7.axhline(a.tol_deg, color="r", ls=":")
    a7.set_ylabel("orientation error (deg)")
    for r in ax[1:]:
        for x in r:
            x.set_xlabel("time from RUNNING (s)")
    for r in ax:
        for x in r:
            x.grid(True, alpha=0.3)
    nfail = len(checks.failed())
    fig.suptitle("teleoperation HIL: %s" % ("every check passed" if nfail == 0 else "%d checks FAILED" % nfail))
    fig.tight_layout()
    fig.savefig(path, dpi=80)


# ------------------------------------------------------------------------------ main

def add_limits(ap):
    ap.add_argument("--tol-mm", type=float, default=10.0, help="tracking bound (default 10 mm)")
    ap.add_argument("--tol-deg", type=float, default=3.0, help="tracking bound (default 3 deg)")
    ap.add_argument("--v-max", type=float, default=0.2, help="v_Rm (default 0.2 m/s)")
    ap.add_argument("--w-max", type=float, default=1.0, help="mu_Rm (default 1 rad/s)")
    ap.add_argument("--dead-band", type=float, default=0.05)
    ap.add_argument("--finger-v-max", type=float, default=60.0, help="deg/s at full deflection")
    ap.add_argument("--finger-min", type=float, default=0.0)
    ap.add_argument("--finger-max", type=float, default=120.0)
    ap.add_argument("--speed-factor", type=float, default=1.1)
    ap.add_argument("--speed-window-ms", type=float, default=20.0)
    ap.add_argument("--corner-tol-mm", type=float, default=10.0)
    ap.add_argument("--finger-tol-deg", type=float, default=10.0)
    ap.add_argument("--finger-rise-deg", type=float, default=30.0)


class Usage(Exception):
    pass


class Parser(argparse.ArgumentParser):
    def error(self, message):
        raise Usage(message)


def main(argv=None):
    ap = Parser(prog="check_teleop_hil.py", description=__doc__.split("\n\n")[0],
                epilog="Exit: 0 every check passed, 1 a check failed, 2 usage or input error.")
    ap.add_argument("--fw-log", required=True)
    ap.add_argument("--truth-log", required=True)
    ap.add_argument("--session", required=True)
    ap.add_argument("--summary", default=None, help="jaco-fw's stdout (its summary)")
    ap.add_argument("--out-dir", default=None, help="where teleop_hil.png goes (default: no PNG)")
    ap.add_argument("--metrics", default=None, help="write the measured numbers here (JSON)")
    ap.add_argument("--jaco-model", default=None)
    ap.add_argument("--lcmtypes", default=None)
    add_limits(ap)
    try:
        a = ap.parse_args(argv)
        for name in ("tol_mm", "tol_deg", "v_max", "w_max", "finger_v_max", "speed_factor", "speed_window_ms",
                     "corner_tol_mm", "finger_tol_deg"):
            v = getattr(a, name)
            if not (math.isfinite(v) and v > 0):
                raise Usage("--%s: must be a number > 0" % name.replace("_", "-"))
        if not (0 <= a.dead_band < 1):
            raise Usage("--dead-band: must be in [0, 1)")
        for f in (a.fw_log, a.truth_log) + ((a.summary,) if a.summary else ()):
            if not os.path.isfile(f):
                raise InputError("%s: no such file" % f)
        if a.out_dir is not None and not os.path.isdir(a.out_dir):
            raise InputError("%s: not a directory (--out-dir)" % a.out_dir)
        if a.metrics is not None and not os.path.isdir(os.path.dirname(os.path.abspath(a.metrics))):
            raise InputError("%s: its directory does not exist (--metrics)" % a.metrics)
        events = fake_spacenavd.parse_session(a.session)
        run = load(a)
    except Usage as e:
        print("check_teleop_hil: %s (see --help)" % e, file=sys.stderr)
        return 2
    except (InputError, fake_spacenavd.SessionError) as e:
        print("check_teleop_hil: %s" % e, file=sys.stderr)
        return 2
    return report(run, events, a)


def report(run, events, a):
    checks, metrics, wps, start = evaluate(run, events, a)
    for name, ok, detail in checks.results:
        print("%s %s: %s" % ("ok  " if ok else "FAIL", name, detail))
        if not ok:
            print("FAIL %s: %s" % (name, detail), file=sys.stderr)
    metrics["failed"] = [r[0] for r in checks.failed()]
    if a.metrics:
        with open(a.metrics, "w") as f:
            json.dump(metrics, f, indent=1)
    if a.out_dir:
        png = os.path.join(a.out_dir, "teleop_hil.png")
        plot(run, wps, start, checks, a, png)
        print("check_teleop_hil: wrote %s" % png)
    return 1 if checks.failed() else 0


if __name__ == "__main__":
    sys.exit(main())
