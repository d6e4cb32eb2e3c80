#!/usr/bin/env bash
# jaco-fw against jaco-hostsim in lockstep, the main job's settings (config/jaco-fw-hostsim.ini,
# ct_joint_pd, the eq 5.3 sinusoid, full arm), over the pty, the simulation link's socket
# (--device simsock:PATH) and its shared-memory ring (--device sim:PATH; hostsim --link
# sim:PATH serves both) in turn, RUNS times each: prints every run's wall time and
# real-time factor, the medians and the medians of the per-round ratios socket / pty and
# ring / pty. Every run must end SAFE (exit 0) with the same tracking over the three.
#   bench/hostsim/bench_simlink_fw.sh [RUNS (default 5)] [SIMULATED_S (default 16)]
# Env: JACO_BUILD_DIR (default build/), JACO_BENCH_OUT (default out/bench-simlink-fw/).
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
build=${JACO_BUILD_DIR:-$here/build}
out=${JACO_BENCH_OUT:-$here/out/bench-simlink-fw}
runs=${1:-5}
dur=${2:-16}
bin=$build/bin
for exe in "$bin/jaco-hostsim" "$bin/jaco-fw"; do
  [ -x "$exe" ] || { echo "bench_simlink_fw: $exe not built" >&2; exit 1; }
done
mkdir -p "$out"
hs_pid=""
cleanup() {
  if [ -n "$hs_pid" ] && kill -0 "$hs_pid" 2>/dev/null; then kill "$hs_pid"; wait "$hs_pid" 2>/dev/null || true; fi
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# One job over LINK (pty, sock or ring); prints its wall seconds, fails unless it ended SAFE.
one() {
  local kind=$1 hs_link dev
  rm -f "$out/tty" "$out/sim.sock"
  case $kind in
    ring) hs_link="sim:$out/sim.sock" dev=$hs_link ;;
    sock) hs_link="sim:$out/sim.sock" dev="simsock:$out/sim.sock" ;;
    *) hs_link="$out/tty" dev=$hs_link ;;
  esac
  "$bin/jaco-hostsim" --link "$hs_link" --mode lockstep >"$out/hostsim-$kind.txt" 2>&1 &
  hs_pid=$!
  for _ in $(seq 200); do [ -e "$out/tty" ] || [ -e "$out/sim.sock" ] && break; sleep 0.02; done
  local t0 t1
  t0=$(date +%s.%N)
  "$bin/jaco-fw" --config "$here/config/jaco-fw-hostsim.ini" --device "$dev" --clock lockstep \
    --controller ct_joint_pd --trajectory sinusoid --duration "$dur" --rt-priority 0 --allow-non-rt \
    >"$out/summary-$kind.txt" 2>"$out/jaco-fw-$kind.log" || { echo "bench_simlink_fw: $kind run failed" >&2; cat "$out/summary-$kind.txt" >&2; exit 1; }
  t1=$(date +%s.%N)
  wait "$hs_pid" || true
  hs_pid=""
  grep -q '^final state *SAFE' "$out/summary-$kind.txt" || { echo "bench_simlink_fw: $kind run not SAFE" >&2; exit 1; }
  echo "$t0 $t1" | awk '{printf "%.4f", $2 - $1}'
}

median() { sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR+1)/2] : (a[NR/2] + a[NR/2+1]) / 2}'; }

echo "bench_simlink_fw: $runs runs each of a ${dur} s lockstep job, pty, socket and ring in turn, load $(cut -d' ' -f1-3 /proc/loadavg)"
sim_s=$(awk -v d="$dur" 'BEGIN{print d + 0.6}')  # the stop ramp after the duration, about 0.5 s
for f in pty sock ring ratio-sock ratio-ring; do : >"$out/$f.txt"; done
for k in $(seq "$runs"); do
  p=$(one pty); s=$(one sock); r=$(one ring)
  echo "$p" >>"$out/pty.txt"; echo "$s" >>"$out/sock.txt"; echo "$r" >>"$out/ring.txt"
  awk -v p="$p" -v s="$s" 'BEGIN{print p / s}' >>"$out/ratio-sock.txt"
  awk -v p="$p" -v r="$r" 'BEGIN{print p / r}' >>"$out/ratio-ring.txt"
  awk -v k="$k" -v p="$p" -v s="$s" -v r="$r" -v t="$sim_s" \
    'BEGIN{printf "  run %d: pty %.3f s (%.1fx real time), socket %.3f s (%.1fx), ring %.3f s (%.1fx)\n", k, p, t / p, s, t / s, r, t / r}'
done
# The tracking table (joint, RMS, max, |tau_cmd| max) is the same over the three links.
for kind in sock ring; do
  if ! diff <(grep -E '^  [1-6] ' "$out/summary-pty.txt") <(grep -E '^  [1-6] ' "$out/summary-$kind.txt") >/dev/null; then
    echo "bench_simlink_fw: the pty and $kind tracked differently (summaries in $out)" >&2
    exit 1
  fi
done
mp=$(median <"$out/pty.txt"); ms=$(median <"$out/sock.txt"); mg=$(median <"$out/ring.txt")
rs=$(median <"$out/ratio-sock.txt"); rg=$(median <"$out/ratio-ring.txt")
awk -v p="$mp" -v s="$ms" -v g="$mg" -v rs="$rs" -v rg="$rg" -v t="$sim_s" \
  'BEGIN{printf "median: pty %.3f s (%.1fx real time), socket %.3f s (%.1fx), ring %.3f s (%.1fx); speed / pty (median of the rounds): socket %.2f, ring %.2f\n", p, t / p, s, t / s, g, t / g, rs, rg}'
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
