#!/usr/bin/env bash
# Real-time benchmark: jaco-fw at 500 Hz (--clock realtime) against jaco-hostsim
# in realtime mode for 60 s, then the timing block of jaco-fw's summary:
# cycle period p50/p99/p99.9/max, wake-up latency, compute time per cycle and
# deadline misses (work ended after the next 2 ms slot).
#   bench/fw/bench_fw_realtime.sh [SECONDS] [extra jaco-fw options...]
# Env: JACO_BUILD_DIR (default build/), JACO_BENCH_OUT (default out/bench-fw/),
#      JACO_RT_CPU (pin the cycle, e.g. an isolcpus CPU; default none),
#      JACO_BENCH_BAUD (hostsim's wire pacing, default 3000000: 480 bytes per
#      cycle then take 1.6 ms of the 2 ms), JACO_BENCH_MISSES (missing reply sets in a row before COMM_LOSS, default 5
#      as on the arm; a loaded VM without PREEMPT_RT needs more to last 60 s).
# SCHED_FIFO 80 and mlockall are requested; where they are not permitted the
# run continues with --allow-non-rt and says so (numbers are then not real-time).
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
build=${JACO_BUILD_DIR:-$here/build}
out=${JACO_BENCH_OUT:-$here/out/bench-fw}
secs=${1:-60}
shift || true
mkdir -p "$out"
rm -f "$out/tty"
hs_pid=""
cleanup() {
  if [ -n "$hs_pid" ] && kill -0 "$hs_pid" 2>/dev/null; then kill "$hs_pid"; wait "$hs_pid" 2>/dev/null || true; fi
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# hostsim's full arm (friction, rotor inertia) holding the start pose with the
# computed-torque law: the whole cycle runs (model, controller, limits), and
# friction keeps the light wrist from spinning up when a cycle comes late.
# The simulator is the other end of the bus: give it real-time priority too
# (below the controller's) where permitted, or its replies come late under load.
sim_prio=()
if command -v chrt >/dev/null && chrt -f 70 true 2>/dev/null; then sim_prio=(chrt -f 70); fi
baud=${JACO_BENCH_BAUD:-3000000}
"${sim_prio[@]}" "$build/bin/jaco-hostsim" --link "$out/tty" --mode realtime --baud "$baud" \
  >"$out/hostsim.txt" 2>&1 &
hs_pid=$!
for _ in $(seq 100); do [ -e "$out/tty" ] && break; sleep 0.05; done

echo "bench-fw: simulator ${sim_prio[*]:-SCHED_OTHER}, bus paced at $baud bit/s (8N1)"
echo "bench-fw: $(uname -r), $(nproc) CPUs, $(cat /sys/kernel/realtime 2>/dev/null | sed 's/1/PREEMPT_RT/;s/0/not PREEMPT_RT/' || echo 'not PREEMPT_RT'), ${secs} s at 500 Hz"
cpu_args=()
[ -n "${JACO_RT_CPU:-}" ] && cpu_args=(--rt-cpu "$JACO_RT_CPU")
set +e
"$build/bin/jaco-fw" --device "$out/tty" --baud "$baud" --clock realtime --trajectory hold --duration "$secs" \
  --lcm-url none --rt-priority 80 --allow-non-rt --limits-max-consecutive-misses "${JACO_BENCH_MISSES:-5}" \
  "${cpu_args[@]}" "$@" >"$out/summary.txt" 2>"$out/jaco-fw.log"
rc=$?
set -e
grep '^rt:' "$out/jaco-fw.log" || true
grep -E '^(cycle period|compute|wake-up latency|slot start|deadline misses|final state|fault )' "$out/summary.txt"
grep -E '^  joint [1-6] ' "$out/summary.txt" | awk '{m+=$4} END {print "bus missing reply sets  " m}'
echo "bench-fw: jaco-fw exit $rc; full summary in $out/summary.txt"
