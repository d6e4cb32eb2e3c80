#!/usr/bin/env python3
"""The 2019 client against jaco-hostsim (realtime, default options, raw link).

A scripted client sends exactly what the latest public client that ran on real
JACO2 arms sends (docs/protocol.md, "The 2019 client"), from the gravity-neutral
pose (every joint at 180 deg), and checks every answer against what that client
expects of the real arm:

  1. discovery: 0x01 -> one 0x02 from each of 0x10..0x15;
  2. configuration 0x213, 0x214, 0x215, 0x212, 0x208, all written before any
     reply is read, each answered by 0x3F;
  3. torque-mode entry: test torques (0x200) then 0x203(1) without any 0x201,
     repeated until every joint answers 0x204 = 257;
  4. torque loop: 0x200 with the torques the arm reported at the neutral pose
     (plus a PD that keeps the arm on that unstable pose), each answered by
     exactly one 0x15 (position, velocity, torque plausible); timed like the
     client: write six, sleep 1250 us, read what is there;
  5. exit: 0x203(0) -> 0x204 = 1; then a position move with 0x10, answered by
     0x11 read like 0x02 (position f32[1], torque f32[3]), converging.

Written from the notes only: nothing of the project's code is used.
"""
import argparse
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time

sys.dont_write_bytecode = True  # nothing written into the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from kinova_bus import *  # noqa: E402,F403

NEUTRAL_DEG = 180.0
ENTRY_ROUNDS = 40
LOOP_CYCLES = 1500          # about 4 s at the client's 2.5 ms loop
LOOP_PERIOD_S = 0.0025
READ_AFTER_S = 0.00125      # the client's fixed sleep between write and read
# The machine running the tests is shared and not real-time: the share of
# cycles whose six replies are all there at 1250 us is measured and printed;
# only a loose floor is asserted here (the tight figure is a benchmark's).
ALL_REPLIES_FLOOR = 0.25
# The arm's torque sensor reads a bias at rest, so the reported neutral torques
# alone let a joint creep, and the candle is unstable under gravity: a PD
# around the neutral pose, stiffer than gravity there, keeps the arm on it.
HOLD_KP_NM_DEG = (1.0, 1.0, 1.0, 0.05, 0.05, 0.05)
HOLD_KD_NM_DEGS = (0.1, 0.1, 0.1, 0.002, 0.002, 0.002)
MOVE_DEG = 10.0
MOVE_TOL_DEG = 0.5
MOVE_TIME_S = 4.0


def start_hostsim(exe, tmp):
    link = os.path.join(tmp, "tty")
    log = open(os.path.join(tmp, "hostsim.txt"), "w")
    p = subprocess.Popen([exe, "--link", link, "--initial-angles", ",".join(["180"] * 6)],
                         stdout=log, stderr=subprocess.STDOUT)
    end = time.monotonic() + 10.0
    while not os.path.exists(link):
        if p.poll() is not None or time.monotonic() > end:
            raise SystemExit("jaco-hostsim did not create its link:\n" + open(log.name).read())
        time.sleep(0.02)
    return p, link


def by_joint(msgs):
    out = {a: [] for a in JOINTS}
    for m in msgs:
        if m.src in out:
            out[m.src].append(m)
    return out


def hold_torque(k, tau0, p, v):
    """Holding torque of joint index k: the neutral-pose torque plus a weak PD, Nm."""
    t = tau0 + HOLD_KP_NM_DEG[k] * (NEUTRAL_DEG - p) - HOLD_KD_NM_DEGS[k] * v
    lim = 0.5 * PEAK_TORQUE_NM[k]
    return f32_round(max(-lim, min(lim, t)))


def headers_ok(msgs, cmd):
    """Every message is cmd from a joint to the host."""
    return all(m.cmd == cmd and m.src in JOINTS and m.dst == HOST for m in msgs)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hostsim", required=True, help="jaco-hostsim executable")
    args = ap.parse_args()
    c = Checks("2019 client vs jaco-hostsim")
    tmp = tempfile.mkdtemp(prefix="conform-client-")
    hs, link = start_hostsim(args.hostsim, tmp)
    fd = os.open(link, os.O_RDWR | os.O_NOCTTY | os.O_NONBLOCK)
    port = Port(fd)
    try:
        run(c, port)
    finally:
        os.close(fd)
        hs.send_signal(signal.SIGTERM)
        try:
            rc = hs.wait(10)
        except subprocess.TimeoutExpired:
            hs.kill()
            rc = -1
    c.check("hostsim exits 0 on SIGTERM", rc == 0, "exit %s" % rc)
    if c.failed():
        print("hostsim output:\n" + open(os.path.join(tmp, "hostsim.txt")).read())
    if c.failed():
        print("outputs kept in " + tmp)
    else:
        shutil.rmtree(tmp, ignore_errors=True)
    return c.finish()


def run(c, port):
    # 1. Discovery.
    port.send([Msg(GET_ACTUALPOSITION, HOST, a) for a in JOINTS])
    got = port.read_until(lambda g: len(g) >= 6, 1.0)
    j = by_joint(got)
    c.check("discovery: 0x01 answered by one 0x02 from each of 0x10..0x15",
            len(got) == 6 and headers_ok(got, SEND_ACTUALPOSITION) and all(len(j[a]) == 1 for a in JOINTS),
            " ".join(repr(m) for m in got))
    pos = {a: NEUTRAL_DEG for a in JOINTS}
    vel = {a: 0.0 for a in JOINTS}
    tau0 = {a: 0.0 for a in JOINTS}
    for a in JOINTS:
        if j[a]:
            m = j[a][0]
            pos[a], tau0[a] = m.f32(1), m.f32(3)
    ok = all(finite(pos[a], tau0[a]) and abs(pos[a] - NEUTRAL_DEG) < 0.5 for a in JOINTS)
    c.check("discovery: 0x02 position f32[1] is the initial 180 deg", ok,
            " ".join("%.3f" % pos[a] for a in JOINTS))
    # At the candle pose the gravity load is near zero; the reading is bias and noise.
    c.check("discovery: 0x02 torque f32[3] small at the gravity-neutral pose",
            all(abs(tau0[a]) < 1.5 for a in JOINTS), " ".join("%.3f" % tau0[a] for a in JOINTS))

    # 2. Configuration, all written before reading (the client does not wait).
    config = []
    for k, a in enumerate(JOINTS):
        config += [Msg(TORQUE_FEEDFORWARD, HOST, a, words(*ABR_FEEDFORWARD)),
                   Msg(TORQUE_PARAMS1, HOST, a, words(*ABR_PARAMS1)),
                   Msg(TORQUE_PARAMS2, HOST, a, words(*ABR_PARAMS2)),
                   Msg(TORQUE_LIMITS, HOST, a, words(*ABR_LIMITS)),
                   Msg(TORQUE_SAFETY, HOST, a, words(ABR_MAX_TORQUE_NM[k], 1.0))]
    port.send(config)
    got = port.read_until(lambda g: len(g) >= len(config), 2.0)
    j = by_joint(got)
    nacks = [m for m in got if m.cmd == NACK]
    c.check("configuration: 0x213 0x214 0x215 0x212 0x208 each answered by 0x3F (30 ACKs, 5 per joint)",
            len(got) == 30 and headers_ok(got, ACK) and all(len(j[a]) == 5 for a in JOINTS),
            "%d replies, %d NACK: %s" % (len(got), len(nacks), " ".join(repr(m) for m in nacks[:6])))

    # 3. Torque-mode entry: test torques then 0x203(1), no 0x201 ever.
    switched = set()
    replies_200 = extra_200 = 0
    sent_200 = 0
    answers = {a: [] for a in JOINTS}
    rounds = 0
    while len(switched) < 6 and rounds < ENTRY_ROUNDS:
        rounds += 1
        cmds = []
        for k, a in enumerate(JOINTS):
            w3 = torque_word3(ABR_KP[k], ABR_CONTROL_MODE, 0)
            if a in switched:
                # A joint already in torque mode holds the arm: its neutral torque.
                tau = hold_torque(k, tau0[a], pos[a], vel[a])
                cmds.append(Msg(POS_TORQUE, HOST, a, words(pos[a], 0, tau, w3)))
            else:
                # Test torque: torque word 0, the measured torque as an integer in word 1.
                cmds.append(Msg(POS_TORQUE, HOST, a, words(pos[a], int(tau0[a]), 0.0, w3)))
        port.send(cmds)
        sent_200 += 6
        got = port.read_until(lambda g: len(g) >= 6, 0.2)
        for m in got:
            if m.cmd == ALL_VALUES_1 and m.src in JOINTS and m.dst == HOST:
                replies_200 += 1
                if finite(m.f32(1), m.f32(2)):
                    pos[m.src], vel[m.src] = m.f32(1), m.f32(2)
            else:
                extra_200 += 1
        ask = [a for a in JOINTS if a not in switched]
        port.send([Msg(SWITCH_MODE_REQUEST, HOST, a, words(1)) for a in ask])
        got = port.read_until(lambda g: len(g) >= len(ask), 0.2)
        for m in got:
            if m.cmd == SWITCH_MODE_REPLY and m.src in answers:
                answers[m.src].append(m.u32(0))
                if m.u32(0) == SWITCHED_TORQUE:
                    switched.add(m.src)
        time.sleep(0.002)
    c.check("entry: 0x200 test torques each answered by one 0x15, nothing else",
            replies_200 == sent_200 and extra_200 == 0,
            "%d commands, %d 0x15, %d other" % (sent_200, replies_200, extra_200))
    c.check("entry: 0x204 answers are 257, 1 or 0 only",
            all(v in (SWITCHED_TORQUE, IN_POSITION, SWITCH_REFUSED) for a in JOINTS for v in answers[a]),
            " ".join("%x:%s" % (a, answers[a][:3]) for a in JOINTS))
    c.check("entry: 0x203(1) without 0x201 switches every joint (0x204 = 257) within %d rounds" % ENTRY_ROUNDS,
            len(switched) == 6,
            "%d rounds; not switched: %s; last answers %s" % (
                rounds, [hex(a) for a in JOINTS if a not in switched],
                {hex(a): answers[a][-1:] for a in JOINTS}))

    # 4. The torque loop, timed like the client.
    counts = {a: 0 for a in JOINTS}
    others = []
    all_six = 0
    bad = []
    t_next = time.monotonic()
    for cyc in range(LOOP_CYCLES):
        cmds = []
        for k, a in enumerate(JOINTS):
            w3 = torque_word3(ABR_KP[k], ABR_CONTROL_MODE, 0)
            tau = hold_torque(k, tau0[a], pos[a], vel[a])
            cmds.append(Msg(POS_TORQUE, HOST, a, words(pos[a], 0, tau, w3)))
        port.send(cmds)
        t_write = time.monotonic()
        while time.monotonic() - t_write < READ_AFTER_S:
            time.sleep(max(0.0, READ_AFTER_S - (time.monotonic() - t_write)))
        got = port.read_now()
        seen = set()
        for m in got:
            if m.cmd == ALL_VALUES_1 and m.src in JOINTS and m.dst == HOST:
                counts[m.src] += 1
                seen.add(m.src)
                k = m.src - 0x10
                p, v, t = m.f32(1), m.f32(2), m.f32(3)
                if not (finite(p, v, t) and abs(p - NEUTRAL_DEG) < 5.0 and abs(v) < 30.0
                        and abs(t) <= PEAK_TORQUE_NM[k]):
                    bad.append("cycle %d %r p=%.3f v=%.3f t=%.3f" % (cyc, m, p, v, t))
                if finite(p, v):
                    pos[m.src], vel[m.src] = p, v
            else:
                others.append(m)
        all_six += len(seen) == 6
        t_next += LOOP_PERIOD_S
        time.sleep(max(0.0, t_next - time.monotonic()))
    for m in port.read_until(lambda g: False, 0.05):
        if m.cmd == ALL_VALUES_1 and m.src in JOINTS:
            counts[m.src] += 1
        else:
            others.append(m)
    c.check("torque loop: every 0x200 answered by exactly one 0x15 (%d per joint)" % LOOP_CYCLES,
            all(counts[a] == LOOP_CYCLES for a in JOINTS), " ".join("%x:%d" % (a, counts[a]) for a in JOINTS))
    c.check("torque loop: no other reply (no 0x16/0x17, no 0x30 error report)", not others,
            " ".join(repr(m) for m in others[:6]))
    c.check("torque loop: 0x15 position/velocity/torque finite and plausible (holding at 180 deg)", not bad,
            "; ".join(bad[:3]))
    share = all_six / LOOP_CYCLES
    c.check("torque loop: share of cycles with all six replies at 1250 us >= %.0f %%" % (100 * ALL_REPLIES_FLOOR),
            share >= ALL_REPLIES_FLOOR, "measured %.1f %% of %d cycles" % (100 * share, LOOP_CYCLES))

    # 5. Exit to position mode, then a position move.
    port.send([Msg(SWITCH_MODE_REQUEST, HOST, a, words(0)) for a in JOINTS])
    got = port.read_until(lambda g: len([m for m in g if m.cmd == SWITCH_MODE_REPLY]) >= 6, 0.5)
    rep = {m.src: m.u32(0) for m in got if m.cmd == SWITCH_MODE_REPLY and m.dst == HOST}
    c.check("exit: 0x203(0) answered by 0x204 = 1 from every joint",
            all(rep.get(a) == IN_POSITION for a in JOINTS), " ".join("%x:%s" % (a, rep.get(a)) for a in JOINTS))

    target = {a: NEUTRAL_DEG + MOVE_DEG for a in JOINTS}
    last = {}
    n_sent = n_11 = 0
    wrong = []
    implausible = []
    end = time.monotonic() + MOVE_TIME_S
    converged_at = None
    t0 = time.monotonic()
    while time.monotonic() < end:
        port.send([Msg(POSITION_COMMAND, HOST, a, words(target[a], target[a])) for a in JOINTS])
        n_sent += 6
        got = port.read_until(lambda g: len(g) >= 6, 0.1)
        for m in got:
            if m.cmd == SEND_POSITION_CURRENT and m.src in JOINTS and m.dst == HOST:
                n_11 += 1
                k = m.src - 0x10
                last[m.src] = m
                if not (finite(m.f32(0), m.f32(1), m.f32(2), m.f32(3)) and abs(m.f32(3)) <= PEAK_TORQUE_NM[k]):
                    implausible.append(repr(m))
            else:
                wrong.append(m)
        if converged_at is None and len(last) == 6 and all(
                abs(last[a].f32(1) - target[a]) < MOVE_TOL_DEG for a in JOINTS):
            converged_at = time.monotonic() - t0
        time.sleep(0.01)
    port.read_until(lambda g: False, 0.05)
    c.check("position move: every 0x10 answered by one 0x11, nothing else",
            n_11 == n_sent and not wrong, "%d sent, %d 0x11, other: %s" % (n_sent, n_11, wrong[:3]))
    c.check("position move: 0x11 words finite, torque f32[3] within the peak torque", not implausible,
            "; ".join(implausible[:3]))
    c.check("position move: 0x11 position f32[1] converges within %.1f deg of 190 in %.0f s"
            % (MOVE_TOL_DEG, MOVE_TIME_S), converged_at is not None,
            ("after %.2f s" % converged_at) if converged_at is not None else
            "last f32[1]: " + " ".join("%.3f" % last[a].f32(1) if a in last else "-" for a in JOINTS))


if __name__ == "__main__":
    sys.exit(main())
