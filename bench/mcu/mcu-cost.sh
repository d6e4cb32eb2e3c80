#!/usr/bin/env bash
# The MCU's cost per control cycle, measured in instructions: each controller's
# image (firmware/mcu: jaco-fw-mcu-cost_*.elf, mainjob*.elf) runs closed on hostsim (lockstep)
# under qemu with -icount shift=0, where one guest instruction is one ns of
# virtual time, so the runtime's own compute time (replies in -> commands out,
# the summary's "compute" line, read from the port clock) is an instruction
# count. From the worst cycle, the compute time on a 216 MHz and a 480 MHz
# Cortex-M7 at an assumed IPC (instructions per clock, default 1.0: the M7
# dual-issues, but double-precision divides and square roots take 14+ cycles
# and flash wait states are not modelled) and the share of the 2 ms period.
# Also the image's stack high-water mark and its flash and RAM.
#
# usage: bench/mcu/mcu-cost.sh [ARM_TREE [HOST_TREE]]   (defaults build-arm-m7, build)
# Environment: JACO_MCU_IPC (1.0), JACO_MCU_MACHINE (mps2-an500), JACO_MCU_COST_IMAGES
# (space-separated image names; default every mainjob* and cost_* image of the tree).
# Exit codes: 0 table printed, 1 a run failed, 2 a tree or tool is missing.
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
arm=${1:-$here/build-arm-m7}
host=${2:-$here/build}
ipc=${JACO_MCU_IPC:-1.0}
machine=${JACO_MCU_MACHINE:-mps2-an500}
case "${1:-}" in -h|--help) sed -n '2,17p' "$0" | sed 's/^# \{0,1\}//'; exit 0;; esac
for f in "$host/bin/jaco-hostsim" "$(command -v qemu-system-arm || true)"; do
  [ -n "$f" ] && [ -x "$f" ] || { echo "mcu-cost: missing $f (build the host tree; apt qemu-system-arm)" >&2; exit 2; }
done
images=${JACO_MCU_COST_IMAGES:-$( (cd "$arm/bin" 2>/dev/null && ls jaco-fw-mcu-mainjob*.elf jaco-fw-mcu-cost_*.elf 2>/dev/null || true) | sed 's/^jaco-fw-mcu-//; s/\.elf$//' | tr '\n' ' ')}
[ -n "$images" ] || { echo "mcu-cost: no jaco-fw-mcu-cost_*.elf in $arm/bin (build the Cortex-M7 tree)" >&2; exit 2; }
tmp=$(mktemp -d /tmp/jaco-mcu-cost-XXXXXX)
trap 'rm -rf "$tmp"' EXIT

printf '%-24s %10s %9s %9s  %9s %9s  %7s %7s  %7s  %s\n' image "instr mean" "p99" max "216MHz us" "480MHz us" "%2ms216" "%2ms480" "stack B" "end, RMS joints 1-6 (deg)"
rc=0
for img in $images; do
  elf=$arm/bin/jaco-fw-mcu-$img.elf
  sock=$tmp/$img.sock
  # ct_joint_pd's cost images run on the arm exactly as modelled (eq 5.3 as in
  # docs/firmware.md's "modelled" rows); the main job (friction feed-forward in its
  # configuration) and the task controllers (as the thesis experiments) on hostsim's
  # full arm.
  case "$img" in cost_ct_joint_pd*) arm_args=(--no-friction --no-armature) ;; *) arm_args=() ;; esac
  "$host/bin/jaco-hostsim" --link "sim:$sock" --mode lockstep "${arm_args[@]}" >"$tmp/$img.hs" 2>&1 &
  hs=$!
  for _ in $(seq 200); do [ -S "$sock" ] && break; sleep 0.05; done
  set +e
  timeout 900 qemu-system-arm -M "$machine" -nographic -monitor none -icount shift=0,align=off,sleep=off \
    -semihosting-config enable=on,target=native -kernel "$elf" \
    -chardev "socket,id=bus,path=$sock" -serial chardev:bus -serial null >"$tmp/$img.out" 2>"$tmp/$img.err"
  q=$?
  set -e
  wait "$hs" 2>/dev/null || true
  line=$(grep -m1 '^compute ' "$tmp/$img.out" || true)
  stack=$(awk '/stack high water/ {print $5}' "$tmp/$img.out")
  if [ "$q" -ne 0 ] || [ -z "$line" ]; then
    echo "mcu-cost: $img: qemu exit $q" >&2; tail -5 "$tmp/$img.out" >&2; rc=1; continue
  fi
  # compute  p50 X  p99 Y  p99.9 Z  max W  mean M us: us of virtual time = 1000
  # instructions; the quantiles have the histogram's 1 us grain, mean and max are exact
  # to the summary's 0.1 us.
  read -r mean p99 max < <(echo "$line" | awk '{for(i=1;i<=NF;i++){if($i=="mean")a=$(i+1);if($i=="p99")b=$(i+1);if($i=="max")c=$(i+1)} print a*1000, b*1000, c*1000}')
  rms=$(awk '/^tracking error/ {t=1; next} t && /^  [1-6] / {printf "%s ", $2} /^cycle period/ {t=0}' "$tmp/$img.out")
  end=$(awk '/^final state/ {print $3}' "$tmp/$img.out")
  awk -v n="$img" -v a="$mean" -v b="$p99" -v c="$max" -v ipc="$ipc" -v s="$stack" -v r="$end $rms" 'BEGIN {
    t216 = c / ipc / 216; t480 = c / ipc / 480;
    printf "%-24s %10d %9d %9d  %9.1f %9.1f  %6.1f%% %6.1f%%  %7s  %s\n", n, a, b, c, t216, t480, t216 / 20, t480 / 20, s, r }'
done
echo "(instructions of a cycle's compute under qemu -icount shift=0; times = the worst cycle (max) / IPC $ipc / f; $machine)"
arm-none-eabi-size "$arm"/bin/jaco-fw-mcu-*.elf 2>/dev/null | awk 'NR==1 || /cost_|mainjob/'
exit $rc
