#!/usr/bin/env bash
# The main job on the MCU firmware: the same scenario as scripts/main-job.sh
# (ct_joint_pd on the eq 5.3 sinusoid, 16 s, hostsim's full arm with its
# friction as feed-forward, lockstep), run by the Cortex-M7 image
# jaco-fw-mcu-mainjob.elf under qemu (mps2-an500):
#   UART0 (the RS-485 bus)  -> jaco-hostsim's simulation link socket,
#   UART1 (telemetry, stop) -> a socket jaco-uart-bridge reads, republishing
#                              every message on LCM (here a file:// log),
#   semihosting console     -> console.txt (start-up lines, events, summary).
# Outputs go to out/mcu-job/ (JACO_OUT_DIR overrides): console.txt,
# telemetry.lcmlog, hostsim-commands.jsonl, tracking.png, bridge.txt. Trees:
# build/ and build-arm-m7/ (JACO_BUILD_DIR, JACO_ARM_BUILD_DIR override);
# JACO_LCM_URL publishes live instead (e.g. udpm:// for lcm-spy). The
# Cortex-M4F board: JACO_ARM_BUILD_DIR=build-arm-n2 JACO_MCU_MACHINE=netduinoplus2
# JACO_MCU_IMAGE=mainjob_float (the model in float on its single-precision FPU).
# Exit code: the image's (0 = stopped in SAFE), 2 when a tree is missing.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
case "${1:-}" in -h|--help) sed -n '2,18p' "$0" | sed 's/^# \{0,1\}//'; exit 0;; esac
build=${JACO_BUILD_DIR:-$here/build}
arm=${JACO_ARM_BUILD_DIR:-$here/build-arm-m7}
out=${JACO_OUT_DIR:-$here/out/mcu-job}
machine=${JACO_MCU_MACHINE:-mps2-an500}
elf=$arm/bin/jaco-fw-mcu-${JACO_MCU_IMAGE:-mainjob}.elf
for f in "$build/bin/jaco-hostsim" "$build/bin/jaco-uart-bridge" "$elf"; do
  [ -e "$f" ] || { echo "mcu-job: $f not built (scripts/test.sh builds both trees)" >&2; exit 2; }
done
command -v qemu-system-arm >/dev/null || { echo "mcu-job: qemu-system-arm missing (scripts/deps.sh)" >&2; exit 2; }
mkdir -p "$out"
rm -f "$out"/*.sock "$out"/*.lcmlog "$out"/*.png "$out"/*.jsonl "$out"/*.txt
url=${JACO_LCM_URL:-file://$out/telemetry.lcmlog?mode=w}

pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; wait 2>/dev/null || true; }
trap cleanup EXIT
trap 'exit 130' INT TERM

"$build/bin/jaco-hostsim" --link "sim:$out/bus.sock" --mode lockstep \
  --record "$out/hostsim-commands.jsonl" >"$out/hostsim.txt" 2>&1 &
pids+=($!)
for _ in $(seq 200); do [ -S "$out/bus.sock" ] && break; sleep 0.05; done
[ -S "$out/bus.sock" ] || { cat "$out/hostsim.txt" >&2; exit 1; }

qemu-system-arm -M "$machine" -nographic -monitor none -semihosting-config enable=on,target=native \
  -kernel "$elf" -chardev "socket,id=bus,path=$out/bus.sock" -serial chardev:bus \
  -chardev "socket,id=tel,path=$out/tel.sock,server=on,wait=on" -serial chardev:tel \
  >"$out/console.txt" 2>"$out/qemu.txt" &
qpid=$!
pids+=($qpid)
for _ in $(seq 200); do [ -S "$out/tel.sock" ] && break; sleep 0.05; done
"$build/bin/jaco-uart-bridge" --device "unix:$out/tel.sock" --lcm-url "$url" >"$out/bridge.txt" 2>&1 &
pids+=($!)
set +e
wait "$qpid"
rc=$?
set -e
wait 2>/dev/null || true
pids=()
sed -n '/=== jaco-fw summary ===/,$p' "$out/console.txt"
if [ -z "${JACO_LCM_URL:-}" ]; then
  py="$here/.venv/bin/python"
  [ -x "$py" ] || py=python3
  "$py" "$build/bin/jaco-plot" "$out/telemetry.lcmlog" -o "$out/tracking.png" \
    --title "jaco-fw-mcu ($machine, qemu) on jaco-hostsim: eq 5.3 sinusoid, Table 5.3 gains" || rc=${rc:-1}
fi
echo
echo "mcu-job: image exit code $rc; files in $out/ (console.txt, telemetry.lcmlog, tracking.png, hostsim-commands.jsonl, bridge.txt)"
exit "$rc"
