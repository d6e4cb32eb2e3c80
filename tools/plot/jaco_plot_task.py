#!/usr/bin/env python3
"""jaco-plot-task: task-space plots and metrics of a jaco-fw LCM log (like thesis Figs 5.1-5.5).

Reads JACO_FW_JOINTS (jaco.fw_joint_state_t) and JACO_FW_STATUS (jaco.fw_status_t)
of the RUNNING cycles, computes the flange pose of the measured q and of the
reference q_ref with the project's own model (jaco-model, one process for the
whole log: FK is not re-implemented here), and writes
  PREFIX_task.png   x, y, z (m) and the XYZ Euler angles of eq 4.4 (rad), reference
                    against measured, over time (the layout of Figs 5.1-5.3, 5.5)
  PREFIX_error.png  position error |p_ref - p| (mm), orientation error angle (deg),
                    commanded torques (Nm)
and, with --metrics FILE, a JSON object: RMS / max / final position error (mm) and
orientation error (deg), peak |tau_cmd| per joint (Nm), deadline misses, fault.

The reference pose is FK(q_ref) by default: for the task trajectories q_ref is the
inverse kinematics of the task path solved at start (docs/controllers.md), equal to
the path wherever it is reachable (least squares where it grazes a singularity or
leaves the reach). --task-ref cubic|quintic uses the task path itself instead: eq 5.1
on [p; XYZ Euler] from X_0 = FK(first RUNNING q) to X_f (default eq 5.2) in --tf s,
as the task_cubic / task_quintic trajectories with start_from_fk compute it.

  jaco-plot-task LOG -o PREFIX [--metrics M.json] [--title T] [--jaco-model BIN]
                [--period-ms 2] [--lcmtypes DIR] [--task-ref cubic|quintic]
                [--tf 16] [--xf X,Y,Z,A,B,C]

Installed as build*/bin/jaco-plot-task, which runs it with the project's venv python
(.venv/bin/python: matplotlib + PyPI lcm); the generated types are found in
build*/lcmgen/python, jaco-model next to it in build*/bin.

Exit codes: 0 written; 1 jaco-model failed or an output could not be written; 2 bad input
(usage, a missing or unreadable log, no RUNNING JACO_FW_JOINTS messages, an output
directory that does not exist or is not writable: checked before anything is computed).
"""
import argparse
import json
import math
import os
import shutil
import subprocess
import sys

STATE_RUNNING = 4
PROG = "jaco-plot-task"


def fail(msg, code=2):
    print("%s: %s" % (PROG, msg), file=sys.stderr)
    sys.exit(code)


def check_output(path, what):
    """The directory path is written into exists and is writable (before any work)."""
    d = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(d):
        fail("%s %s: directory %s does not exist" % (what, path, d))
    if not os.access(d, os.W_OK):
        fail("%s %s: directory %s is not writable" % (what, path, d))
    if os.path.isdir(path):
        fail("%s %s is a directory" % (what, path))


def find_types(explicit):
    here = os.path.dirname(os.path.abspath(__file__))
    cands = ([explicit] if explicit else []) + [
        "@JACO_LCMGEN_PYTHON@",
        os.path.join(here, "..", "lcmgen", "python"),
        os.path.join(here, "..", "..", "build", "lcmgen", "python")]
    for c in cands:
        if c and not c.startswith("@") and os.path.isfile(os.path.join(c, "jaco", "fw_joint_state_t.py")):
            sys.path.insert(0, c)
            return
    fail("cannot find the generated LCM types (jaco/fw_joint_state_t.py); build the tree or pass --lcmtypes DIR")


def find_model(explicit):
    here = os.path.dirname(os.path.abspath(__file__))
    cands = ([explicit] if explicit else []) + [
        os.path.join(here, "jaco-model"),
        os.path.join(here, "..", "..", "build", "bin", "jaco-model"),
        shutil.which("jaco-model") or ""]
    for c in cands:
        if c and os.path.isfile(c) and os.access(c, os.X_OK):
            return c
    fail("cannot find jaco-model (build it or pass --jaco-model BIN)")


def fk_all(model_bin, qs):
    """Flange poses (p, R row-major) of a list of DH joint vectors, via jaco-model."""
    inp = "".join(json.dumps({"q": list(q)}) + "\n" for q in qs)
    r = subprocess.run([model_bin], input=inp, capture_output=True, text=True)
    if r.returncode != 0:
        fail("jaco-model failed: %s" % r.stderr.strip()[:400], 1)
    out = []
    for line in r.stdout.splitlines():
        if not line.strip():
            continue
        T = json.loads(line)["T"]
        out.append(((T[3], T[7], T[11]), (T[0], T[1], T[2], T[4], T[5], T[6], T[8], T[9], T[10])))
    if len(out) != len(qs):
        fail("jaco-model answered %d of %d poses" % (len(out), len(qs)), 1)
    return out


def euler_xyz(R):
    """Inverse of eq 4.4, R = Rx(a) Ry(b) Rz(c): b = asin(R13), a = atan2(-R23, R33), c = atan2(-R12, R11)."""
    b = math.asin(max(-1.0, min(1.0, R[2])))
    return (math.atan2(-R[5], R[8]), b, math.atan2(-R[1], R[0]))


def rot_angle(Ra, Rb):
    tr = sum(Ra[3 * k + i] * Rb[3 * k + i] for i in range(3) for k in range(3))
    return math.acos(max(-1.0, min(1.0, 0.5 * (tr - 1.0))))


XF_EQ52 = (0.312452, -0.407218, 0.706502, 2.44364, 0.0715527, 0.637327)


def euler_to_R(a, b, c):
    """Eq 4.4: Rx(a) Ry(b) Rz(c), row-major."""
    sa, ca, sb, cb, sc, cc = math.sin(a), math.cos(a), math.sin(b), math.cos(b), math.sin(c), math.cos(c)
    return (cb * cc, -cb * sc, sb,
            sa * sb * cc + ca * sc, -sa * sb * sc + ca * cc, -sa * cb,
            -ca * sb * cc + sa * sc, ca * sb * sc + sa * cc, ca * cb)


def wrap_pi(x):
    while x > math.pi:
        x -= 2 * math.pi
    while x <= -math.pi:
        x += 2 * math.pi
    return x


def task_path(kind, p0, R0, xf, tf, times):
    """Eq 5.1 (cubic) or the quintic scaling on [p; Euler], X_0 from the first pose."""
    e0 = euler_xyz(R0)
    x0 = list(p0) + list(e0)
    d = [xf[i] - x0[i] for i in range(3)] + [wrap_pi(xf[i] - x0[i]) for i in range(3, 6)]
    out = []
    for t in times:
        u = min(max(t / tf, 0.0), 1.0)
        s = 10 * u ** 3 - 15 * u ** 4 + 6 * u ** 5 if kind == "quintic" else 3 * u * u - 2 * u ** 3
        x = [x0[i] + d[i] * s for i in range(6)]
        out.append((tuple(x[:3]), euler_to_R(*x[3:])))
    return out


def unwrap(v):
    out, off = [], 0.0
    for i, x in enumerate(v):
        if i:
            d = x + off - out[-1]
            if d > math.pi:
                off -= 2 * math.pi
            elif d < -math.pi:
                off += 2 * math.pi
        out.append(x + off)
    return out


def save(fig, path):
    try:
        fig.savefig(path, dpi=90)
    except OSError as e:
        fail("cannot write %s: %s" % (path, e), 1)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], epilog=__doc__.split("\n\n", 1)[1],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("log")
    ap.add_argument("-o", "--output", required=True, help="output prefix (PREFIX_task.png, PREFIX_error.png)")
    ap.add_argument("--metrics", help="write the metrics as JSON here")
    ap.add_argument("--title", default=None)
    ap.add_argument("--period-ms", type=float, default=2.0)
    ap.add_argument("--jaco-model", default=None)
    ap.add_argument("--lcmtypes", default=None)
    ap.add_argument("--task-ref", choices=["cubic", "quintic"], default=None,
                    help="reference = the task path (eq 5.1) instead of FK(q_ref)")
    ap.add_argument("--tf", type=float, default=16.0, help="t_f of the task path, s (default 16)")
    ap.add_argument("--xf", default=None, help="X_f as x,y,z (m),a,b,c (rad) (default eq 5.2)")
    a = ap.parse_args(argv)
    xf = XF_EQ52
    if a.xf:
        try:
            xf = tuple(float(v) for v in a.xf.split(","))
        except ValueError:
            xf = ()
        if len(xf) != 6 or not all(math.isfinite(v) for v in xf):
            fail("--xf needs six numbers x,y,z,a,b,c")
    if not (a.tf > 0 and math.isfinite(a.tf)):
        fail("--tf must be a positive number")
    if not os.path.isfile(a.log):
        fail("%s: no such file" % a.log)
    if not (a.period_ms > 0 and math.isfinite(a.period_ms)):
        fail("--period-ms must be a positive number")
    check_output(a.output + "_task.png", "-o")
    if a.metrics:
        check_output(a.metrics, "--metrics")
    find_types(a.lcmtypes)
    model_bin = find_model(a.jaco_model)
    import lcm
    from jaco import fw_joint_state_t, fw_status_t

    cyc, q, qr, tau = [], [], [], []
    misses, fault, last_state = 0, 0, None
    try:
        events = list(lcm.EventLog(a.log, "r"))
    except (IOError, ValueError) as e:
        fail("%s: not a readable LCM log (%s)" % (a.log, e))
    for ev in events:
        if ev.channel == "JACO_FW_JOINTS":
            m = fw_joint_state_t.decode(ev.data)
            last_state = m.state
            if m.state != STATE_RUNNING:
                continue
            cyc.append(m.cycle)
            q.append(m.q_rad)
            qr.append(m.q_ref_rad)
            tau.append(m.tau_cmd_Nm)
        elif ev.channel == "JACO_FW_STATUS":
            s = fw_status_t.decode(ev.data)
            misses = max(misses, s.deadline_misses)
            if s.fault:
                fault = s.fault
    if not cyc:
        fail("%s holds no RUNNING JACO_FW_JOINTS messages" % a.log)
    t = [(c - cyc[0]) * a.period_ms / 1000.0 for c in cyc]
    poses = fk_all(model_bin, q + qr)
    meas, ref = poses[:len(q)], poses[len(q):]
    if a.task_ref:
        ref = task_path(a.task_ref, meas[0][0], meas[0][1], xf, a.tf, t)

    ep = [1e3 * math.dist(m[0], r[0]) for m, r in zip(meas, ref)]
    eo = [math.degrees(rot_angle(m[1], r[1])) for m, r in zip(meas, ref)]
    peak = [max(abs(x[j]) for x in tau) for j in range(6)]
    metrics = {
        "log": os.path.abspath(a.log), "cycles": len(cyc), "duration_s": t[-1],
        "rms_pos_mm": math.sqrt(sum(e * e for e in ep) / len(ep)), "max_pos_mm": max(ep), "final_pos_mm": ep[-1],
        "rms_ori_deg": math.sqrt(sum(e * e for e in eo) / len(eo)), "max_ori_deg": max(eo), "final_ori_deg": eo[-1],
        "peak_tau_Nm": peak, "deadline_misses": misses, "fault": fault,
        "reference": ("task path (%s, t_f %g s)" % (a.task_ref, a.tf)) if a.task_ref else "FK(q_ref)",
    }
    if a.metrics:
        try:
            with open(a.metrics, "w") as f:
                json.dump(metrics, f, indent=1)
        except OSError as e:
            fail("cannot write %s: %s" % (a.metrics, e), 1)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    title = a.title or os.path.basename(a.log)
    eu_m = [euler_xyz(m[1]) for m in meas]
    eu_r = [euler_xyz(r[1]) for r in ref]
    fig, axes = plt.subplots(2, 3, figsize=(15, 8), sharex=True)
    names = ["x (m)", "y (m)", "z (m)", "alpha (rad)", "beta (rad)", "gamma (rad)"]
    for k in range(6):
        ax = axes[k // 3][k % 3]
        if k < 3:
            yr, ym = [r[0][k] for r in ref], [m[0][k] for m in meas]
        else:
            yr, ym = unwrap([e[k - 3] for e in eu_r]), unwrap([e[k - 3] for e in eu_m])
        ax.plot(t, yr, "k--", lw=1.2, label="reference")
        ax.plot(t, ym, "C0", lw=1.0, label="measured")
        ax.set_ylabel(names[k])
        ax.grid(True, alpha=0.3)
        if k == 0:
            ax.legend(loc="best", fontsize=8)
        if k >= 3:
            ax.set_xlabel("time (s)")
    fig.suptitle("%s: flange pose, XYZ Euler angles (eq 4.4)" % title)
    fig.tight_layout()
    save(fig, a.output + "_task.png")

    fig, axes = plt.subplots(3, 1, figsize=(12, 9), sharex=True)
    axes[0].plot(t, ep, "C3")
    axes[0].set_ylabel("position error (mm)")
    axes[0].text(0.01, 0.95, "RMS %.2f  max %.2f  final %.2f mm" % (metrics["rms_pos_mm"], max(ep), ep[-1]),
                 transform=axes[0].transAxes, va="top", fontsize=9)
    axes[1].plot(t, eo, "C3")
    axes[1].set_ylabel("orientation error (deg)")
    axes[1].text(0.01, 0.95, "RMS %.2f  max %.2f  final %.2f deg" % (metrics["rms_ori_deg"], max(eo), eo[-1]),
                 transform=axes[1].transAxes, va="top", fontsize=9)
    for j in range(6):
        axes[2].plot(t, [x[j] for x in tau], lw=0.8, label="joint %d" % (j + 1))
    axes[2].set_ylabel("tau_cmd (Nm)")
    axes[2].set_xlabel("time (s)")
    axes[2].legend(loc="best", fontsize=7, ncol=6)
    for ax in axes:
        ax.grid(True, alpha=0.3)
    fig.suptitle("%s: errors and torques" % title)
    fig.tight_layout()
    save(fig, a.output + "_error.png")
    print("jaco-plot-task: wrote %s_task.png, %s_error.png (%d cycles, %.2f s); pos RMS %.2f mm, ori RMS %.2f deg"
          % (a.output, a.output, len(cyc), t[-1], metrics["rms_pos_mm"], metrics["rms_ori_deg"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
