#!/usr/bin/env python3
"""jaco-log-retime: a copy of a jaco-fw or jaco-hostsim LCM log replayed on utime's clock.

LCM's file:// provider stamps every event with the wall clock when it was written, and
lcm-logplayer paces a replay by those stamps. A lockstep run writes its 16 s of simulated
time in a few seconds of wall time, so its log replays far too fast. This writes OUT with
each event's stamp moved to the message's own utime (simulated time in lockstep, see
JACO_FW_STATUS.time_base), keeping the first event's stamp as the origin, so
`lcm-logplayer OUT` replays at the rate the arm lived the run. The messages themselves are
copied byte for byte; events of other channels keep their place (stamped as the message
before them).

  jaco-log-retime IN.lcmlog OUT.lcmlog [--lcmtypes DIR] [--force]

Channels read for utime: JACO_FW_JOINTS, JACO_FW_STATUS, JACO_FW_EVENT, JACO_FW_TELEOP,
JACO_SIM_TRUTH. Exit codes: 0 written; 1 OUT could not be written; 2 bad input (usage, IN
missing or not an LCM log, no message with a utime, OUT exists without --force, OUT's
directory missing, OUT the same file as IN).
"""
import argparse
import os
import sys


def fail(msg, code=2):
    print("jaco-log-retime: " + msg, file=sys.stderr)
    sys.exit(code)


def find_types(explicit):
    here = os.path.dirname(os.path.abspath(__file__))
    for c in ([explicit] if explicit else []) + ["@JACO_LCMGEN_PYTHON@",
                                                 os.path.join(here, "..", "lcmgen", "python"),
                                                 os.path.join(here, "..", "..", "build", "lcmgen", "python")]:
        if c and not c.startswith("@") and os.path.isfile(os.path.join(c, "jaco", "fw_status_t.py")):
            sys.path.insert(0, c)
            return
    fail("cannot find the generated LCM types; pass --lcmtypes DIR")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], epilog=__doc__.split("\n\n", 1)[1],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("inp", metavar="IN.lcmlog")
    ap.add_argument("out", metavar="OUT.lcmlog")
    ap.add_argument("--lcmtypes", default=None)
    ap.add_argument("--force", action="store_true", help="overwrite OUT")
    a = ap.parse_args(argv)
    if not os.path.isfile(a.inp):
        fail("%s: no such file" % a.inp)
    out_dir = os.path.dirname(os.path.abspath(a.out))
    if not os.path.isdir(out_dir) or not os.access(out_dir, os.W_OK):
        fail("%s: directory %s does not exist or is not writable" % (a.out, out_dir))
    if os.path.exists(a.out) and os.path.samefile(a.inp, a.out):
        fail("%s: OUT is IN" % a.out)
    if os.path.exists(a.out) and not a.force:
        fail("%s exists (--force overwrites it)" % a.out)
    find_types(a.lcmtypes)
    import lcm
    from jaco import fw_event_t, fw_joint_state_t, fw_status_t, fw_teleop_t, sim_truth_t
    kinds = {"JACO_FW_JOINTS": fw_joint_state_t, "JACO_FW_STATUS": fw_status_t, "JACO_FW_EVENT": fw_event_t,
             "JACO_FW_TELEOP": fw_teleop_t, "JACO_SIM_TRUTH": sim_truth_t}
    try:
        events = list(lcm.EventLog(a.inp, "r"))
    except (IOError, ValueError) as e:
        fail("%s: not a readable LCM log (%s)" % (a.inp, e))
    stamped = []
    origin = None
    last = None
    for ev in events:
        ts = None
        t = kinds.get(ev.channel)
        if t is not None:
            try:
                u = t.decode(ev.data).utime
            except ValueError:
                u = None
            if u is not None:
                if origin is None:
                    origin = (ev.timestamp, u)
                ts = origin[0] + (u - origin[1])
        if ts is None:
            ts = last if last is not None else ev.timestamp
        if last is not None and ts < last:
            ts = last  # the player needs non-decreasing stamps
        last = ts
        stamped.append((ts, ev))
    if origin is None:
        fail("%s holds no message with a utime (channels %s)" % (a.inp, ", ".join(sorted(kinds))))
    try:
        log = lcm.EventLog(a.out, "w", overwrite=True)
        for ts, ev in stamped:
            log.write_event(ts, ev.channel, ev.data)
        log.close()
    except (IOError, OSError) as e:
        fail("cannot write %s: %s" % (a.out, e), 1)
    span = (stamped[-1][0] - stamped[0][0]) / 1e6
    was = (events[-1].timestamp - events[0].timestamp) / 1e6
    print("jaco-log-retime: wrote %s (%d events, replay %.3f s, was %.3f s)" % (a.out, len(stamped), span, was))
    return 0


if __name__ == "__main__":
    sys.exit(main())
