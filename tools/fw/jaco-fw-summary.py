#!/usr/bin/env python3
"""jaco-fw-summary: the run summary, recomputed from a jaco-fw LCM log.

Prints the supervisor transitions (JACO_FW_EVENT), the tracking error per
joint over the RUNNING cycles (JACO_FW_JOINTS), cycle period and compute time
quantiles and the bus counters (JACO_FW_STATUS), and for --trajectory teleop the
time per mode, the limited cycles and the largest reference speeds
(JACO_FW_TELEOP), as jaco-fw prints them at the end of a run. Useful for logs recorded with lcm-logger from a live arm.

It also checks that the log is complete: every JACO_FW_JOINTS and JACO_FW_STATUS message
carries the runtime's cycle counter, which steps by one from the first start-up step on, so a
jump is cycles the log lost (a logger that fell behind, a lossy network, the firmware's own
ring: telemetry_drops). The "telemetry gaps" line counts them: the gaps, the cycles lost,
the largest gap and where it is.

  jaco-fw-summary LOG [--lcmtypes DIR] [--period-ms MS]

Exit codes: 0 the summary of a complete log; 2 bad input (usage, no such file, not an LCM
log, no JACO_FW_STATUS messages); 3 the summary of a lossy log (cycle gaps in JOINTS or
STATUS, or telemetry drops counted by jaco-fw).
"""
import argparse
import math
import os
import sys

EXIT_OK, EXIT_USAGE, EXIT_LOSSY = 0, 2, 3

STATE_RUNNING = 4
TP_MODES = ("FREE", "TRANSLATION", "ROTATION", "FINGERS")
# JC_TP_F_* of jaco/teleop.h, in the order jaco-fw prints them.
TP_FLAGS = (("stale", 0x01), ("dead band", 0x02), ("accel", 0x04), ("box", 0x08), ("margin", 0x10),
            ("saturated", 0x20), ("finger limit", 0x40), ("lag", 0x80), ("joint speed", 0x100))


def find_types(explicit):
    here = os.path.dirname(os.path.abspath(__file__))
    for c in ([explicit] if explicit else []) + ["@JACO_LCMGEN_PYTHON@",
                                                 os.path.join(here, "..", "lcmgen", "python"),
                                                 os.path.join(here, "..", "..", "build", "lcmgen", "python")]:
        if c and not c.startswith("@") and os.path.isfile(os.path.join(c, "jaco", "fw_status_t.py")):
            sys.path.insert(0, c)
            return
    fail("cannot find the generated LCM types; pass --lcmtypes DIR")


def fail(msg):
    print("jaco-fw-summary: " + msg, file=sys.stderr)
    sys.exit(EXIT_USAGE)


class CycleGaps:
    """Jumps of a cycle counter that should step by one: gaps, cycles lost, the largest."""

    def __init__(self):
        self.first = self.last = None
        self.n = 0          # messages seen
        self.gaps = 0
        self.lost = 0
        self.largest = 0
        self.largest_after = None   # the cycle before the largest gap

    def add(self, cycle):
        if self.last is not None and cycle > self.last + 1:
            missing = cycle - self.last - 1
            self.gaps += 1
            self.lost += missing
            if missing > self.largest:
                self.largest, self.largest_after = missing, self.last
        if self.first is None:
            self.first = cycle
        if self.last is None or cycle > self.last:
            self.last = cycle
        self.n += 1

    def text(self, period_ms):
        if self.n == 0:
            return "no messages"
        if not self.gaps:
            return "none (%d messages, cycles %d..%d)" % (self.n, self.first, self.last)
        span = self.n + self.lost
        return "%d gaps, %d of %d cycles lost (%.1f %%), largest %d cycles after cycle %d (t %.3f s)" % (
            self.gaps, self.lost, span, 100.0 * self.lost / span, self.largest, self.largest_after,
            (self.largest_after - self.first) * period_ms * 1e-3)


def quantile(sorted_v, q):
    """Nearest-rank quantile (the value at rank ceil(q n)), like jaco-fw."""
    if not sorted_v:
        return float("nan")
    k = max(1, int(math.ceil(q * len(sorted_v))))
    return sorted_v[k - 1]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], epilog=__doc__.split("\n\n", 1)[1],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("log")
    ap.add_argument("--lcmtypes", default=None)
    ap.add_argument("--period-ms", type=float, default=2.0,
                    help="the run's [run] period_ms, for the time per teleop mode (default 2)")
    a = ap.parse_args(argv)
    if not (a.period_ms > 0.0 and math.isfinite(a.period_ms)):
        fail("--period-ms must be a positive number of milliseconds")
    if not os.path.isfile(a.log):
        fail("%s: no such file" % a.log)
    find_types(a.lcmtypes)
    import lcm
    from jaco import fw_event_t, fw_joint_state_t, fw_status_t, fw_teleop_t

    sq = [0.0] * 6
    mx = [0.0] * 6
    n_run = 0
    periods, computes = [], []
    last = None
    events = []
    tp_n, tp_mode_n, tp_trans = 0, [0] * 4, 0
    tp_flag_n = [0] * len(TP_FLAGS)
    tp_mode, tp_period_s = None, None
    v_max = w_max = 0.0
    gaps = {"JACO_FW_JOINTS": CycleGaps(), "JACO_FW_STATUS": CycleGaps()}
    try:
        log = lcm.EventLog(a.log, "r")
        events_in = list(log)
    except (IOError, ValueError) as e:
        fail("%s: not a readable LCM log (%s)" % (a.log, e))
    for ev in events_in:
        if ev.channel == "JACO_FW_TELEOP":
            m = fw_teleop_t.decode(ev.data)
            mode = m.mode if 0 <= m.mode < 4 else 0
            if tp_mode is not None and mode != tp_mode:
                tp_trans += 1
            tp_mode = mode
            tp_n += 1
            tp_mode_n[mode] += 1
            for i, (_, bit) in enumerate(TP_FLAGS):
                tp_flag_n[i] += 1 if (m.flags & 0xFFFF) & bit else 0
            v_max = max(v_max, math.sqrt(sum(x * x for x in m.v_ref_m_s)))
            w_max = max(w_max, math.sqrt(sum(x * x for x in m.w_ref_rad_s)))
            continue
        if ev.channel == "JACO_FW_JOINTS":
            m = fw_joint_state_t.decode(ev.data)
            gaps[ev.channel].add(m.cycle)
            if m.state != STATE_RUNNING:
                continue
            n_run += 1
            for j in range(6):
                e = math.degrees(m.q_ref_rad[j] - m.q_rad[j])
                sq[j] += e * e
                mx[j] = max(mx[j], abs(e))
        elif ev.channel == "JACO_FW_STATUS":
            m = fw_status_t.decode(ev.data)
            gaps[ev.channel].add(m.cycle)
            last = m
            if m.state == STATE_RUNNING:
                if m.period_ns > 0:
                    periods.append(m.period_ns / 1e3)
                computes.append(m.compute_ns / 1e3)
        elif ev.channel == "JACO_FW_EVENT":
            m = fw_event_t.decode(ev.data)
            joint = "" if m.joint < 0 else ", joint %d" % (m.joint + 1)
            events.append("cycle %d: %s -> %s (%s%s)" % (m.cycle, m.from_name, m.to_name, m.reason_name, joint))
    if last is None:
        fail("%s holds no JACO_FW_STATUS messages" % a.log)
    print("transitions:")
    for e in events:
        print("  " + e)
    print("tracking error over %d RUNNING cycles (q_ref - q, deg):" % n_run)
    print("  joint        RMS        max")
    for j in range(6):
        rms = math.sqrt(sq[j] / n_run) if n_run else 0.0
        print("  %d      %9.4f  %9.4f" % (j + 1, rms, mx[j]))
    for name, v in (("cycle period", periods), ("compute", computes)):
        v.sort()
        if v:
            print("%-22s p50 %8.1f  p99 %8.1f  p99.9 %8.1f  max %8.1f us  (n=%d)" % (
                name, quantile(v, 0.5), quantile(v, 0.99), quantile(v, 0.999), v[-1], len(v)))
    print("deadline misses        %d" % last.deadline_misses)
    print("bus totals             missing %d, late %d, corrupt %d, errors %d" % (
        last.missing_total, last.late_total, last.corrupt_total, last.error_total))
    print("reply bookkeeping      duplicates %d, conflicts %d, stale %d" % (
        last.duplicate_total, last.conflict_total, last.stale_total))
    if tp_n:
        tp_period_s = a.period_ms * 1e-3
        print("teleop modes           %d cycles: %s; transitions %d" % (
            tp_n, " ".join("%s %.3f s" % (TP_MODES[k], tp_mode_n[k] * tp_period_s) for k in range(4)), tp_trans))
        print("teleop limited cycles  " + ", ".join("%s %d" % (name, tp_flag_n[i])
                                                   for i, (name, _) in enumerate(TP_FLAGS)))
        print("teleop reference max   |v| %.4f m/s, |w| %.4f rad/s" % (v_max, w_max))
    print("telemetry drops        %d" % last.telemetry_drops)
    print("telemetry gaps JOINTS  %s" % gaps["JACO_FW_JOINTS"].text(a.period_ms))
    print("telemetry gaps STATUS  %s" % gaps["JACO_FW_STATUS"].text(a.period_ms))
    print("last state             %d, fault %d" % (last.state, last.fault))
    lost = gaps["JACO_FW_JOINTS"].lost + gaps["JACO_FW_STATUS"].lost
    if lost or last.telemetry_drops:
        print("LOSSY LOG              %d cycles missing from the log, %d dropped by jaco-fw: the figures "
              "above are over what is left" % (lost, last.telemetry_drops))
        return EXIT_LOSSY
    return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
