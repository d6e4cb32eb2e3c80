#!/usr/bin/env python3
"""jaco-fw-summary: the run summary, recomputed from a jaco-fw LCM log.

Prints the supervisor transitions (JACO_FW_EVENT), the tracking error per
joint over the RUNNING cycles (JACO_FW_JOINTS), cycle period and compute time
quantiles and the bus counters (JACO_FW_STATUS), as jaco-fw prints them at the
end of a run. Useful for logs recorded with lcm-logger from a live arm.

  jaco-fw-summary LOG [--lcmtypes DIR]
"""
import argparse
import math
import os
import sys

STATE_RUNNING = 4


def find_types(explicit):
    here = os.path.dirname(os.path.abspath(__file__))
    for c in ([explicit] if explicit else []) + ["@JACO_LCMGEN_PYTHON@",
                                                 os.path.join(here, "..", "lcmgen", "python"),
                                                 os.path.join(here, "..", "..", "build", "lcmgen", "python")]:
        if c and not c.startswith("@") and os.path.isfile(os.path.join(c, "jaco", "fw_status_t.py")):
            sys.path.insert(0, c)
            return
    sys.exit("jaco-fw-summary: cannot find the generated LCM types; pass --lcmtypes DIR")


def quantile(sorted_v, q):
    """Nearest-rank quantile (the value at rank ceil(q n)), like jaco-fw."""
    if not sorted_v:
        return float("nan")
    k = max(1, int(math.ceil(q * len(sorted_v))))
    return sorted_v[k - 1]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("log")
    ap.add_argument("--lcmtypes", default=None)
    a = ap.parse_args(argv)
    if not os.path.isfile(a.log):
        sys.exit("jaco-fw-summary: %s: no such file" % a.log)
    find_types(a.lcmtypes)
    import lcm
    from jaco import fw_event_t, fw_joint_state_t, fw_status_t

    sq = [0.0] * 6
    mx = [0.0] * 6
    n_run = 0
    periods, computes = [], []
    last = None
    events = []
    for ev in lcm.EventLog(a.log, "r"):
        if ev.channel == "JACO_FW_JOINTS":
            m = fw_joint_state_t.decode(ev.data)
            if m.state != STATE_RUNNING:
                continue
            n_run += 1
            for j in range(6):
                e = math.degrees(m.q_ref_rad[j] - m.q_rad[j])
                sq[j] += e * e
                mx[j] = max(mx[j], abs(e))
        elif ev.channel == "JACO_FW_STATUS":
            m = fw_status_t.decode(ev.data)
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
        sys.exit("jaco-fw-summary: %s holds no JACO_FW_STATUS messages" % a.log)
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
    print("telemetry drops        %d" % last.telemetry_drops)
    print("last state             %d, fault %d" % (last.state, last.fault))
    return 0


if __name__ == "__main__":
    sys.exit(main())
