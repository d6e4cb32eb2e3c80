#!/usr/bin/env python3
"""The operator bus of every vm_operator_hil run, decoded with the profile's DBC.

tests/vm/operator_hil.sh ran jaco-fw + hostsim against a scripted jaco-pendant
inside the VM and logged the whole bus of each run with candump. Here, on the
host: every frame decodes with tools/operator/jaco_operator.dbc, every sealed
frame's CRC-8 (recomputed here, independently of the C code) and counter hold,
and the bus shows what each operator event must cause, in order: the stop's
reason in the status and emergency frames, the re-arm only after the e-stop
was released and the switch released then enabled. Prints the reaction seen on
the bus (pendant frame -> first controller status that shows it).

usage: check_operator_hil.py --dbc FILE --dir OUT [--lcmtypes DIR]
exit: 0 all checks hold, 1 a check failed, 2 usage / missing input.
"""
import argparse
import os
import re
import sys

PENDANT, CONTROLLER = 0x10, 0x01
STATE = {"INIT": 0, "DISCOVERY": 1, "RUNNING": 4, "STOPPING": 5, "SAFE": 6, "FAULT": 7}
OP = {"WAIT": 1, "DISARMED": 2, "ARMED": 3, "ENABLED": 4, "LATCHED": 5}
REASON = {"OP_ENABLE_RELEASED": 100, "OP_ESTOP": 102, "OP_HEARTBEAT_TIMEOUT": 103, "OP_SAFETY_TIMEOUT": 104,
          "OP_COUNTER": 105, "OP_CRC": 106, "OP_BUS_OFF": 107, "OP_REARMED": 110, "OP_NOT_ENABLED": 111}
SEALED = {0x080 + CONTROLLER, 0x180 + CONTROLLER, 0x180 + PENDANT, 0x280 + PENDANT, 0x380 + PENDANT}
LINE = re.compile(r"^\((\d+\.\d+)\) (\S+) ([0-9A-F]{3}|[0-9A-F]{8})#([0-9A-F]*)$")

failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
        print("FAIL: " + what)
    return ok


def crc8(can_id, data):
    """CRC-8 SAE J1850 over the id (2 bytes, little-endian) then data: poly 0x1D, init and xorout 0xFF."""
    crc = 0xFF
    for b in bytes([can_id & 0xFF, (can_id >> 8) & 0xFF]) + bytes(data):
        crc ^= b
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ 0xFF


def read_log(path):
    frames = []
    with open(path) as f:
        for n, line in enumerate(f, 1):
            m = LINE.match(line.strip())
            if not check(m is not None, "%s:%d: not a candump -L line: %r" % (path, n, line)):
                continue
            can_id = int(m.group(3), 16)
            frames.append((float(m.group(1)), can_id, bytes.fromhex(m.group(4))))
    return frames


class Run:
    def __init__(self, db, name, frames):
        self.name = name
        self.pendant = []   # (t, decoded safety frame, raw)
        self.status = []    # (t, decoded controller status)
        self.emcy = []
        self.bad_crc = []   # pendant frames with a CRC that does not match
        self.repeats = []   # pendant safety frames whose counter repeated
        last = {}
        for t, can_id, data in frames:
            if can_id & 0x20000000:
                continue  # an error frame (the bus-off run's injection)
            msg = db.get_message_by_frame_id(can_id) if can_id in IDS else None
            if not check(msg is not None, "%s: a frame of unknown id 0x%X" % (name, can_id)):
                continue
            check(len(data) == msg.length, "%s: 0x%X with %d bytes" % (name, can_id, len(data)))
            sig = msg.decode(data, decode_choices=False)
            if can_id in SEALED:
                ok = crc8(can_id, data[:7]) == data[7]
                if can_id in (0x080 + CONTROLLER, 0x180 + CONTROLLER):
                    check(ok, "%s: controller frame 0x%X with a bad CRC" % (name, can_id))
                    if can_id in last:
                        check(data[6] == (last[can_id] + 1) & 0xFF,
                              "%s: controller counter of 0x%X jumped %d -> %d" % (name, can_id, last[can_id], data[6]))
                    last[can_id] = data[6]
                elif not ok:
                    self.bad_crc.append((t, can_id))
                elif can_id == 0x180 + PENDANT:
                    if can_id in last and data[6] == last[can_id]:
                        self.repeats.append(t)
                    last[can_id] = data[6]
            if can_id == 0x180 + PENDANT and crc8(can_id, data[:7]) == data[7]:
                self.pendant.append((t, sig))
            elif can_id == 0x180 + CONTROLLER:
                self.status.append((t, sig))
            elif can_id == 0x080 + CONTROLLER:
                self.emcy.append((t, sig))

    def first_status(self, after, pred):
        for t, s in self.status:
            if t >= after and pred(s):
                return t, s
        return None, None

    def emcy_reasons(self):
        return [s["Reason"] for _, s in self.emcy]


IDS = set()


def reaction(run, t_event, pred, what):
    t, _ = run.first_status(t_event, pred)
    if check(t is not None, "%s: no controller status after %s" % (run.name, what)):
        print("  %-8s %-34s reaction on the bus %6.1f ms" % (run.name, what, (t - t_event) * 1e3))
    return t


def stop_checks(run, reason, pendant_pred=None):
    """RUNNING with the permit, then the stop with its reason in status and EMCY, then SAFE."""
    t_run, _ = run.first_status(0, lambda s: s["State"] == STATE["RUNNING"] and s["Permit"] == 1
                                and s["OpState"] == OP["ENABLED"])
    if not check(t_run is not None, "%s: never RUNNING with the permit" % run.name):
        return
    t_stop, s = run.first_status(t_run, lambda s: s["State"] != STATE["RUNNING"])
    if not check(t_stop is not None, "%s: never left RUNNING" % run.name):
        return
    check(s["State"] in (STATE["STOPPING"], STATE["SAFE"]), "%s: left RUNNING to state %d" % (run.name, s["State"]))
    check(s["OpReason"] == REASON[reason], "%s: the stop's status shows reason %d, not %s" % (run.name, s["OpReason"], reason))
    check(s["Permit"] == 0, "%s: the permit still set in the stop" % run.name)
    check(REASON[reason] in run.emcy_reasons(), "%s: no emergency frame with %s (%s)" % (run.name, reason, run.emcy_reasons()))
    check(run.status[-1][1]["State"] == STATE["SAFE"], "%s: the last status is state %d, not SAFE" % (run.name, run.status[-1][1]["State"]))
    if pendant_pred:
        ev = [t for t, p in run.pendant if t > t_run and pendant_pred(p)]
        if check(ev, "%s: no pendant frame of the event after RUNNING" % run.name):
            reaction(run, ev[0], lambda s: s["State"] != STATE["RUNNING"], reason)
            check(ev[0] <= t_stop, "%s: the arm stopped before the event" % run.name)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--dbc", required=True)
    ap.add_argument("--dir", required=True, help="build/vm/operator_hil (the VM's /tmp/out)")
    ap.add_argument("--lcmtypes", help="lcm-gen Python types (build/lcmgen/python) for the telemetry check")
    a = ap.parse_args()
    try:
        import cantools
    except ImportError:
        print("check_operator_hil: cantools missing (scripts/deps.sh installs it into .venv)", file=sys.stderr)
        return 2
    if not os.path.isfile(a.dbc) or not os.path.isdir(a.dir):
        print("check_operator_hil: no %s or %s" % (a.dbc, a.dir), file=sys.stderr)
        return 2
    db = cantools.database.load_file(a.dbc)
    IDS.update(m.frame_id for m in db.messages)
    runs = {}
    for name in ("release", "silent", "crc", "counter", "estop", "estoponly", "busoff", "idle", "teleop"):
        path = os.path.join(a.dir, name + ".candump")
        if not check(os.path.isfile(path), "no bus log of the %s run" % name):
            continue
        runs[name] = Run(db, name, read_log(path))
        check(len(runs[name].status) > 0, "%s: no controller status frames" % name)
    if failures:
        return 1
    print("reactions seen on the bus (the pendant's frame -> the first controller status after it):")
    stop_checks(runs["release"], "OP_ENABLE_RELEASED", lambda p: p["Enable"] == 0)
    stop_checks(runs["teleop"], "OP_ENABLE_RELEASED", lambda p: p["Enable"] == 0)
    stop_checks(runs["estop"], "OP_ESTOP", lambda p: p["EStop"] == 1)
    r = runs["silent"]
    reason = next((s["OpReason"] for _, s in r.status if s["OpReason"]), 0)
    check(reason in (REASON["OP_HEARTBEAT_TIMEOUT"], REASON["OP_SAFETY_TIMEOUT"]), "silent: reason %d" % reason)
    stop_checks(r, "OP_HEARTBEAT_TIMEOUT" if reason == REASON["OP_HEARTBEAT_TIMEOUT"] else "OP_SAFETY_TIMEOUT")
    if r.pendant:
        reaction(r, r.pendant[-1][0], lambda s: s["OpReason"] == reason, "last pendant frame (timeout 500 ms)")
    r = runs["crc"]
    check(len(r.bad_crc) == 1, "crc: %d pendant frames with a bad CRC, expected 1" % len(r.bad_crc))
    stop_checks(r, "OP_CRC")
    if r.bad_crc:
        reaction(r, r.bad_crc[0][0], lambda s: s["State"] != STATE["RUNNING"], "OP_CRC")
    r = runs["counter"]
    check(len(r.repeats) == 1, "counter: %d repeated counters, expected 1" % len(r.repeats))
    stop_checks(r, "OP_COUNTER")
    if r.repeats:
        reaction(r, r.repeats[0], lambda s: s["State"] != STATE["RUNNING"], "OP_COUNTER")
    stop_checks(runs["busoff"], "OP_BUS_OFF")
    check(any(s["ErrorCode"] == 0x8140 for _, s in runs["busoff"].emcy), "busoff: no EMCY 0x8140")

    # The e-stop run: nothing restarts while the e-stop is pressed, nor before the switch
    # was released after it; the one re-arm comes after released-then-enabled.
    r = runs["estop"]
    t_press = next((t for t, p in r.pendant if p["EStop"] == 1), None)
    t_free = next((t for t, p in r.pendant if t_press and t > t_press and p["EStop"] == 0), None)
    t_rel = next((t for t, p in r.pendant if t_free and t >= t_free and p["Enable"] == 0), None)
    t_en = next((t for t, p in r.pendant if t_rel and t > t_rel and p["Enable"] == 1), None)
    if check(None not in (t_press, t_free, t_rel, t_en), "estop: the pendant's sequence is not in the log"):
        t_safe, _ = r.first_status(t_press, lambda s: s["State"] == STATE["SAFE"])
        restarts = [t for t, s in r.status if t_safe and t > t_safe and s["State"] not in (STATE["SAFE"],)]
        check(restarts and restarts[0] > t_en, "estop: the controller left SAFE before released-then-enabled")
        check(all(s["OpState"] == OP["LATCHED"] for t, s in r.status if t_press < t < t_free - 0.05 and
                  t > t_safe), "estop: not LATCHED while the e-stop was pressed")
        if restarts:
            print("  %-8s %-34s reaction on the bus %6.1f ms" % ("estop", "enable -> new start-up",
                                                                 (restarts[0] - t_en) * 1e3))
        resets = [t for t, s in r.emcy if s["ErrorCode"] == 0 and t > t_safe]
        check(len(resets) == 1 and resets[0] > t_en, "estop: %d error resets after the stop" % len(resets))
        check(any(s["State"] == STATE["RUNNING"] and s["Permit"] for t, s in r.status if t > t_en),
              "estop: not RUNNING again after the re-arm")

    # require_enable = false: RUNNING without the permit, the e-stop stops it all the same.
    r = runs["estoponly"]
    t_run, _ = r.first_status(0, lambda s: s["State"] == STATE["RUNNING"])
    if check(t_run is not None, "estoponly: never RUNNING"):
        check(all(not s["Permit"] for t, s in r.status if t <= t_run), "estoponly: permit without an enable")
        t_stop, s = r.first_status(t_run, lambda s: s["State"] != STATE["RUNNING"])
        check(t_stop is not None and s["OpReason"] == REASON["OP_ESTOP"] and s["EStopLatched"] == 1,
              "estoponly: the stop after RUNNING is not the latched e-stop")
        check(REASON["OP_ESTOP"] in r.emcy_reasons(), "estoponly: no emergency with OP_ESTOP")
        ev = [t for t, p in r.pendant if t > t_run and p["EStop"] == 1]
        if ev:
            reaction(r, ev[0], lambda s: s["State"] != STATE["RUNNING"], "OP_ESTOP, require_enable off")

    # Nobody enabled: the controller never left INIT / SAFE and never permitted.
    r = runs["idle"]
    check(all(s["State"] in (STATE["INIT"], STATE["SAFE"]) and not s["Permit"] for _, s in r.status),
          "idle: the controller left INIT / SAFE")
    check(REASON["OP_NOT_ENABLED"] in r.emcy_reasons(), "idle: no emergency with OP_NOT_ENABLED")

    # Telemetry of the release run: the operator's state in every cycle's STATUS.
    if a.lcmtypes:
        sys.path.insert(0, a.lcmtypes)
        import lcm
        from jaco import fw_status_t
        log = lcm.EventLog(os.path.join(a.dir, "release.lcm"), "r")
        st = [fw_status_t.decode(e.data) for e in log if e.channel == "JACO_FW_STATUS"]
        running = [s for s in st if s.state == STATE["RUNNING"]]
        check(running and all(s.op_state == OP["ENABLED"] and s.op_flags & 1 for s in running),
              "release: STATUS in RUNNING without op_state ENABLED and the permit flag")
        check(st and st[-1].op_reason == REASON["OP_ENABLE_RELEASED"], "release: the last STATUS's op_reason")
        print("  telemetry: %d STATUS messages, %d in RUNNING, op_state and op_reason as on the bus" % (len(st), len(running)))
    # jaco-fw's own log of the operator bus ([operator] log): candump -l lines, every frame
    # it received and sent. Each direction in the order candump saw it on the bus (the CAN
    # thread logs a read and a write when it does them, so the two interleave differently).
    path = os.path.join(a.dir, "release.oplog")
    if check(os.path.isfile(path), "release: no operator log of jaco-fw"):
        mine = [(i, d) for _, i, d in read_log(path)]
        bus = [(i, d) for _, i, d in read_log(os.path.join(a.dir, "release.candump"))]
        for what, sent in (("sent", True), ("received", False)):
            side = [f for f in mine if (f[0] & 0x7F == CONTROLLER) == sent]
            k = 0
            for f in bus:
                if k < len(side) and f == side[k]:
                    k += 1
            check(len(side) > 50 and k == len(side),
                  "release: jaco-fw's operator log, %s frame %d of %d not on the bus in order" % (what, k + 1, len(side)))
        sent = sum(1 for i, _ in mine if i & 0x7F == CONTROLLER)
        print("  jaco-fw's operator log: %d frames (%d sent, %d received), each direction on the bus in order" %
              (len(mine), sent, len(mine) - sent))

    # The real-time rule in the release run (LD_PRELOAD probe on the cycle thread).
    probe = {}
    path = os.path.join(a.dir, "release.probe")
    if check(os.path.isfile(path), "release: no probe counts"):
        for line in open(path):
            k, v = line.split()
            probe[k] = int(v)
        forbidden = ["malloc", "calloc", "realloc", "free", "memalign", "pthread_mutex_lock", "pthread_mutex_trylock",
                     "pthread_cond_wait", "sem_wait", "open", "close", "stdio", "sleep_other", "poll_other",
                     "socket_io", "futex_other", "syscall_other", "can_io"]
        for k in forbidden:
            check(probe.get(k) == 0, "release: %s called %s times on the cycle thread" % (k, probe.get(k)))
        check(probe.get("bus_write", 0) > 100 and probe.get("bus_read", 0) > 100,
              "release: the probe saw no bus I/O of the cycle thread (%s)" % probe)
        rx = sum(1 for t, p in runs["release"].pendant)
        print("  real-time rule: cycle thread bus writes %d, reads %d, forbidden calls 0, CAN socket calls %d; "
              "%d pendant safety frames on the bus" % (probe.get("bus_write", 0), probe.get("bus_read", 0),
                                                       probe.get("can_io", -1), rx))
    print("%d checks failed" % len(failures))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
