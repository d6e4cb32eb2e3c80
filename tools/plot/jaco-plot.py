#!/usr/bin/env python3
"""jaco-plot: plot a jaco-fw telemetry log (LCM log file) as PNG.

Reads JACO_FW_JOINTS (jaco.fw_joint_state_t) and writes one figure with, per
joint, the reference and the measured angle (like thesis Fig 5.4) and below it
the tracking error. Angles are robot degrees (thesis Table 3.4, what the
actuators report); time is cycles x period since the controller took over
(simulated time in lockstep, wall time in realtime).

  jaco-plot LOG [-o OUT.png] [--period-ms 2] [--all] [--title TEXT]

Record a log with jaco-fw --lcm-url 'file:///tmp/run.lcmlog?mode=w', or with
lcm-logger on a live udpm:// bus.

OUT's suffix picks the format (png, pdf, svg, ... what matplotlib writes); a
name without one gets a PNG under exactly that name. OUT is checked before the
log is read: a directory, a missing parent, a path that cannot be written or an
unknown suffix exits 2.

Exit codes: 0 written (the path printed), 1 the log unreadable or without
messages to plot, 2 bad usage or output path.
"""
import argparse
import math
import os
import sys

# Table 3.4: q_dh = s * robot + o (deg), so robot = s * (q_dh - o).
DH_SIGN = (-1, 1, 1, 1, 1, 1)
DH_OFFSET_DEG = (0.0, -90.0, 90.0, 0.0, -180.0, 90.0)
STATE_RUNNING = 4


def find_types(explicit):
    """Make the generated python LCM types importable (build*/lcmgen/python)."""
    cands = [explicit] if explicit else []
    here = os.path.dirname(os.path.abspath(__file__))
    cands += ["@JACO_LCMGEN_PYTHON@",
              os.path.join(here, "..", "lcmgen", "python"),
              os.path.join(here, "..", "..", "build", "lcmgen", "python")]
    for c in cands:
        if c and not c.startswith("@") and os.path.isfile(os.path.join(c, "jaco", "fw_joint_state_t.py")):
            sys.path.insert(0, c)
            return
    sys.exit("jaco-plot: cannot find the generated LCM types (jaco/fw_joint_state_t.py); "
             "build the tree or pass --lcmtypes DIR")


def usage_error(msg):
    sys.stderr.write("jaco-plot: %s\n" % msg)
    sys.exit(2)


def check_output(out):
    """The format for OUT, once OUT is known writable; exits 2 otherwise."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    if os.path.isdir(out):
        usage_error("%s: is a directory (-o wants a file, e.g. %s)" % (out, os.path.join(out, "tracking.png")))
    ext = os.path.splitext(out)[1][1:].lower()
    fmt = ext or "png"
    known = FigureCanvasAgg.get_supported_filetypes()
    if fmt not in known:
        usage_error("%s: cannot write '.%s' (one of: %s)" % (out, ext, ", ".join(sorted(known))))
    parent = os.path.dirname(out) or "."
    if not os.path.isdir(parent):
        usage_error("%s: %s is not a directory" % (out, parent) if os.path.exists(parent)
                    else "%s: no directory %s" % (out, parent))
    existed = os.path.lexists(out)
    try:
        # Opened as the figure will be (append: an existing file is not touched yet).
        with open(out, "ab"):
            pass
    except OSError as e:
        usage_error("%s: cannot write: %s" % (out, e.strerror or e))
    if not existed:
        os.unlink(out)
    return fmt


def robot_deg(j, q_rad):
    return DH_SIGN[j] * (math.degrees(q_rad) - DH_OFFSET_DEG[j])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("log", help="LCM log file written by jaco-fw or lcm-logger")
    ap.add_argument("-o", "--output", help="figure to write, format from its suffix (default: LOG with .png)")
    ap.add_argument("--period-ms", type=float, default=2.0, help="cycle period for the time axis (default 2)")
    ap.add_argument("--all", action="store_true", help="plot every cycle, not only RUNNING")
    ap.add_argument("--title", default=None)
    ap.add_argument("--lcmtypes", default=None, help="directory holding the generated python package 'jaco'")
    a = ap.parse_args(argv)
    if not os.path.isfile(a.log):
        sys.exit("jaco-plot: %s: no such file" % a.log)
    if not (a.period_ms > 0 and math.isfinite(a.period_ms)):
        usage_error("--period-ms must be a positive number")
    import matplotlib
    matplotlib.use("Agg")
    out = a.output or os.path.splitext(a.log)[0] + ".png"
    out_format = check_output(out)
    find_types(a.lcmtypes)
    import lcm
    from jaco import fw_joint_state_t
    import matplotlib.pyplot as plt

    cyc, ref, meas = [], [[] for _ in range(6)], [[] for _ in range(6)]
    try:
        log = lcm.EventLog(a.log, "r")
    except IOError as e:
        sys.exit("jaco-plot: %s: %s" % (a.log, e))
    for ev in log:
        if ev.channel != "JACO_FW_JOINTS":
            continue
        m = fw_joint_state_t.decode(ev.data)
        if not a.all and m.state != STATE_RUNNING:
            continue
        cyc.append(m.cycle)
        for j in range(6):
            ref[j].append(robot_deg(j, m.q_ref_rad[j]))
            meas[j].append(robot_deg(j, m.q_rad[j]))
    if not cyc:
        sys.exit("jaco-plot: %s holds no %sJACO_FW_JOINTS messages" % (a.log, "" if a.all else "RUNNING "))
    t = [(c - cyc[0]) * a.period_ms / 1000.0 for c in cyc]

    fig, axes = plt.subplots(4, 3, figsize=(15, 11), sharex=True,
                             gridspec_kw={"height_ratios": [2, 1, 2, 1]})
    for j in range(6):
        row, col = (j // 3) * 2, j % 3
        ax, ae = axes[row][col], axes[row + 1][col]
        ax.plot(t, ref[j], "k--", lw=1.2, label="reference")
        ax.plot(t, meas[j], "C0", lw=1.0, label="measured")
        ax.set_title("joint %d" % (j + 1))
        ax.set_ylabel("angle (deg)")
        ax.grid(True, alpha=0.3)
        err = [r - q for r, q in zip(ref[j], meas[j])]
        rms = math.sqrt(sum(e * e for e in err) / len(err))
        ae.plot(t, err, "C3", lw=0.8)
        ae.set_ylabel("error (deg)")
        ae.grid(True, alpha=0.3)
        ae.text(0.01, 0.95, "RMS %.4f  max %.4f deg" % (rms, max(abs(e) for e in err)),
                transform=ae.transAxes, va="top", fontsize=8)
        if j == 0:
            ax.legend(loc="best", fontsize=8)
    for col in range(3):
        axes[3][col].set_xlabel("time (s)")
    fig.suptitle(a.title or "jaco-fw: %s (%d cycles)" % (os.path.basename(a.log), len(cyc)))
    fig.tight_layout()
    # The format given: matplotlib would otherwise append ".png" to a name without a suffix.
    fig.savefig(out, dpi=90, format=out_format)
    print("jaco-plot: wrote %s (%d cycles, %.2f s)" % (out, len(cyc), t[-1]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
