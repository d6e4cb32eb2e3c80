#!/usr/bin/env python3
"""jaco-ros-bridge against a real roscore on 127.0.0.1 (a free port): an LCM log of jaco-fw
telemetry written here (JOINTS and STATUS at 100 Hz for 5 s, RUNNING, then cycle overruns,
then a COMM_LOSS fault) is replayed through LCM's file:// provider at recorded speed; a rospy
subscriber checks /joint_states (kinova-ros's names; positions, velocities and efforts equal
the LCM values through the map stated in docs/ros.md, written again here; the rate close to the
input's) and /diagnostics (OK, WARN, then ERROR naming the fault; the messages that do not
decode counted). Then a bridge without telemetry: STALE, and SIGTERM ends it with 0. roscore
and its children are ended by their process ids. A missing roscore, rospy or LCM module fails the test.

usage: test_ros_bridge_roscore.py --bin BUILD/bin --lcmgen BUILD/lcmgen/python
"""
import argparse
import math
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
import xmlrpc.client

RATE_HZ = 100.0
SECONDS = 5.0
N = int(RATE_HZ * SECONDS)
OVERRUN_AT = 250    # deadline_misses grows from here
FAULT_AT = 400      # state FAULT, fault COMM_LOSS (40) from here
BAD_MESSAGES = 3
# The stated map (docs/ros.md): q_urdf = s q_dh + o.
SIGN = [-1, 1, 1, 1, 1, 1]
OFFSET = [math.radians(d) for d in (0, 90, -90, 0, 180, -90)]
NAMES = [f"j2n6s300_joint_{i}" for i in range(1, 7)] + [f"j2n6s300_joint_finger_{i}" for i in range(1, 4)]


def fail(msg):
    print(f"FAIL: {msg}")
    sys.exit(1)


def joints_of(k):
    q = [0.3 * (j + 1) - 1.0 + 0.002 * k for j in range(6)]
    qd = [0.1 * (j + 1) + 0.0001 * k for j in range(6)]
    tau = [1.5 - 0.5 * j + 0.001 * k for j in range(6)]
    fingers = [10.0 + 0.1 * k, 20.0 + 0.1 * k, 30.0 + 0.1 * k]
    return q, qd, tau, fingers


def expected(k):
    q, qd, tau, fingers = joints_of(k)
    pos = [SIGN[j] * q[j] + OFFSET[j] for j in range(6)] + [math.radians(f) for f in fingers]
    vel = [SIGN[j] * qd[j] for j in range(6)] + [0.0] * 3
    eff = [SIGN[j] * tau[j] for j in range(6)] + [0.0] * 3
    return pos, vel, eff


def write_log(path, jaco, lcm):
    log = lcm.EventLog(path, "w", overwrite=True)
    t0 = 1_000_000
    # Messages that do not decode (another version of the type): counted, never published.
    for i in range(BAD_MESSAGES):
        log.write_event(t0 - 1000 + i, "JACO_FW_JOINTS", b"not a fw_joint_state_t")
    for k in range(N):
        t = t0 + int(k * 1e6 / RATE_HZ)
        q, qd, tau, fingers = joints_of(k)
        js = jaco.fw_joint_state_t()
        js.utime, js.cycle, js.state = t, k, 4 if k < FAULT_AT else 7
        js.q_rad, js.qd_rad_s, js.tau_meas_Nm = q, qd, tau
        js.q_ref_rad, js.qd_ref_rad_s, js.tau_ctrl_Nm, js.tau_cmd_Nm = q, qd, tau, tau
        js.temperature_degC, js.temperature_cycle = [float("nan")] * 6, [-1] * 6
        js.finger_pos_deg, js.finger_cmd_deg, js.finger_mask = fingers, fingers, 7
        log.write_event(t, "JACO_FW_JOINTS", js.encode())
        st = jaco.fw_status_t()
        st.utime, st.cycle = t, k
        st.state, st.fault = (4, 0) if k < FAULT_AT else (7, 40)
        st.period_ns, st.compute_ns = 2_000_000, 2_000
        st.deadline_misses = max(0, k - OVERRUN_AT + 1)
        log.write_event(t + 10, "JACO_FW_STATUS", st.encode())
    log.close()


def free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def descendants(pid):
    out, todo = [], [pid]
    while todo:
        p = todo.pop()
        try:
            with open(f"/proc/{p}/task/{p}/children") as f:
                kids = [int(x) for x in f.read().split()]
        except OSError:
            kids = []
        out += kids
        todo += kids
    return out


def end_roscore(proc):
    kids = descendants(proc.pid)
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    for pid in kids:
        for sig in (signal.SIGTERM, signal.SIGKILL):
            try:
                os.kill(pid, sig)
            except ProcessLookupError:
                break
            time.sleep(0.5)
    left = [p for p in kids if os.path.exists(f"/proc/{p}") and "zombie" not in open(f"/proc/{p}/status").read()]
    return left


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--lcmgen", required=True)
    a = ap.parse_args()
    sys.path.insert(0, a.lcmgen)
    try:
        import lcm
        import jaco
        import rospy
        from sensor_msgs.msg import JointState
        from diagnostic_msgs.msg import DiagnosticArray
    except ImportError as e:
        fail(f"{e} (scripts/deps.sh installs the ROS packages and the venv's lcm)")
    roscore = shutil.which("roscore")
    if not roscore:
        fail("roscore not found (Debian: ros-core; scripts/deps.sh installs it)")

    tmp = tempfile.mkdtemp(prefix="jaco-ros-")
    log_path = os.path.join(tmp, "telemetry.lcm")
    write_log(log_path, jaco, lcm)

    port = free_port()
    uri = f"http://127.0.0.1:{port}"
    env = dict(os.environ, ROS_MASTER_URI=uri, ROS_HOSTNAME="127.0.0.1", ROS_HOME=tmp, ROS_LOG_DIR=tmp)
    os.environ.update(ROS_MASTER_URI=uri, ROS_HOSTNAME="127.0.0.1", ROS_HOME=tmp, ROS_LOG_DIR=tmp)
    t_start = time.monotonic()
    core = subprocess.Popen([roscore, "-p", str(port)], env=env, stdout=subprocess.DEVNULL,
                            stderr=open(os.path.join(tmp, "roscore.err"), "w"))
    bridge = None
    errors = []
    try:
        master = xmlrpc.client.ServerProxy(uri)
        deadline = time.monotonic() + 60
        while True:
            try:
                master.getPid("/jaco_ros_bridge_test")
                break
            except OSError:
                if core.poll() is not None or time.monotonic() > deadline:
                    fail(f"roscore on port {port} did not come up (rc {core.poll()}): "
                         + open(os.path.join(tmp, "roscore.err")).read()[-2000:])
                time.sleep(0.2)
        t_master = time.monotonic() - t_start

        joints, diags = [], []
        lock = threading.Lock()
        rospy.init_node("jaco_ros_bridge_test", anonymous=True, disable_signals=True)
        rospy.Subscriber("/joint_states", JointState, lambda m: (lock.acquire(), joints.append(m), lock.release()),
                         queue_size=1000)
        rospy.Subscriber("/diagnostics", DiagnosticArray, lambda m: (lock.acquire(), diags.append(m), lock.release()),
                         queue_size=100)

        bridge_err = open(os.path.join(tmp, "bridge.err"), "w+")
        bridge = subprocess.Popen([os.path.join(a.bin, "jaco-ros-bridge"), "--lcm-url", f"file://{log_path}?speed=1",
                                   "--status-rate", "4", "--master-wait", "10"], env=env, stderr=bridge_err)
        try:
            rc = bridge.wait(timeout=SECONDS + 30)
        except subprocess.TimeoutExpired:
            bridge.kill()
            fail("the bridge did not end with its log")
        time.sleep(0.5)
        bridge_err.seek(0)
        err_text = bridge_err.read()
        if rc != 0:
            fail(f"bridge exit {rc}: {err_text}")
        if "a JACO_FW_JOINTS message does not decode" not in err_text:
            errors.append(f"bridge did not name the message that does not decode: {err_text!r}")
        if "end of the LCM log" not in err_text:
            errors.append(f"bridge did not report the log's end: {err_text!r}")

        with lock:
            js, ds = list(joints), list(diags)
        print(f"roscore up in {t_master:.1f} s; /joint_states {len(js)} of {N}, "
              f"/diagnostics {len(ds)}")
        # /joint_states: names, values through the stated map, consecutive input messages.
        if len(js) < N // 2:
            fail(f"only {len(js)} of {N} JointState messages arrived")
        by_pos = {}
        for k in range(N):
            by_pos[round(expected(k)[0][0], 9)] = k
        ks = []
        for m in js:
            if list(m.name) != NAMES:
                errors.append(f"names {list(m.name)}")
                break
            k = by_pos.get(round(m.position[0], 9))
            if k is None:
                errors.append(f"position[0] {m.position[0]} matches no LCM message")
                break
            pos, vel, eff = expected(k)
            for what, got, want in (("position", m.position, pos), ("velocity", m.velocity, vel),
                                    ("effort", m.effort, eff)):
                if len(got) != 9 or any(abs(g - w) > 1e-9 for g, w in zip(got, want)):
                    errors.append(f"message {k}: {what} {list(got)} != {want}")
            ks.append(k)
        if ks != sorted(ks) or len(set(ks)) != len(ks):
            errors.append("messages out of order or repeated")
        span = ks[-1] - ks[0] + 1
        if len(ks) < 0.95 * span:
            errors.append(f"{span - len(ks)} of {span} messages lost between the first and the last received")
        stamps = [m.header.stamp.to_sec() for m in js]
        rate = (len(stamps) - 1) / (stamps[-1] - stamps[0])
        print(f"/joint_states rate {rate:.2f} Hz (input {RATE_HZ:.0f} Hz), messages {ks[0]}..{ks[-1]}")
        if abs(rate - RATE_HZ) > 0.1 * RATE_HZ:
            errors.append(f"/joint_states at {rate:.1f} Hz, input {RATE_HZ:.0f} Hz")

        # /diagnostics: OK while RUNNING, WARN once overruns grow, ERROR with the fault.
        levels = []
        for d in ds:
            s = d.status[0]
            kv = {v.key: v.value for v in s.values}
            levels.append(s.level)
            if s.name != "jaco-fw: controller" or s.hardware_id != "j2n6s300":
                errors.append(f"status name {s.name!r} / {s.hardware_id!r}")
            if s.level == 2 and ("COMM_LOSS" not in s.message or kv.get("state") != "FAULT"
                                 or kv.get("fault") != "COMM_LOSS"):
                errors.append(f"ERROR status without the fault: {s.message!r} {kv}")
            if s.level == 0 and kv.get("state") != "RUNNING":
                errors.append(f"OK status in state {kv.get('state')}")
            if s.level == 1 and int(kv.get("cycle_overruns", "0")) == 0:
                errors.append(f"WARN status without overruns: {kv}")
        print(f"/diagnostics levels {levels}")
        last = {v.key: v.value for v in ds[-1].status[0].values} if ds else {}
        if last.get("decode_errors") != str(BAD_MESSAGES):
            errors.append(f"decode_errors {last.get('decode_errors')}, {BAD_MESSAGES} sent")
        for lv in (0, 1, 2):
            if lv not in levels:
                errors.append(f"no /diagnostics message of level {lv} in {levels}")
        if levels and levels[-1] != 2:
            errors.append(f"last /diagnostics level {levels[-1]}, not ERROR")
        # 4 Hz over the 5 s log.
        if not 10 <= len(ds) <= 30:
            errors.append(f"{len(ds)} /diagnostics messages over {SECONDS} s at 4 Hz")

        # No telemetry at all: STALE, and SIGTERM ends the bridge with 0.
        with lock:
            diags.clear()
        idle = subprocess.Popen([os.path.join(a.bin, "jaco-ros-bridge"), "--lcm-url", "memq://", "--status-rate", "10"],
                                env=env, stderr=subprocess.DEVNULL)
        deadline = time.monotonic() + 20
        stale = None
        while time.monotonic() < deadline and stale is None:
            time.sleep(0.1)
            with lock:
                stale = next((d.status[0] for d in diags), None)
        idle.send_signal(signal.SIGTERM)
        try:
            rc = idle.wait(timeout=5)
        except subprocess.TimeoutExpired:
            idle.kill()
            rc = "no exit within 5 s"
        if rc != 0:
            errors.append(f"bridge on SIGTERM: {rc}")
        if stale is None or stale.level != 3 or stale.message != "no JACO_FW_STATUS received":
            errors.append(f"without telemetry: {stale}")
        rospy.signal_shutdown("done")
    finally:
        if bridge and bridge.poll() is None:
            bridge.kill()
        left = end_roscore(core)
        if left:
            errors.append(f"roscore's children still running: {left}")
        shutil.rmtree(tmp, ignore_errors=True)
    if errors:
        for e in errors:
            print(f"FAIL: {e}")
        sys.exit(1)
    print("ok")


if __name__ == "__main__":
    main()
