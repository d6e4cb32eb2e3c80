#!/usr/bin/env python3
"""lcmlog_edit: writes a changed copy of an LCM log, for the log tools' tests.

  lcmlog_edit.py IN OUT --drop-every N [--channel CH ...]   every Nth message of the
                        channels (default all) left out: a log that lost cycles
  lcmlog_edit.py IN OUT --truth-offset-deg D                jaco.sim_truth_t with D degrees
                        added to every q_dh_rad: a truth that is not the run's
  lcmlog_edit.py IN OUT --truth-shift-cycles K              jaco.sim_truth_t with K added to
                        its cycle counter: a truth of another time

Uses the lcm python EventLog API; --lcmtypes DIR holds the generated package 'jaco'.
Exit codes: 0 written, 2 bad input.
"""
import argparse
import math
import os
import sys


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("inp")
    ap.add_argument("out")
    ap.add_argument("--drop-every", type=int, default=0)
    ap.add_argument("--channel", action="append", default=[])
    ap.add_argument("--truth-offset-deg", type=float, default=0.0)
    ap.add_argument("--truth-shift-cycles", type=int, default=0)
    ap.add_argument("--lcmtypes", default=None)
    a = ap.parse_args(argv)
    if a.drop_every < 0 or a.drop_every == 1:
        ap.error("--drop-every needs N >= 2")
    if not os.path.isfile(a.inp):
        ap.error("%s: no such file" % a.inp)
    if a.lcmtypes:
        sys.path.insert(0, a.lcmtypes)
    import lcm
    from jaco import sim_truth_t
    src = lcm.EventLog(a.inp, "r")
    dst = lcm.EventLog(a.out, "w", overwrite=True)
    seen = dropped = 0
    for ev in src:
        data = ev.data
        if a.drop_every and (not a.channel or ev.channel in a.channel):
            seen += 1
            if seen % a.drop_every == 0:
                dropped += 1
                continue
        if (a.truth_offset_deg or a.truth_shift_cycles) and ev.channel == "JACO_SIM_TRUTH":
            m = sim_truth_t.decode(data)
            m.q_dh_rad = [q + math.radians(a.truth_offset_deg) for q in m.q_dh_rad]
            m.cycles += a.truth_shift_cycles
            m.utime += a.truth_shift_cycles * 2000
            data = m.encode()
        dst.write_event(ev.timestamp, ev.channel, data)
    dst.close()
    print("lcmlog_edit: wrote %s (%d messages dropped)" % (a.out, dropped))
    return 0


if __name__ == "__main__":
    sys.exit(main())
