#!/usr/bin/env python3
"""The operator bus's DBC against the C encoders (docs/can-profile.md).

operator-frames-log encodes commands with the operator module's encoders and prints the
frames in candump's log format; this test reads that log with python-can's candump reader,
decodes every frame with cantools and the DBC, and checks every signal against the value the
program was given (computed here on its own: clamping, scaling, angle wrapping, the EMCY
codes), the counter and the CRC-8 (recomputed here, table-driven), the length, the DBC's value
tables against the C names, and that cantools encodes the same bytes back. Then the program's
bad-input paths.

Exit codes: 0 all checks passed, 1 a check failed, 2 bad usage (or cantools / python-can
missing: the check fails, it is never skipped)."""
import argparse
import math
import os
import random
import subprocess
import sys
import tempfile

try:
    import can
    import cantools
except ImportError as e:  # the venv of scripts/deps.sh has both
    print(f"test_operator_dbc: {e}: run scripts/deps.sh", file=sys.stderr)
    sys.exit(2)

PENDANT, CONTROLLER = 0x10, 0x01
NMT = {0: "BOOT", 4: "STOPPED", 5: "OPERATIONAL", 127: "PRE_OPERATIONAL"}
SWITCH = {0: "RELEASED", 1: "ENABLED", 2: "PANIC"}
ESTOP = {0: "RELEASED", 1: "PRESSED"}
NA = -32768  # the marker of a value that is not finite


def crc_table():
    t = []
    for b in range(256):
        r = b
        for _ in range(8):
            r = ((r << 1) ^ 0x1D) & 0xFF if r & 0x80 else (r << 1) & 0xFF
        t.append(r)
    return t


TABLE = crc_table()


def crc8(frame_id, data7):
    """CRC-8 SAE J1850 over the id as 2-byte little-endian data ID, then data7."""
    r = 0xFF
    for b in bytes([frame_id & 0xFF, (frame_id >> 8) & 0xFF]) + bytes(data7):
        r = TABLE[r ^ b]
    return r ^ 0xFF


def rnd(v):
    return math.floor(v + 0.5) if v >= 0 else math.ceil(v - 0.5)


def centideg(q_rad):
    d = q_rad * (180.0 / math.pi)
    if not math.isfinite(d) or abs(d / 360.0) > 2.0 ** 52:
        return NA, None
    w = math.fmod(d, 360.0)
    if w >= 180.0:
        w -= 360.0
    if w < -180.0:
        w += 360.0
    c = rnd(w * 100.0)
    if c >= 18000:
        c -= 36000
    return c, w * 100.0


def centi_nm(tau):
    if not math.isfinite(tau):
        return NA, None
    v = tau / 0.01
    if v >= 32767.0:
        return 32767, None
    if v <= -32767.0:
        return -32767, None
    return rnd(v), v


def profile_scale(signal):
    """The profile's scaling (docs/can-profile.md), not the DBC's: 0.01 deg, 0.01 Nm, else 1."""
    if signal.startswith("Q") and signal[1:].isdigit():
        return 0.01, "deg"
    if signal.startswith("Tau"):
        return 0.01, "Nm"
    return 1, ""


def emcy_code(reason):
    if reason in (0, 110):
        return 0x0000
    return {103: 0x8130, 104: 0x8130, 107: 0x8140, 105: 0x8200, 106: 0x8200, 108: 0x8200,
            109: 0x8100, 100: 0xFF64, 101: 0xFF65, 102: 0xFF66, 111: 0xFF6F}.get(reason, 0x1000)


def emcy_register(code):
    reg = 0x01 if code else 0x00
    if code & 0xFF00 in (0x8100, 0x8200):
        reg |= 0x10
    return reg


class Case:
    """One command line and the frames it must give: (id, {signal: raw}, sealed, near)."""

    def __init__(self, line, frames):
        self.line = line
        self.frames = frames


def build_cases(names, rng):
    cases = []
    for node, st in [(PENDANT, s) for s in NMT] + [(CONTROLLER, 5), (PENDANT, 0x42)]:
        cases.append(Case(f"heartbeat {node} {st}", [(0x700 + node, {"NMT_State": st}, False, {})]))
    safety = [(0, 0, 0, 0), (1, 0, 1, 255), (2, 1, 0xFFFF, 0)]
    safety += [(rng.randrange(3), rng.randrange(2), rng.randrange(65536), rng.randrange(256)) for _ in range(40)]
    for en, es, bt, ct in safety:
        cases.append(Case(f"safety {PENDANT} {en} {es} {bt} {ct}",
                          [(0x180 + PENDANT, {"Enable": en, "EStop": es, "Buttons": bt, "Counter": ct}, True, {})]))
    axes = [[350, -350, 0, 351, -351, 32767], [-32768, 1, -1, 349, -349, 0]]
    axes += [[rng.randint(-400, 400) for _ in range(6)] for _ in range(40)]
    for a in axes:
        ct = rng.randrange(256)
        clamp = [max(-350, min(350, v)) for v in a]
        for rot, base, sig in ((0, 0x280, ("X", "Y", "Z")), (1, 0x380, ("RX", "RY", "RZ"))):
            vals = clamp[3 * rot:3 * rot + 3]
            want = dict(zip(sig, vals), Counter=ct)
            cases.append(Case(f"axes {PENDANT} {rot} {' '.join(map(str, a))} {ct}",
                              [(base + PENDANT, want, True, {})]))
    states, op_states, reasons = sorted(names["state"]), sorted(names["op_state"]), sorted(names["reason"])
    for _ in range(40):
        st, fa, os_, orr = rng.choice(states), rng.choice(reasons), rng.choice(op_states), rng.choice(reasons)
        fl, jt, ct = rng.randrange(16), rng.randrange(7), rng.randrange(256)
        want = {"State": st, "Fault": fa, "OpState": os_, "OpReason": orr, "Permit": fl & 1,
                "Torque": (fl >> 1) & 1, "EStopLatched": (fl >> 2) & 1, "BusPassive": (fl >> 3) & 1,
                "FlagsReserved": 0, "FaultJoint": jt, "Counter": ct}
        cases.append(Case(f"status {CONTROLLER} {st} {fa} {os_} {orr} {fl} {jt} {ct}",
                          [(0x180 + CONTROLLER, want, True, {})]))
    d2r = math.pi / 180.0
    joints = [
        ([0.0, 90 * d2r, -180 * d2r, 180 * d2r, 725 * d2r, float("nan")],
         [1.234, -1.236, 400.0, -400.0, float("inf"), -0.004]),
        ([179.996 * d2r, -179.996 * d2r, 1e300, -1e300, -540 * d2r, 359 * d2r],
         [327.67, -327.67, 327.675, float("-inf"), float("nan"), 0.0]),
        ([1e-9, -1e-9, 0.5 * d2r, -0.5 * d2r, 1e17, 2 * math.pi],
         [325.0, -325.0, 327.66, -327.66, 32.767, -0.005]),
    ]
    joints += [([rng.uniform(-20, 20) for _ in range(6)], [rng.uniform(-400, 400) for _ in range(6)])
               for _ in range(40)]
    for q, tau in joints:
        qs = [centideg(x) for x in q]
        ts = [centi_nm(x) for x in tau]
        sig = [("Q1", "Q2", "Q3", "Q4"), ("Q5", "Q6", "Tau1", "Tau2"), ("Tau3", "Tau4", "Tau5", "Tau6")]
        vals = [qs[0:4], qs[4:6] + ts[0:2], ts[2:6]]
        frames = []
        for k, base in enumerate((0x280, 0x380, 0x480)):
            frames.append((base + CONTROLLER, {s: v[0] for s, v in zip(sig[k], vals[k])}, False,
                           {s: v[1] for s, v in zip(sig[k], vals[k]) if v[1] is not None}))
        cases.append(Case(f"joints {CONTROLLER} {' '.join(repr(x) for x in q + tau)}", frames))
    for r in reasons:
        jt, st, ct = rng.randrange(7), rng.choice(states), rng.randrange(256)
        code = emcy_code(r)
        want = {"ErrorCode": code, "ErrorRegister": emcy_register(code), "Reason": r, "Joint": jt,
                "State": st, "Counter": ct}
        cases.append(Case(f"emcy {CONTROLLER} {r} {jt} {st} {ct}", [(0x080 + CONTROLLER, want, True, {})]))
    return cases


def read_names(binary):
    out = subprocess.run([binary, "--names"], check=True, capture_output=True, text=True).stdout
    names = {"state": {}, "op_state": {}, "reason": {}}
    for line in out.splitlines():
        kind, n, name = line.split()
        names[kind][int(n)] = name
    return names


class Checker:
    def __init__(self):
        self.failures = 0
        self.checks = 0

    def eq(self, got, want, what):
        self.checks += 1
        if got != want:
            self.failures += 1
            if self.failures <= 40:
                print(f"FAIL {what}: got {got!r}, want {want!r}")


def check_value_tables(db, names, ck):
    def choices(msg, sig):
        c = db.get_message_by_name(msg).get_signal_by_name(sig).choices or {}
        return {int(k): str(v) for k, v in c.items()}
    ck.eq(choices("Pendant_Heartbeat", "NMT_State"), NMT, "NMT value table (pendant)")
    ck.eq(choices("Controller_Heartbeat", "NMT_State"), NMT, "NMT value table (controller)")
    ck.eq(choices("Pendant_Safety", "Enable"), SWITCH, "enable switch value table")
    ck.eq(choices("Pendant_Safety", "EStop"), ESTOP, "e-stop value table")
    for msg, sig, kind in (("Controller_Status", "State", "state"), ("Controller_Status", "Fault", "reason"),
                           ("Controller_Status", "OpState", "op_state"),
                           ("Controller_Status", "OpReason", "reason"), ("Controller_EMCY", "Reason", "reason"),
                           ("Controller_EMCY", "State", "state")):
        ck.eq(choices(msg, sig), names[kind], f"{msg}.{sig} value table against the C names")
    codes = choices("Controller_EMCY", "ErrorCode")
    for r in names["reason"]:
        ck.eq(emcy_code(r) in codes, True, f"EMCY code 0x{emcy_code(r):04X} of {names['reason'][r]} in the table")
    ck.eq(db.dbc.attributes["Baudrate"].value, 1000000, "bus bit rate attribute")


def check_frames(db, binary, cases, ck):
    stdin = "".join(c.line + "\n" for c in cases)
    run = subprocess.run([binary, "--iface", "vcan0"], input=stdin, capture_output=True, text=True)
    ck.eq(run.returncode, 0, f"operator-frames-log exit code (stderr: {run.stderr.strip()})")
    with tempfile.TemporaryDirectory() as tmp:
        log = os.path.join(tmp, "operator.log")
        with open(log, "w") as f:
            f.write(run.stdout)
        msgs = list(can.CanutilsLogReader(log))
    expected = [(c.line, fr) for c in cases for fr in c.frames]
    ck.eq(len(msgs), len(expected), "frames in the candump log")
    seen = set()
    for m, (line, (fid, want, sealed, near)) in zip(msgs, expected):
        what = f"[{line}] {m.arbitration_id:03X}#{bytes(m.data).hex().upper()}"
        ck.eq(m.arbitration_id, fid, f"{what}: id")
        ck.eq(m.is_extended_id, False, f"{what}: 11-bit id")
        ck.eq(m.channel, "vcan0", f"{what}: interface")
        try:
            msg = db.get_message_by_frame_id(m.arbitration_id)
        except KeyError:
            ck.eq(None, fid, f"{what}: id not in the DBC")
            continue
        seen.add(msg.name)
        data = bytes(m.data)
        ck.eq(len(data), msg.length, f"{what}: DLC")
        raw = msg.decode(data, decode_choices=False, scaling=False)
        if sealed:
            want = dict(want, CRC=crc8(fid, data[:7]))
            ck.eq(data[7], crc8(fid, data[:7]), f"{what}: CRC recomputed")
        ck.eq(set(raw), set(want), f"{what}: signals checked are all the DBC's")
        for s, v in want.items():
            got = raw.get(s)
            if s in near and got is not None and got != v:
                # Within a hair of a rounding boundary the two computations may fall apart.
                frac = abs(near[s] - math.floor(near[s]) - 0.5)
                if frac < 1e-6 and abs(got - v) == 1:
                    continue
            ck.eq(got, v, f"{what}: {s}")
        phys = msg.decode(data, decode_choices=False)
        for s in msg.signals:
            scale, unit = profile_scale(s.name)
            ck.eq((s.unit or "", s.offset), (unit, 0), f"{what}: {s.name} unit and offset")
            ck.eq(abs(phys[s.name] - raw[s.name] * scale) < 1e-9, True, f"{what}: {s.name} scaled by {scale}")
        ck.eq(msg.encode(raw, scaling=False, strict=False), data, f"{what}: cantools encodes the same bytes")
    ck.eq(seen, {m.name for m in db.messages}, "every DBC message exercised")


def check_bad_input(binary, ck):
    def run(args, stdin=""):
        return subprocess.run([binary] + args, input=stdin, capture_output=True, text=True)
    r = run(["--help"])
    ck.eq((r.returncode, "exit codes" in r.stdout), (0, True), "--help")
    ck.eq(run(["--bogus"]).returncode, 2, "unknown option")
    ck.eq(run(["--iface"]).returncode, 2, "--iface without a name")
    bad = ["bogus 1 2", "heartbeat 16", "heartbeat 0 5", "heartbeat 128 5", "heartbeat 16 256",
           "safety 16 1 0 65536 0", "safety 16 1 0 0 -1", "safety 16 x 0 0 0", "axes 16 2 0 0 0 0 0 0 0",
           "axes 16 0 32768 0 0 0 0 0 0", "status 1 0 0 0 0 0 0", "joints 1 0 0 0 0 0 0 0 0 0 0 0 zero",
           "emcy 1 256 0 0 0", "emcy 1 1 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0"]
    for line in bad:
        r = run([], "heartbeat 16 5\n" + line + "\nheartbeat 16 5\n")
        ck.eq((r.returncode, len(r.stdout.splitlines()), "line 2" in r.stderr), (1, 1, True), f"bad line '{line}'")
    r = run([], "# a comment\n\n  heartbeat 16 5 # trailing\n")
    ck.eq((r.returncode, r.stdout.split()[-1] if r.stdout else ""), (0, "710#05"), "comments and blank lines")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bin", required=True, help="operator-frames-log")
    ap.add_argument("--dbc", required=True, help="tools/operator/jaco_operator.dbc")
    ap.add_argument("--seed", type=int, default=13)
    a = ap.parse_args()
    for p in (a.bin, a.dbc):
        if not os.path.isfile(p):
            print(f"test_operator_dbc: {p}: no such file", file=sys.stderr)
            return 2
    db = cantools.database.load_file(a.dbc, strict=True)
    names = read_names(a.bin)
    ck = Checker()
    check_value_tables(db, names, ck)
    check_frames(db, a.bin, build_cases(names, random.Random(a.seed)), ck)
    check_bad_input(a.bin, ck)
    print(f"test_operator_dbc: {ck.checks} checks, {ck.failures} failed")
    return 1 if ck.failures or ck.checks == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
