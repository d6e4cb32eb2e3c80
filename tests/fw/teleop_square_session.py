#!/usr/bin/env python3
"""teleop_square_session: writes the space-mouse session of the teleoperation HIL
(docs/teleop.md, "The HIL"), in the session format jaco-fw records and
tests/tools/fake_spacenavd.py replays.

The session, as an operator would do it with the default mapping (eq 6.2: base vx = device x,
vy = device z, vz = device y, wz = device ry; eq 6.1 with the 5 % dead band rescaled):
  - a lead-in of zero motion (jaco-fw's start-up: a press before RUN is the baseline, not a
    transition);
  - button 2 (bnum 1): FREE -> TRANSLATION; a square in the base x-y plane, +x, +y at full
    deflection (the 0.2 m/s bound), -x, -y at full deflection (the x sides at half speed:
    --full-axis), each side followed by a pause at rest so the reference stops on the
    corner; back at the start;
  - button 2: ROTATION; a twist about base z of --angle-rad and back;
  - button 1 (bnum 0): FINGERS; a twist that closes the hand, a pause, one that opens it;
  - button 1: back to ROTATION; button 2: FREE; zero motion to the end.
While translating, the rotation axes carry a deflection the mode must mask and the vertical
axis a wobble inside the dead band; while rotating, the translation axes carry one.

  teleop_square_session.py -o FILE [--side-m 0.16] [--lead-in-s 1.5] [--angle-rad 0.5]
                           [--finger-s 1.2] [--pause-s 1.0] [--tail-s 1.0] [--full-axis x|y]
                           [--no-coupling]

Prints the session's length in seconds on stdout (the HIL's --duration is derived from it).
Exit: 0 written; 2 usage error (a value out of range, the output's directory missing, or the
output is a directory); nothing is written on error.
"""
import argparse
import math
import os
import sys

INPUT_RANGE = 350          # S_m (eq 6.1)
DEAD_BAND = 0.05           # jc_tp_cfg.dead_band
V_MAX = 0.2                # v_Rm, m/s
W_MAX = 1.0                # mu_Rm, rad/s
FINGER_V_MAX = 60.0        # jc_tp_cfg.finger_v_max_deg_s
BUTTON_FINGERS, BUTTON_MODE = 0, 1
# The sides not at full deflection, and the rotation: slow enough that no joint meets
# jaco-fw's joint speed cap (half its no-load speed) at the square's poses, so the reference
# integrates eq 6.1 exactly and the session says where it ends. From HOME, 0.1 m/s along
# base x asks joint 1 for ~35 deg/s (the cap is 36.6), 0.05 m/s for half that.
MODERATE_FRACTION = 0.25   # 0.05 m/s
ROTATION_FRACTION = 0.3    # 0.3 rad/s
COUPLING_ROT = 40          # outside the dead band: only the mode mask stops it
COUPLING_WOBBLE = 12       # inside the dead band (17.5)


def scaled(s, vmax):
    """Eq 6.1 after the dead band (what jc_tp_scale computes for one axis)."""
    db = DEAD_BAND * INPUT_RANGE
    a = min(abs(s), INPUT_RANGE)
    if a <= db:
        return 0.0
    return math.copysign((a - db) / (INPUT_RANGE - db) * vmax, s)


def deflection_for(fraction):
    """The integer deflection whose scaled output is nearest fraction of the maximum."""
    db = DEAD_BAND * INPUT_RANGE
    return int(round(db + fraction * (INPUT_RANGE - db)))


class Session:
    def __init__(self, repeat_s=0.0):
        self.t = 0.0
        self.repeat_s = repeat_s
        self.lines = ["# jaco-teleop-session 1"]

    def comment(self, text):
        self.lines.append("# " + text)

    def motion(self, axes):
        self.lines.append("%.4f motion %s" % (self.t, " ".join(str(int(v)) for v in axes)))

    def press(self, bnum, hold_s=0.1):
        self.lines.append("%.4f press %d" % (self.t, bnum))
        self.t += hold_s
        self.lines.append("%.4f release %d" % (self.t, bnum))

    def rest(self, s):
        self.motion((0, 0, 0, 0, 0, 0))
        self.t += s

    def hold(self, axes, s):
        """Holds a deflection for s; with a repeat interval the event is repeated every
        interval while it is held (what spacenavd does with repeat-interval set)."""
        end = self.t + s
        self.motion(axes)
        if self.repeat_s > 0 and any(axes):
            while self.t + self.repeat_s < end - 1e-9:
                self.t += self.repeat_s
                self.motion(axes)
        self.t = end


def build(a):
    s = Session(a.repeat_ms * 1e-3)
    c = 0 if a.no_coupling else 1
    full = INPUT_RANGE
    mod = deflection_for(MODERATE_FRACTION)
    v_full, v_mod = scaled(full, V_MAX), scaled(mod, V_MAX)
    s.comment("teleop_square_session: side %.3f m, angle %.3f rad, finger twist %.2f s" %
              (a.side_m, a.angle_rad, a.finger_s))
    s.comment("lead-in (jaco-fw's start-up)")
    s.rest(a.lead_in_s)
    s.comment("button 2: TRANSLATION")
    s.press(BUTTON_MODE)
    s.rest(a.pause_s)
    # (device x, device z) per side; device y (base z) wobbles inside the dead band and the
    # rotation axes carry what TRANSLATION must mask.
    # Toward -y: from HOME the square toward +y brings joint 5 to -180 deg, the wrist
    # singularity, where joints 4 and 6 spin and their speed cap slows the reference.
    if a.full_axis == "x":
        sides = [(+1, 0, full, v_full), (0, -1, mod, v_mod), (-1, 0, full, v_full), (0, +1, mod, v_mod)]
    else:
        sides = [(+1, 0, mod, v_mod), (0, -1, full, v_full), (-1, 0, mod, v_mod), (0, +1, full, v_full)]
    for k, (dx, dz, defl, v) in enumerate(sides):
        s.comment("side %d: %s at %.4f m/s" % (k + 1, ("+x", "-y", "-x", "+y")[k], v))
        dur = a.side_m / v
        s.hold((dx * defl, c * COUPLING_WOBBLE, dz * defl, c * COUPLING_ROT, 0, -c * COUPLING_ROT), dur)
        s.rest(a.pause_s)
    s.comment("button 2: ROTATION")
    s.press(BUTTON_MODE)
    s.rest(a.pause_s)
    rdefl = deflection_for(ROTATION_FRACTION)
    w = scaled(rdefl, W_MAX)
    rdur = a.angle_rad / w
    s.comment("twist about base z (device ry) by %.3f rad at %.4f rad/s, and back" % (a.angle_rad, w))
    s.hold((c * COUPLING_ROT, 0, -c * COUPLING_ROT, 0, rdefl, 0), rdur)
    s.rest(a.pause_s)
    s.hold((-c * COUPLING_ROT, 0, c * COUPLING_ROT, 0, -rdefl, 0), rdur)
    s.rest(a.pause_s)
    s.comment("button 1: FINGERS; +ry closes at %.1f deg/s, -ry opens" % scaled(full, FINGER_V_MAX))
    s.press(BUTTON_FINGERS)
    s.rest(a.pause_s)
    s.hold((0, 0, 0, 0, full, 0), a.finger_s)
    s.rest(a.pause_s)
    s.hold((0, 0, 0, 0, -full, 0), a.finger_s)
    s.rest(a.pause_s)
    s.comment("button 1: back to ROTATION; button 2: FREE")
    s.press(BUTTON_FINGERS)
    s.rest(0.3)
    s.press(BUTTON_MODE)
    s.rest(a.tail_s)
    s.motion((0, 0, 0, 0, 0, 0))
    return s


def positive(name, lo, hi):
    def conv(text):
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError("%s: '%s' is not a number" % (name, text))
        if not (math.isfinite(v) and lo <= v <= hi):
            raise argparse.ArgumentTypeError("%s: %s is not in [%g, %g]" % (name, text, lo, hi))
        return v
    return conv


class Usage(Exception):
    pass


class Parser(argparse.ArgumentParser):
    def error(self, message):
        raise Usage(message)


def main(argv=None):
    ap = Parser(prog="teleop_square_session.py", description=__doc__.split("\n\n")[0],
                epilog="Exit: 0 written, 2 usage error (nothing written).")
    ap.add_argument("-o", "--output", required=True, help="the session file to write")
    ap.add_argument("--side-m", type=positive("--side-m", 0.01, 0.3), default=0.16,
                    help="side of the square, m (0.16: a full-deflection side reaches 0.2 m/s at its middle "
                         "under jaco-fw's 0.25 m/s^2, v^2 / a = 0.16 m)")
    ap.add_argument("--lead-in-s", type=positive("--lead-in-s", 0.0, 60.0), default=1.5)
    ap.add_argument("--angle-rad", type=positive("--angle-rad", 0.05, 1.5), default=0.5)
    ap.add_argument("--finger-s", type=positive("--finger-s", 0.1, 5.0), default=1.2)
    ap.add_argument("--pause-s", type=positive("--pause-s", 0.3, 5.0), default=1.0,
                    help="rest after each segment (the reference must stop on the corner: 0.2 m/s / "
                         "0.25 m/s^2 = 0.8 s, jaco-fw's default acceleration limit)")
    ap.add_argument("--tail-s", type=positive("--tail-s", 0.0, 60.0), default=1.0)
    ap.add_argument("--full-axis", choices=("x", "y"), default="y",
                    help="the sides at full deflection (default y: from HOME, 0.2 m/s along base x asks joint 1 "
                         "for 71 deg/s, at its no-load speed; along y joint 2 for 34)")
    ap.add_argument("--no-coupling", action="store_true", help="no off-axis deflections")
    ap.add_argument("--repeat-ms", type=positive("--repeat-ms", 0.0, 1000.0), default=0.0,
                    help="repeat a held deflection every N ms in the file itself (for jaco-fw's replay "
                         "source, which has no daemon to repeat it; default 0: events on change only)")
    try:
        a = ap.parse_args(argv)
    except Usage as e:
        print("teleop_square_session: %s (see --help)" % e, file=sys.stderr)
        return 2
    out = os.path.abspath(a.output)
    if os.path.isdir(out):
        print("teleop_square_session: %s: is a directory" % a.output, file=sys.stderr)
        return 2
    if not os.path.isdir(os.path.dirname(out)):
        print("teleop_square_session: %s: the directory does not exist" % a.output, file=sys.stderr)
        return 2
    s = build(a)
    tmp = out + ".tmp"
    try:
        with open(tmp, "w") as f:
            f.write("\n".join(s.lines) + "\n")
        os.replace(tmp, out)
    except OSError as e:
        print("teleop_square_session: %s: %s" % (a.output, e.strerror or e), file=sys.stderr)
        return 2
    print("%.4f" % s.t)
    return 0


if __name__ == "__main__":
    sys.exit(main())
