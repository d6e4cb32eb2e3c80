#!/usr/bin/env python3
"""jaco-fw against a scripted arm that answers as the public notes say the JACO2 does.

The arm is a pty this script holds; jaco-fw opens the other end (lockstep
clock: it sends its cycle and waits for the replies, so the arm may take as
long as Python needs). The arm answers (docs/protocol.md):

  0x01 -> 0x02 (f32 current, position deg, velocity deg/s, torque Nm);
  0x10 -> 0x11 in the 0x02 layout; in position mode the joint moves to the target;
  0x213 0x214 0x215 0x212 0x208 0x209 0x33 -> 0x3F;
  0x200 -> one 0x15; 0x14 -> 0x15, 0x16, 0x17;
  0x201 -> 0x202 (1 when the torque agreement holds, else 0);
  0x203(1) -> 0x204 = 257 when the last commanded torque agrees with the
  measured one (within the 0x215 switch threshold when sent), else 0 (refused);
  0x203(0) -> 0x204 = 1, back to position mode holding the pose;
  anything else -> 0x3E.

Kinematics are trivial: the arm stands at the gravity-neutral pose (every joint
180 deg) and holds still; the torque sensor reads a small bias at rest and the
commanded torque in torque mode. The current word carries measurement noise
(seeded), as a real actuator's does: a fresh reading never repeats all 20 bytes,
and jaco-fw treats a reply that does, several times in a row, as stale.

Every message jaco-fw sends is checked against the notes: whole messages from
the host to a known address, only the commands the profile and plan allow,
finite floats, torque within the peak torques, the 2019 configuration values,
the order of the entry, no 0x201 in abr2019, and every joint back in position
mode at the end. One run per plan x profile and one with jaco-fw's defaults
(which must be the 0x200 plan and the abr2019 profile).

Written from the notes only: nothing of the project's code is used.
"""
import argparse
import os
import random
import select
import shutil
import struct
import subprocess
import sys
import tempfile
import time

sys.dont_write_bytecode = True  # nothing written into the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from kinova_bus import *  # noqa: E402,F403

NEUTRAL_DEG = 180.0
# Torque reading at rest, Nm: a small sensor bias, different per joint.
REST_TORQUE_NM = (0.3, -0.4, 0.2, -0.1, 0.1, 0.2)
DEFAULT_SWITCH_THRESHOLD_NM = 1.0
POSITION_SPEED_DEG_S = 30.0
DT_S = 0.002  # one motion command = one 2 ms step of that actuator
CONFIG_CMDS = (TORQUE_FEEDFORWARD, TORQUE_PARAMS1, TORQUE_PARAMS2, TORQUE_LIMITS, TORQUE_SAFETY)
ABR_CONFIG_VALUES = {
    TORQUE_FEEDFORWARD: ABR_FEEDFORWARD,
    TORQUE_PARAMS1: ABR_PARAMS1,
    TORQUE_PARAMS2: ABR_PARAMS2,
    TORQUE_LIMITS: ABR_LIMITS + (0.0, 0.0),
}


class Joint:
    def __init__(self, k):
        self.k = k
        self.pos = NEUTRAL_DEG
        self.setpoint = NEUTRAL_DEG
        self.torque_mode = False
        self.tau_meas = REST_TORQUE_NM[k]
        self.last_tau_cmd = None  # torque word of the last 0x14/0x200
        self.threshold = DEFAULT_SWITCH_THRESHOLD_NM

    def agrees(self):
        return self.last_tau_cmd is not None and abs(self.last_tau_cmd - self.tau_meas) <= self.threshold

    def step(self):
        if not self.torque_mode:
            d = self.setpoint - self.pos
            lim = POSITION_SPEED_DEG_S * DT_S
            self.pos += max(-lim, min(lim, d))
            self.tau_meas = REST_TORQUE_NM[self.k]


class Arm:
    def __init__(self):
        self.joints = {a: Joint(a - 0x10) for a in JOINTS}
        self.fingers = {a: 0.0 for a in FINGERS}
        self.log = []  # (index, Msg) of everything received, in order
        self.noise = random.Random(1)

    def state(self, cmd, a):
        if a in self.joints:
            j = self.joints[a]
            current_a = f32_round(0.2 + self.noise.gauss(0.0, 0.005))
            return Msg(cmd, a, HOST, words(current_a, f32_round(j.pos), 0.0, f32_round(j.tau_meas)))
        return Msg(cmd, a, HOST, words(0.0, f32_round(self.fingers[a]), 0.0, 0.0))

    def answer(self, m):
        self.log.append(m)
        a = m.dst
        if m.src != HOST or (a not in self.joints and a not in self.fingers):
            return []
        if m.cmd == GET_ACTUALPOSITION:
            return [self.state(SEND_ACTUALPOSITION, a)]
        if m.cmd == POSITION_COMMAND:
            target = m.f32(0)
            if a in self.fingers:
                if finite(target):
                    self.fingers[a] = max(0.0, min(120.0, target))
            else:
                j = self.joints[a]
                if finite(target) and m.f32(0) == m.f32(1) and not j.torque_mode:
                    j.setpoint = target
                j.step()
            return [self.state(SEND_POSITION_CURRENT, a)]
        if a not in self.joints:
            return [Msg(NACK, a, HOST, words(m.cmd & 0xFFFF))]
        j = self.joints[a]
        if m.cmd in (POS_TORQUE, POS_TORQUE_ALL_VALUES):
            tau = m.f32(2)
            j.last_tau_cmd = tau if finite(tau) else None
            if j.torque_mode and finite(tau):
                j.tau_meas = max(-PEAK_TORQUE_NM[j.k], min(PEAK_TORQUE_NM[j.k], tau))
            j.step()
            first = self.state(ALL_VALUES_1, a)
            if m.cmd == POS_TORQUE:
                return [first]
            temp = 3000  # 30.00 C, x0.01
            second = Msg(ALL_VALUES_2, a, HOST, all_values_2_data(j.pos, temp))
            third = Msg(ALL_VALUES_3, a, HOST)
            return [first, second, third]
        if m.cmd in CONFIG_CMDS or m.cmd in (TORQUE_FILTERS, CLEAR_FAULT):
            if m.cmd == TORQUE_PARAMS2 and finite(m.f32(0)) and m.f32(0) > 0:
                j.threshold = m.f32(0)
            return [Msg(ACK, a, HOST, words(m.cmd & 0xFFFF))]
        if m.cmd == TORQUE_VALIDATION_REQUEST:
            return [Msg(TORQUE_VALIDATION, a, HOST, words(1 if j.agrees() else 0))]
        if m.cmd == SWITCH_MODE_REQUEST:
            want = m.u32(0)
            if want == 1:
                if j.torque_mode or j.agrees():
                    j.torque_mode = True
                    j.tau_meas = j.last_tau_cmd
                    return [Msg(SWITCH_MODE_REPLY, a, HOST, words(SWITCHED_TORQUE))]
                return [Msg(SWITCH_MODE_REPLY, a, HOST, words(SWITCH_REFUSED))]
            if want == 0:
                j.torque_mode = False
                j.setpoint = j.pos
                return [Msg(SWITCH_MODE_REPLY, a, HOST, words(IN_POSITION))]
            return [Msg(NACK, a, HOST, words(m.cmd & 0xFFFF))]
        return [Msg(NACK, a, HOST, words(m.cmd & 0xFFFF))]


def all_values_2_data(pos, temp):
    """0x16: f32[0] PWM, f32[1] optical position, int16[4..7] accel x, y, z, temperature."""
    # At the candle the links are vertical: gravity along the link axis (1 g = 1000).
    return struct.pack("<ffhhhh", 0.0, f32_round(pos), 0, 0, 1000, temp)


def serve(arm, master, fw, timeout_s):
    """Answers jaco-fw until it exits; returns (bytes received, timed out)."""
    buf = b""
    total = 0
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        r, _, _ = select.select([master], [], [], 0.02)
        if r:
            try:
                chunk = os.read(master, 65536)
            except OSError:
                chunk = b""
            total += len(chunk)
            buf += chunk
            out = []
            while len(buf) >= MSG_SIZE:
                out += arm.answer(Msg.unpack(buf[:MSG_SIZE]))
                buf = buf[MSG_SIZE:]
            if out:
                os.write(master, b"".join(m.pack() for m in out))
        elif fw.poll() is not None:
            return total, len(buf), False
    return total, len(buf), True


def check_run(c, tag, arm, plan, profile, nbytes, leftover):
    log = arm.log
    c.check(tag + "whole 20-byte messages only", leftover == 0 and nbytes % MSG_SIZE == 0,
            "%d bytes, %d left over" % (nbytes, leftover))
    bad_hdr = [m for m in log if m.src != HOST or (m.dst not in JOINTS and m.dst not in FINGERS)]
    c.check(tag + "every message from the host 0x00 to 0x10..0x18", not bad_hdr, " ".join(map(repr, bad_hdr[:4])))
    allowed = {GET_ACTUALPOSITION, POSITION_COMMAND, plan, SWITCH_MODE_REQUEST, CLEAR_FAULT, TORQUE_FILTERS}
    allowed |= set(CONFIG_CMDS)
    if profile == "validate":
        allowed.add(TORQUE_VALIDATION_REQUEST)
    other = [m for m in log if m.cmd not in allowed]
    c.check(tag + "only allowed commands (plan 0x%x, %s)" % (plan, profile), not other,
            " ".join(map(repr, other[:4])))
    c.check(tag + "torque commands only on the plan's command 0x%x" % plan,
            not any(m.cmd in (POS_TORQUE, POS_TORQUE_ALL_VALUES) and m.cmd != plan for m in log))
    if profile == "abr2019":
        c.check(tag + "no 0x201 in abr2019", not any(m.cmd == TORQUE_VALIDATION_REQUEST for m in log))

    nonfinite, over, cfg_bad = [], [], []
    for m in log:
        if m.dst not in JOINTS:
            continue
        k = m.dst - 0x10
        if m.cmd in (POS_TORQUE, POS_TORQUE_ALL_VALUES):
            if not finite(m.f32(0), m.f32(2)):
                nonfinite.append(m)
            elif abs(m.f32(2)) > PEAK_TORQUE_NM[k] * (1 + 1e-6):
                over.append(m)
        elif m.cmd == POSITION_COMMAND:
            if not finite(m.f32(0), m.f32(1)) or m.f32(0) != m.f32(1):
                nonfinite.append(m)
        elif m.cmd in CONFIG_CMDS or m.cmd == TORQUE_FILTERS:
            if not finite(*(m.f32(w) for w in range(4))):
                nonfinite.append(m)
            if m.cmd == TORQUE_SAFETY and not (0 < m.f32(0) <= 80.0 and m.f32(1) > 0):
                cfg_bad.append(m)
            if profile == "abr2019" and m.cmd in ABR_CONFIG_VALUES:
                want = ABR_CONFIG_VALUES[m.cmd]
                if any(abs(m.f32(w) - f32_round(want[w])) > 1e-6 for w in range(len(want))):
                    cfg_bad.append(m)
            if profile == "abr2019" and m.cmd == TORQUE_SAFETY and m.f32(1) != 1.0:
                cfg_bad.append(m)
    c.check(tag + "float words finite; 0x10 words equal", not nonfinite, " ".join(map(repr, nonfinite[:4])))
    c.check(tag + "torque commands within the peak torque (30.5 / 6.8 Nm)", not over, " ".join(map(repr, over[:4])))
    c.check(tag + "configuration values as documented (0x208 factor 1.0%s)" %
            (", 0x212-0x215 the 2019 values" if profile == "abr2019" else ""), not cfg_bad,
            " ".join(map(repr, cfg_bad[:4])))

    # Entry order per joint.
    order_bad = []
    for a in JOINTS:
        seq = [(i, m) for i, m in enumerate(log) if m.dst == a]
        first = {}
        for i, m in seq:
            key = (m.cmd, m.u32(0)) if m.cmd == SWITCH_MODE_REQUEST else m.cmd
            first.setdefault(key, i)
        sw = first.get((SWITCH_MODE_REQUEST, 1))
        if sw is None:
            order_bad.append("%x: no 0x203(1)" % a)
            continue
        if first.get(GET_ACTUALPOSITION, sw) >= sw:
            order_bad.append("%x: no 0x01 before the switch" % a)
        need = list(CONFIG_CMDS) if profile == "abr2019" else [TORQUE_SAFETY, TORQUE_VALIDATION_REQUEST]
        at = [first.get(cmd) for cmd in need]
        if any(x is None or x > sw for x in at):
            order_bad.append("%x: %s not all before 0x203(1)" % (a, [hex(x) for x in need]))
        elif profile == "abr2019" and at != sorted(at):
            order_bad.append("%x: configuration not in the order 0x213 0x214 0x215 0x212 0x208" % a)
        if not any(m.cmd == plan for i, m in seq if i < sw):
            order_bad.append("%x: no test torque (0x%x) before 0x203(1)" % (a, plan))
    c.check(tag + "entry order: 0x01, %s, test torques, 0x203(1)" %
            ("0x213 0x214 0x215 0x212 0x208" if profile == "abr2019" else "0x208, 0x201"), not order_bad,
            "; ".join(order_bad[:3]))

    ran = [a for a in JOINTS if sum(1 for m in log if m.dst == a and m.cmd == plan) > 400]
    c.check(tag + "torque loop ran (more than 400 commands to each joint)", len(ran) == 6,
            " ".join("%x:%d" % (a, sum(1 for m in log if m.dst == a and m.cmd == plan)) for a in JOINTS))
    left = [hex(a) for a, j in arm.joints.items() if j.torque_mode]
    c.check(tag + "every joint back in position mode at the end", not left, "still in torque mode: %s" % left)
    last_switch = {}
    for m in log:
        if m.cmd == SWITCH_MODE_REQUEST and m.dst in JOINTS:
            last_switch[m.dst] = m.u32(0)
    c.check(tag + "the last 0x203 to every joint asks for position mode (0)",
            all(last_switch.get(a) == 0 for a in JOINTS), str({hex(a): v for a, v in last_switch.items()}))


def run_case(c, fw_exe, tag, plan, profile, extra, tmp):
    master, slave = os.openpty()
    Port(slave)  # raw: no byte translated, no echo
    path = os.ttyname(slave)
    arm = Arm()
    out = os.path.join(tmp, tag.strip(": ").replace(" ", "_") + ".out")
    with open(out, "w") as f:
        fw = subprocess.Popen([fw_exe, "--device", path, "--clock", "lockstep", "--rt-priority", "0",
                               "--allow-non-rt", "--lcm-url", "none", "--trajectory", "hold",
                               "--duration", "1"] + extra, stdout=f, stderr=subprocess.STDOUT)
        nbytes, leftover, timed_out = serve(arm, master, fw, 50.0)
        if timed_out:
            fw.kill()
        rc = fw.wait()
    os.close(master)
    os.close(slave)
    text = open(out).read()
    ok = c.check(tag + "jaco-fw exits 0 in SAFE", rc == 0 and "SAFE" in text and not timed_out,
                 "exit %s%s" % (rc, ", timed out" if timed_out else ""))
    if not ok:
        print("  jaco-fw output (last 1500 characters):\n" + text[-1500:])
    check_run(c, tag, arm, plan, profile, nbytes, leftover)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fw", required=True, help="jaco-fw executable")
    ap.add_argument("--case", choices=["default", "0x200-abr2019", "0x200-validate", "0x14-abr2019",
                                       "0x14-validate", "all"], default="all")
    args = ap.parse_args()
    c = Checks("scripted arm vs jaco-fw")
    tmp = tempfile.mkdtemp(prefix="conform-arm-")
    cases = [("default", POS_TORQUE, "abr2019", [])]
    for plan in (POS_TORQUE, POS_TORQUE_ALL_VALUES):
        for profile in ("abr2019", "validate"):
            cases.append(("0x%x-%s" % (plan, profile), plan, profile,
                          ["--plan-command", "0x%x" % plan, "--startup-profile", profile]))
    for name, plan, profile, extra in cases:
        if args.case in ("all", name):
            run_case(c, args.fw, name + ": ", plan, profile, extra, tmp)
    if c.failed():
        print("outputs kept in " + tmp)
    else:
        shutil.rmtree(tmp, ignore_errors=True)
    return c.finish()


if __name__ == "__main__":
    sys.exit(main())
