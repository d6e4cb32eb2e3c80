# vm_operator_hil, inside the VM (busybox sh; jaco-vm-run): jaco-fw with hostsim
# (lockstep, over a pty) obeying a scripted pendant (jaco-pendant) on vcan0, one
# run per operator event. candump logs the whole bus of each run; the summaries,
# jaco-fw's logs, the pendant's output and hostsim's command records come back
# in /tmp/out for tests/vm/check_operator_hil.py, which decodes the bus with the
# profile's DBC. Here: the exit codes and the transitions each run must show.
#
# Environment (jaco_vm_test ENV): HOSTSIM_INI, the simulator's jaco-fw settings;
# RT_PROBE, the real-time rule's LD_PRELOAD probe.
# The operator timeouts are 500 ms here, not 25: under the VM's emulated CPU
# (TCG, about 30x slower than the host) the pendant, hostsim, jaco-fw and
# candump share one CPU, and a 25 ms timeout would trip while the pendant waits
# for it. The heartbeat-loss run shows the timeout itself. For the same reason a
# start-up exchange may take 400 ms (hostsim's first answers under a loaded host;
# below the actuators' 501 ms torque watchdog, as the runtime demands), and each
# script waits for the controller to show ARMED (it heard the switch released)
# before it enables, so a pendant whose first frames came late is not taken for
# one held down since start-up.
rc=0
fail() { echo "FAIL: $*"; rc=1; }

FW="--config $HOSTSIM_INI --clock lockstep --controller ct_joint_pd --trajectory sinusoid --rt-priority 0
    --allow-non-rt --operator-can-interface vcan0 --operator-heartbeat-timeout-ms 500
    --operator-safety-timeout-ms 500 --operator-enable-timeout-s 60 --lcm-url none
    --link-startup-timeout-ms 400"

# run NAME PENDANT_SCRIPT [jaco-fw options...]: one jaco-fw run against a fresh
# hostsim and the pendant playing the script; sets fw_rc, pendant_rc.
run() {
  name=$1 script=$2
  shift 2
  mkdir -p /tmp/work/$name
  cd /tmp/work/$name
  candump -L vcan0 >/tmp/out/$name.candump 2>/dev/null &
  cd_pid=$!
  jaco-hostsim --link tty --mode lockstep --record /tmp/out/$name.hostsim.jsonl >hostsim.txt 2>&1 &
  hs_pid=$!
  i=0
  while [ ! -e tty ] && [ $i -lt 400 ]; do sleep 0.05; i=$((i + 1)); done
  # shellcheck disable=SC2086
  env $fw_env jaco-fw $FW --device tty --fault-dump /tmp/out/$name.recorder.csv "$@" \
    >/tmp/out/$name.summary 2>/tmp/out/$name.fw.log &
  fw_pid=$!
  jaco-pendant --interface vcan0 --script "$script" >/tmp/out/$name.pendant 2>&1 &
  pd_pid=$!
  while kill -0 $pd_pid 2>/dev/null && kill -0 $fw_pid 2>/dev/null; do sleep 0.1; done
  if kill -0 $pd_pid 2>/dev/null; then
    # jaco-fw ended first: the script gets 5 s to finish, then it is stopped.
    i=0
    while kill -0 $pd_pid 2>/dev/null && [ $i -lt 50 ]; do sleep 0.1; i=$((i + 1)); done
    kill -TERM $pd_pid 2>/dev/null
    wait $pd_pid
    pendant_rc=$?
  else
    wait $pd_pid
    pendant_rc=$?
    # A pendant that gave up (a wait timed out) leaves jaco-fw waiting for it.
    [ "$pendant_rc" = 0 ] || { sleep 0.5; kill -INT $fw_pid 2>/dev/null; }
    [ -n "$after_pendant" ] && eval "$after_pendant"
  fi
  wait $fw_pid
  fw_rc=$?
  echo "$name: jaco-fw exit $fw_rc"
  # hostsim ends when jaco-fw closed the pty; bounded here so one stuck run cannot
  # hold the whole VM test.
  i=0
  while kill -0 $hs_pid 2>/dev/null && [ $i -lt 100 ]; do sleep 0.1; i=$((i + 1)); done
  if kill -0 $hs_pid 2>/dev/null; then
    echo "$name: hostsim still running 10 s after jaco-fw: stopped"
    kill -TERM $hs_pid
  fi
  wait $hs_pid
  sleep 0.2
  kill $cd_pid
  wait $cd_pid 2>/dev/null
  echo "$name: pendant exit ${pendant_rc:-none}"
  [ "$pendant_rc" = 0 ] || tail -5 /tmp/out/$name.pendant
  grep -E "^(stop|final state|start-ups|operator)" /tmp/out/$name.summary
  cd /tmp/work
}

# exits NAME FW_RC: jaco-fw exited FW_RC and the pendant's script ran to its end.
exits() {
  [ "$fw_rc" = "$2" ] || fail "$1: jaco-fw exit $fw_rc, expected $2"
  [ "$pendant_rc" = 0 ] || fail "$1: pendant exit $pendant_rc"
}

# expect NAME REGEX: jaco-fw's log (transitions) or summary must show it.
expect() {
  grep -qE "$2" /tmp/out/$1.fw.log /tmp/out/$1.summary || fail "$1: no line matching '$2'"
}

# ---- enable -> torque mode -> release -> controlled stop (no re-arm: the run ends)
cat >/tmp/work/release.txt <<'EOF'
0.2 enable released
0   wait op ARMED 60
0   enable enabled
0   wait state RUNNING 60
0.4 enable released
0   wait state SAFE 60
0.1 end
EOF
after_pendant=
# The real-time rule with the operator bus: the probe counts every call of the cycle
# thread (tests/fw/rt_probe_shim.c; AF_CAN socket I/O there is forbidden).
fw_env="LD_PRELOAD=$RT_PROBE JACO_RT_PROBE_OUT=/tmp/out/release.probe"
run release /tmp/work/release.txt --operator-rearm=false --lcm-url "file:///tmp/out/release.lcm?mode=w" \
  --operator-log /tmp/out/release.oplog
fw_env=
exits release 0
expect release "RUNNING -> STOPPING \(OP_ENABLE_RELEASED\)"
expect release "STOPPING -> SAFE \(STOP_DONE\)"
expect release "^stop +operator"

# ---- the pendant falls silent: heartbeat timeout
cat >/tmp/work/silent.txt <<'EOF'
0.2 enable released
0   wait op ARMED 60
0   enable enabled
0   wait state RUNNING 60
0.4 heartbeat off
0   wait state SAFE 60
0.1 end
EOF
run silent /tmp/work/silent.txt --operator-rearm=false
exits silent 0
expect silent "RUNNING -> STOPPING \(OP_(HEARTBEAT|SAFETY)_TIMEOUT\)"

# ---- one safety frame with a bad CRC, then one with a repeated counter
for kind in crc counter; do
  cat >/tmp/work/$kind.txt <<EOF
0.2 enable released
0   wait op ARMED 60
0   enable enabled
0   wait state RUNNING 60
0.4 corrupt $kind 1
0   wait state SAFE 60
0.1 end
EOF
  run $kind /tmp/work/$kind.txt --operator-rearm=false
  exits $kind 0
  K=$(echo $kind | tr a-z A-Z)
  expect $kind "RUNNING -> STOPPING \(OP_$K\)"
done

# ---- e-stop: stops at once and latches; enable alone does not re-arm; after the
# e-stop is released only released-then-enabled starts a new start-up.
cat >/tmp/work/estop.txt <<'EOF'
0.2 enable released
0   wait op ARMED 60
0   enable enabled
0   wait state RUNNING 60
0.4 estop pressed
0   wait op LATCHED 30
0   wait state SAFE 60
0.2 enable released
0.2 enable enabled
0.6 estop released
0   wait op DISARMED 30
0.6 enable released
0   wait op ARMED 30
0.2 enable enabled
0   wait state RUNNING 60
0.4 end
EOF
after_pendant='kill -INT $fw_pid'
run estop /tmp/work/estop.txt
after_pendant=
exits estop 0
expect estop "RUNNING -> STOPPING \(OP_ESTOP\)"
expect estop "SAFE -> INIT \(OP_REARMED\)"
expect estop "^start-ups +2"
n=$(grep -c "SAFE -> INIT (OP_REARMED)" /tmp/out/estop.fw.log)
[ "$n" = 1 ] || fail "estop: $n re-arms, expected exactly 1"

# ---- require_enable = false: torque mode without the enabling device, the e-stop
# still obeyed (and latched)
cat >/tmp/work/estoponly.txt <<'EOF'
0.2 enable released
0   wait state RUNNING 60
0.4 estop pressed
0   wait state SAFE 60
0.1 end
EOF
run estoponly /tmp/work/estoponly.txt --operator-require-enable=false --operator-rearm=false
exits estoponly 0
expect estoponly "RUNNING -> STOPPING \(OP_ESTOP\)"
expect estoponly "the e-stop alone is obeyed"

# ---- bus-off of the controller's CAN controller (an error frame on vcan, as a
# CAN controller driver reports it)
cat >/tmp/work/busoff.txt <<'EOF'
0.2 enable released
0   wait op ARMED 60
0   enable enabled
0   wait state RUNNING 60
3   end
EOF
after_pendant=
mkdir -p /tmp/work/busoff
(
  # Inject once the controller is RUNNING (the pendant prints the state it sees).
  i=0
  while ! grep -q "controller state=RUNNING" /tmp/out/busoff.pendant 2>/dev/null && [ $i -lt 1200 ]; do
    sleep 0.1; i=$((i + 1))
  done
  sleep 0.4
  cansend vcan0 20000040#0000000000000000
) &
inj_pid=$!
run busoff /tmp/work/busoff.txt --operator-rearm=false
wait $inj_pid
exits busoff 0
expect busoff "RUNNING -> STOPPING \(OP_BUS_OFF\)"

# ---- teleoperation from the pendant's axes: motion only while enabled. The pendant
# pushes x (base x, eq 6.2) while the switch is held, then releases it mid-push: the
# reference moved, and the release is the operator's stop.
cat >/tmp/work/teleop.txt <<'EOF'
0.2 enable released
0   wait op ARMED 60
0   enable enabled
0   wait state RUNNING 60
0.3 axes 300 0 0 0 0 0
1.5 enable released
0   wait state SAFE 60
0   axes 0 0 0 0 0 0
0.1 end
EOF
run teleop /tmp/work/teleop.txt --operator-rearm=false --trajectory teleop --controller nullspace_dyn \
  --teleop-source pendant --teleop-fingers off --operator-input-max-age-ms 500 --teleop-input-max-age-ms 1000
exits teleop 0
expect teleop "RUNNING -> STOPPING \(OP_ENABLE_RELEASED\)"
expect teleop "STOPPING -> SAFE \(STOP_DONE\)"
expect teleop "teleop source +pendant"
# The reference moved toward the pushed speed (eq 6.1 with the dead band: 300 -> 0.169 m/s),
# at most the bound. The run is lockstep and the push lasts 1.5 s of the VM's wall time, which
# is 100 to 400 cycles in the emulated VM: the reference, rising at a_max (0.25 m/s^2), gets to
# 0.04 .. 0.12 m/s. The speeds themselves are measured by fw_teleop_hil and the session HIL.
vmax=$(sed -n 's/^teleop reference max *|v| \([0-9.]*\) m\/s.*/\1/p' /tmp/out/teleop.summary)
echo "teleop: reference |v| max ${vmax:-none} m/s"
case "$vmax" in
  0.0[1-9]*|0.1[0-9]*) ;;
  *) fail "teleop: reference |v| max '${vmax:-none}' m/s, expected 0.01 .. 0.2" ;;
esac

# ---- nobody enables: the run ends after the enable timeout, nothing sent to the arm
cat >/tmp/work/idle.txt <<'EOF'
0   enable released
3   end
EOF
run idle /tmp/work/idle.txt --operator-enable-timeout-s 1
exits idle 1
expect idle "not enabled within"
lines=0
[ -f /tmp/out/idle.hostsim.jsonl ] && lines=$(wc -l </tmp/out/idle.hostsim.jsonl)
[ "$lines" = 0 ] || fail "idle: hostsim recorded $lines messages, expected none"

echo "operator HIL: rc $rc"
exit $rc
