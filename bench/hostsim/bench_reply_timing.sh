#!/usr/bin/env bash
# Reply-timing benchmark: jaco-hostsim in realtime at 3 Mbaud with 100 us reply latency, a
# client writing 6 x 0x01 back to back every 2 ms (bench_reply_timing), for each duplex mode.
# Prints the sixth reply's delay p50/p99 against the wire-time bound and the share of
# cycles in which a read 1250 us after the write finds all six replies, with the machine's
# load around each run (a loaded machine shifts every number; targets are for an idle one).
#   bench/hostsim/bench_reply_timing.sh [CYCLES (default 2000 per phase)] [DUPLEX... (half full)]
# DUPLEX "default" runs without --duplex (for a simulator build that predates it).
# Env: JACO_BUILD_DIR (default build/), JACO_BENCH_OUT (default out/bench-reply-timing/),
#      JACO_BENCH_BAUD (3000000), JACO_BENCH_LATENCY_US (100),
#      JACO_BENCH_HOSTSIM (the simulator to measure; default the build's jaco-hostsim),
#      JACO_BENCH_RT=1: run hostsim and the client SCHED_FIFO (chrt -f 70 / 60) where
#      permitted, which shields them from the other load of a busy machine.
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
build=${JACO_BUILD_DIR:-$here/build}
out=${JACO_BENCH_OUT:-$here/out/bench-reply-timing}
cycles=${1:-2000}
shift || true
modes=("$@")
[ ${#modes[@]} -eq 0 ] && modes=(half full)
baud=${JACO_BENCH_BAUD:-3000000}
lat=${JACO_BENCH_LATENCY_US:-100}
hostsim=${JACO_BENCH_HOSTSIM:-$build/bin/jaco-hostsim}
mkdir -p "$out"
sim_prio=() cli_prio=() sched=SCHED_OTHER
if [ "${JACO_BENCH_RT:-0}" = 1 ] && command -v chrt >/dev/null && chrt -f 70 true 2>/dev/null; then
  sim_prio=(chrt -f 70) cli_prio=(chrt -f 60) sched="SCHED_FIFO (hostsim 70, client 60)"
fi
hs_pid=""
cleanup() {
  if [ -n "$hs_pid" ] && kill -0 "$hs_pid" 2>/dev/null; then kill "$hs_pid"; wait "$hs_pid" 2>/dev/null || true; fi
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# Busy share of all CPUs between two /proc/stat samples (user+nice+system+irq+softirq+steal).
cpu_sample() { awk '/^cpu /{print $2+$3+$4+$7+$8+$9, $2+$3+$4+$5+$6+$7+$8+$9}' /proc/stat; }
proc_cpu_ticks() { awk '{print $14+$15}' "/proc/$1/stat" 2>/dev/null || echo 0; }

echo "bench-reply-timing: $(uname -r), $(nproc) CPUs, $baud baud, latency $lat us, $cycles cycles per phase, $sched"
for mode in "${modes[@]}"; do
  rm -f "$out/tty"
  duplex=(--duplex "$mode")
  [ "$mode" = default ] && duplex=()
  "${sim_prio[@]}" "$hostsim" --link "$out/tty" --mode realtime --baud "$baud" --reply-latency-us "$lat" \
    "${duplex[@]}" >"$out/hostsim-$mode.txt" 2>&1 &
  hs_pid=$!
  for _ in $(seq 100); do [ -e "$out/tty" ] && break; sleep 0.05; done
  read -r busy0 total0 < <(cpu_sample)
  load0=$(cut -d' ' -f1-3 /proc/loadavg)
  hs0=$(proc_cpu_ticks "$hs_pid")
  echo "== duplex $mode (load average before: $load0)"
  "${cli_prio[@]}" "$build/bin/bench_reply_timing" --link "$out/tty" --cycles "$cycles" --baud "$baud" --latency-us "$lat" \
    --duplex "${mode/default/half}"
  read -r busy1 total1 < <(cpu_sample)
  hs1=$(proc_cpu_ticks "$hs_pid")
  awk -v b="$((busy1 - busy0))" -v t="$((total1 - total0))" -v h="$((hs1 - hs0))" -v n="$(nproc)" -v l="$(cut -d' ' -f1-3 /proc/loadavg)" \
    'BEGIN {printf "  machine: CPUs %.0f %% busy during the run (hostsim itself %.0f %% of one CPU), load average after: %s\n", 100*b/t, 100*h*n/t, l}'
  kill "$hs_pid"
  wait "$hs_pid" 2>/dev/null || true
  hs_pid=""
done
