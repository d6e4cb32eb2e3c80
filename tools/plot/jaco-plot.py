#!/usr/bin/env python3
"""jaco-plot: plot a jaco-fw telemetry log (LCM log file) as PNG.

Reads JACO_FW_JOINTS (jaco.fw_joint_state_t) and writes one figure with, per
joint, the reference and the measured angle (like thesis Fig 5.4) and below it
the tracking error. Angles are robot degrees (thesis Table 3.4, what the
actuators report); time is cycles x period since the controller took over
(simulated time in lockstep, wall time in realtime).

Gaps: the cycle counter of JACO_FW_JOINTS steps by one from the first start-up step on,
so a jump is cycles the log lost; their count, the cycles lost and the largest gap are
printed and shown in the title, each gap a grey band on the plots.

--truth: jaco-hostsim's ground truth (jaco.sim_truth_t, its --lcm-url log) against what
jaco-fw measured, per joint the true and the measured angle and their difference. Both
logs must be of one lockstep run (JACO_FW_STATUS.time_base 1, simulated time): the
firmware's cycles x period and the simulator's completed cycles differ by the start-up
exchanges that carry no motion command, a constant found as the shift of the truth (in
whole periods) that matches the measured angles best; it is printed and in the title.
  jaco-plot --truth TRUTH.lcmlog LOG -o OUT.png
Every refusal of --truth exits 2 (a missing log, one without its messages, a realtime run,
logs that do not overlap or do not match: --max-rms-deg; OUT's directory missing or not
writable); a failed write exits 1.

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


def fail(msg):
    print("jaco-plot: " + msg, file=sys.stderr)
    sys.exit(2)


def find_gaps(cycles):
    """(after, missing) for every jump of a cycle counter that steps by one."""
    return [(a, b - a - 1) for a, b in zip(cycles, cycles[1:]) if b > a + 1]


def gap_text(gaps, n_msgs, period_ms, cycle0):
    if not gaps:
        return "no gaps"
    lost = sum(g[1] for g in gaps)
    big = max(gaps, key=lambda g: g[1])
    return "%d gaps, %d of %d cycles lost (%.1f %%), largest %d after cycle %d (t %.3f s)" % (
        len(gaps), lost, n_msgs + lost, 100.0 * lost / (n_msgs + lost), big[1], big[0],
        (big[0] - cycle0) * period_ms / 1000.0)


def mark_gaps(axes, gaps, cycle0, period_ms):
    """A grey band over every gap on every axis (time as the plot's)."""
    for a, n in gaps:
        t0, t1 = (a - cycle0) * period_ms / 1000.0, (a + n + 1 - cycle0) * period_ms / 1000.0
        for ax in axes:
            ax.axvspan(t0, t1, color="0.6", alpha=0.35, lw=0)


def read_log(path):
    import lcm
    try:
        return list(lcm.EventLog(path, "r"))
    except (IOError, ValueError) as e:
        fail("%s: not a readable LCM log (%s)" % (path, e))


def truth_main(a):
    """--truth: true (hostsim) against measured (jaco-fw) joint angles, one PNG. Every
    refusal exits 2, before anything is written."""
    for path, what in ((a.truth, "--truth"), (a.log, "LOG")):
        if not os.path.isfile(path):
            fail("%s: no such file (%s)" % (path, what))
    if not (a.period_ms > 0 and math.isfinite(a.period_ms)):
        fail("--period-ms must be a positive number")
    find_types(a.lcmtypes)
    from jaco import fw_joint_state_t, fw_status_t, sim_truth_t
    out = a.output or os.path.splitext(a.log)[0] + "-truth.png"
    out_dir = os.path.dirname(os.path.abspath(out))
    if not os.path.isdir(out_dir) or not os.access(out_dir, os.W_OK):
        fail("%s: directory %s does not exist or is not writable" % (out, out_dir))
    fw_ev, tr_ev = read_log(a.log), read_log(a.truth)
    meas, time_bases = {}, set()
    for ev in fw_ev:
        if ev.channel == "JACO_FW_JOINTS":
            m = fw_joint_state_t.decode(ev.data)
            meas[m.cycle] = (m.state, m.q_rad)
        elif ev.channel == "JACO_FW_STATUS":
            time_bases.add(fw_status_t.decode(ev.data).time_base)
    truth = {}
    for ev in tr_ev:
        if ev.channel == a.truth_channel:
            m = sim_truth_t.decode(ev.data)
            truth[m.cycles] = m.q_dh_rad
    if not meas:
        fail("%s holds no JACO_FW_JOINTS messages%s" % (
            a.log, " (it is a truth log: pass it with --truth)" if any(e.channel == a.truth_channel for e in fw_ev)
            else ""))
    if not truth:
        fail("%s holds no %s messages (a jaco-hostsim --lcm-url log)" % (a.truth, a.truth_channel))
    if time_bases != {1}:
        fail("%s is not a lockstep run (JACO_FW_STATUS.time_base %s, 1 = simulated time): its time "
             "cannot be aligned with the simulator's" % (a.log, sorted(time_bases) or "missing"))
    run = sorted(c for c, (st, _) in meas.items() if st == STATE_RUNNING) or sorted(meas)
    # The shift (whole periods) between the firmware's cycle and the simulator's: the one
    # whose true angles match the measured ones best over the RUNNING cycles.
    best = None
    for shift in range(-a.max_shift, a.max_shift + 1):
        se, n = 0.0, 0
        for c in run[::max(1, len(run) // 400)]:
            q = truth.get(c - shift)
            if q is None:
                continue
            se += sum((q[j] - meas[c][1][j]) ** 2 for j in range(6))
            n += 1
        if n >= max(10, len(run[::max(1, len(run) // 400)]) // 2) and (best is None or se / n < best[0]):
            best = (se / n, shift)
    if best is None:
        fail("%s and %s do not overlap in simulated time (cycles %d..%d against %d..%d)" % (
            a.log, a.truth, min(meas), max(meas), min(truth), max(truth)))
    rms_deg = math.degrees(math.sqrt(best[0] / 6.0))
    if rms_deg > a.max_rms_deg:
        fail("%s does not match %s: the measured angles differ from the truth by %.3f deg RMS at the "
             "best shift (%+d cycles; limit --max-rms-deg %g): logs of different runs?" % (
                 a.truth, a.log, rms_deg, best[1], a.max_rms_deg))
    shift = best[1]
    cyc = [c for c in (sorted(meas) if a.all else run) if c - shift in truth]
    t = [c * a.period_ms / 1000.0 for c in cyc]
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(4, 3, figsize=(15, 11), sharex=True, gridspec_kw={"height_ratios": [2, 1, 2, 1]})
    for j in range(6):
        row, col = (j // 3) * 2, j % 3
        ax, ae = axes[row][col], axes[row + 1][col]
        qt = [robot_deg(j, truth[c - shift][j]) for c in cyc]
        qm = [robot_deg(j, meas[c][1][j]) for c in cyc]
        ax.plot(t, qt, "k--", lw=1.2, label="true (hostsim)")
        ax.plot(t, qm, "C0", lw=1.0, label="measured (jaco-fw)")
        ax.set_title("joint %d" % (j + 1))
        ax.set_ylabel("angle (deg)")
        ax.grid(True, alpha=0.3)
        d = [m - q for m, q in zip(qm, qt)]
        ae.plot(t, d, "C3", lw=0.8)
        ae.set_ylabel("measured - true (deg)")
        ae.grid(True, alpha=0.3)
        ae.text(0.01, 0.95, "RMS %.5f  max %.5f deg" % (math.sqrt(sum(x * x for x in d) / len(d)),
                                                       max(abs(x) for x in d)),
                transform=ae.transAxes, va="top", fontsize=8)
        if j == 0:
            ax.legend(loc="best", fontsize=8)
    for col in range(3):
        axes[3][col].set_xlabel("simulated time (s)")
    fig.suptitle(a.title or "truth %s vs jaco-fw %s (%d cycles, truth shifted %+d cycles)" % (
        os.path.basename(a.truth), os.path.basename(a.log), len(cyc), shift))
    fig.tight_layout()
    try:
        fig.savefig(out, dpi=90)
    except OSError as e:
        print("jaco-plot: cannot write %s: %s" % (out, e), file=sys.stderr)
        return 1
    print("jaco-plot: wrote %s (%d cycles, truth shifted %+d cycles, %.5f deg RMS measured - true)" % (
        out, len(cyc), shift, rms_deg))
    return 0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], epilog=__doc__.split("\n\n", 1)[1],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("log", help="LCM log file written by jaco-fw or lcm-logger")
    ap.add_argument("-o", "--output", help="figure to write, format from its suffix (default: LOG with .png)")
    ap.add_argument("--period-ms", type=float, default=2.0, help="cycle period for the time axis (default 2)")
    ap.add_argument("--all", action="store_true", help="plot every cycle, not only RUNNING")
    ap.add_argument("--title", default=None)
    ap.add_argument("--lcmtypes", default=None, help="directory holding the generated python package 'jaco'")
    add_truth_args(ap)
    a = ap.parse_args(argv)
    if a.truth is not None:
        return truth_main(a)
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
    all_cycles = []
    for ev in log:
        if ev.channel != "JACO_FW_JOINTS":
            continue
        m = fw_joint_state_t.decode(ev.data)
        all_cycles.append(m.cycle)
        if not a.all and m.state != STATE_RUNNING:
            continue
        cyc.append(m.cycle)
        for j in range(6):
            ref[j].append(robot_deg(j, m.q_ref_rad[j]))
            meas[j].append(robot_deg(j, m.q_rad[j]))
    if not cyc:
        sys.exit("jaco-plot: %s holds no %sJACO_FW_JOINTS messages" % (a.log, "" if a.all else "RUNNING "))
    t = [(c - cyc[0]) * a.period_ms / 1000.0 for c in cyc]
    gaps = find_gaps(all_cycles)
    gaps_line = gap_text(gaps, len(all_cycles), a.period_ms, cyc[0])
    print("jaco-plot: telemetry gaps: %s" % gaps_line)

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
    mark_gaps([ax for row in axes for ax in row], gaps, cyc[0], a.period_ms)
    title = a.title or "jaco-fw: %s (%d cycles)" % (os.path.basename(a.log), len(cyc))
    fig.suptitle(title + ("\nLOSSY LOG: " + gaps_line if gaps else ""), color="C3" if gaps else "k")
    fig.tight_layout()
    # The format given: matplotlib would otherwise append ".png" to a name without a suffix.
    fig.savefig(out, dpi=90, format=out_format)
    print("jaco-plot: wrote %s (%d cycles, %.2f s)" % (out, len(cyc), t[-1]))
    return 0


def add_truth_args(ap):
    ap.add_argument("--truth", default=None, metavar="TRUTH.lcmlog",
                    help="jaco-hostsim's truth log: plot true against measured angles instead")
    ap.add_argument("--truth-channel", default="JACO_SIM_TRUTH", help="its channel (default JACO_SIM_TRUTH)")
    ap.add_argument("--max-shift", type=int, default=1000,
                    help="--truth: largest shift searched, cycles (default 1000)")
    ap.add_argument("--max-rms-deg", type=float, default=1.0,
                    help="--truth: refuse logs whose best match differs more, deg RMS (default 1)")


if __name__ == "__main__":
    sys.exit(main())
