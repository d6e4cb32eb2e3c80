#!/usr/bin/env bash
# The main job: jaco-fw closed on the simulated arm, end to end.
#   1. jaco-hostsim on a pty in lockstep (deterministic, faster than real time),
#   2. jaco-fw on it: start-up into torque mode, the joint sinusoid of eq 5.3
#      (A = 20 deg, T = 8 s) for 16 s simulated with the Table 5.3 computed-
#      torque gains, controlled stop,
#   3. the telemetry recorded to an LCM log, the summary printed, a PNG of
#      reference vs measured per joint (like Fig 5.4) and an OSMesa snapshot.
# Outputs go to out/main-job/ (JACO_OUT_DIR overrides); build tree build/
# (JACO_BUILD_DIR overrides).
#
#   main-job.sh [--live URL]
#
# --live URL (or JACO_LIVE_URL=URL) publishes jaco-fw's telemetry on URL too,
# for jaco-lcm-spy, while the log is written as always (jaco-fw
# --lcm-live-url): "udpm" (jaco-fw's default bus, udpm://239.255.76.67:7667?ttl=0),
# udpm://ADDR:PORT[?...], or tcpq://HOST:PORT of a running LCM TCP server
# (java -cp /usr/share/java/lcm.jar lcm.lcm.TCPService PORT). Start the viewer
# first: in lockstep the 16 s simulated pass in one to a few seconds.
# Exit code: jaco-fw's (0 = stopped in SAFE); 2 also for a bad option or live
# URL (nothing run, no output touched).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
usage() { sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; }
live=${JACO_LIVE_URL:-}
while [ $# -gt 0 ]; do
  case "$1" in
    -h|--help) usage; exit 0 ;;
    --live) [ $# -ge 2 ] || { echo "main-job: --live needs a URL (udpm, udpm://..., tcpq://HOST:PORT)" >&2; exit 2; }
            live=$2; shift 2 ;;
    --live=*) live=${1#--live=}; shift ;;
    *) echo "main-job: unknown argument '$1' (--help)" >&2; exit 2 ;;
  esac
done
case "$live" in
  "") ;;
  udpm) live="udpm://239.255.76.67:7667?ttl=0" ;;
  udpm://*) ;;
  tcpq://*)
    # The server relays: without one every live message is lost, so refuse now.
    hp=${live#tcpq://}; hp=${hp%%\?*}
    [[ $hp =~ ^([A-Za-z0-9.-]+):([0-9]+)$ ]] || { echo "main-job: --live '$live': tcpq wants tcpq://HOST:PORT" >&2; exit 2; }
    timeout 2 bash -c 'exec 3<>"/dev/tcp/$0/$1"' "${BASH_REMATCH[1]}" "${BASH_REMATCH[2]}" 2>/dev/null || {
      echo "main-job: --live '$live': no LCM TCP server on $hp (start one: java -cp /usr/share/java/lcm.jar lcm.lcm.TCPService ${BASH_REMATCH[2]})" >&2
      exit 2; } ;;
  *) echo "main-job: --live '$live': not udpm or tcpq (the log is written anyway; memq:// and file:// show nothing live)" >&2
     exit 2 ;;
esac
build=${JACO_BUILD_DIR:-$here/build}
out=${JACO_OUT_DIR:-$here/out/main-job}
bin=$build/bin
# The arm hostsim simulates: by default its full arm, with joint friction and
# rotor inertia the firmware's model does not contain; config/jaco-fw-hostsim.ini
# gives jaco-fw that friction as feed-forward. JACO_HOSTSIM_ARM="--no-friction
# --no-armature" runs the arm exactly as modelled instead.
arm_args=${JACO_HOSTSIM_ARM:-}
fw_config=${JACO_FW_CONFIG:-$here/config/jaco-fw-hostsim.ini}
# Extra jaco-fw options, appended last (they override the file): e.g.
# JACO_FW_ARGS="--model-scalar fixed" (scripts/scalar-table.sh). Empty by default.
fw_args=${JACO_FW_ARGS:-}
live_args=()
[ -z "$live" ] || live_args=(--lcm-live-url "$live")

for exe in "$bin/jaco-hostsim" "$bin/jaco-fw"; do
  [ -x "$exe" ] || { echo "main-job: $exe not built (scripts/build.sh)" >&2; exit 1; }
done
mkdir -p "$out"
rm -f "$out"/tty "$out"/*.lcmlog "$out"/*.png "$out"/*.jsonl "$out"/*.txt

hs_pid=""
cleanup() {
  if [ -n "$hs_pid" ] && kill -0 "$hs_pid" 2>/dev/null; then
    kill "$hs_pid" 2>/dev/null || true
    wait "$hs_pid" 2>/dev/null || true
  fi
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# shellcheck disable=SC2086
"$bin/jaco-hostsim" --link "$out/tty" --mode lockstep $arm_args \
  --record "$out/hostsim-commands.jsonl" --lcm-url "file://$out/hostsim-truth.lcmlog?mode=w" \
  --snapshot "$out/arm.png" >"$out/hostsim.txt" 2>&1 &
hs_pid=$!
for _ in $(seq 100); do
  [ -e "$out/tty" ] && break
  kill -0 "$hs_pid" 2>/dev/null || { cat "$out/hostsim.txt" >&2; exit 1; }
  sleep 0.05
done
[ -e "$out/tty" ] || { echo "main-job: hostsim did not create $out/tty" >&2; exit 1; }

# A simulation: no real-time scheduling needed (lockstep is paced by the bus).
set +e
# shellcheck disable=SC2086
"$bin/jaco-fw" --config "$fw_config" --device "$out/tty" --clock lockstep --controller ct_joint_pd \
  --trajectory sinusoid --duration 16 --lcm-url "file://$out/telemetry.lcmlog?mode=w" \
  --rt-priority 0 --allow-non-rt --fault-dump "$out/flight-recorder.csv" "${live_args[@]}" $fw_args \
  2>"$out/jaco-fw.log" | tee "$out/summary.txt"
rc=${PIPESTATUS[0]}
set -e
wait "$hs_pid" || true
hs_pid=""

py="$here/.venv/bin/python"
[ -x "$py" ] || py=python3
"$py" "$bin/jaco-plot" "$out/telemetry.lcmlog" -o "$out/tracking.png" \
  --title "jaco-fw on jaco-hostsim (${arm_args:-full arm}): eq 5.3 sinusoid, Table 5.3 gains, $(basename "$fw_config")" || rc=${rc:-1}

echo
echo "main-job: jaco-fw exit code $rc ($(grep -m1 '^final state' "$out/summary.txt" | awk '{print $3}'))"
echo "main-job: files in $out/"
echo "  summary.txt               the summary above"
echo "  tracking.png              reference vs measured per joint, tracking error"
echo "  arm.png                   OSMesa snapshot of the arm at the end"
echo "  telemetry.lcmlog          jaco-fw telemetry (JACO_FW_JOINTS/STATUS/EVENT), jaco-plot / lcm-logplayer"
echo "  hostsim-truth.lcmlog      simulator ground truth (JACO_SIM_TRUTH)"
echo "  hostsim-commands.jsonl    every command the simulated actuators received"
echo "  jaco-fw.log               start-up report and supervisor transitions"
[ -z "$live" ] || echo "  (telemetry also published live on $live)"
[ -e "$out/flight-recorder.csv" ] && echo "  flight-recorder.csv       last 256 cycles before the fault"
exit "$rc"
