#!/usr/bin/env bash
# One thesis experiment end to end, hardware in the loop over a pty in lockstep:
# jaco-hostsim (simulated arm) <-> jaco-fw (the firmware), then plots and a row of
# the comparison table. docs/controllers.md explains the controllers and results.
#
#   scripts/experiments/run.sh NAME [-- EXTRA jaco-fw OPTIONS]
#   NAME: 5.2       jt_pid, eq 5.1-5.2 from HOME (Fig 5.1)
#         5.3-pinv  nullspace_pinv, W = I (Fig 5.2)
#         5.3-dyn   nullspace_dyn, W = M (Fig 5.3)
#         5.4       ct_joint_pd, joint sinusoids eq 5.3 (Fig 5.4)
#         5.5       posture_ref (Fig 5.5)
#         all       the five in turn
#
# Environment:
#   JACO_BIN      directory of jaco-hostsim, jaco-fw, jaco-model, jaco-plot (default build/bin)
#   JACO_LCMTYPES generated python LCM types (default: JACO_BIN/../lcmgen/python)
#   JACO_EXP_OUT  output directory (default build/experiments): NAME/ holds fw.lcmlog,
#                 truth.lcmlog, NAME_task.png, NAME_error.png, NAME_joints.png, metrics.json,
#                 end.png and the logs of both programs; results.md gets one row per NAME
#   JACO_EXP_FF   1 (default): friction feed-forward with hostsim's default friction
#                 (Coulomb 0.5 0.5 0.4 0.2 0.2 0.2 Nm, viscous 0.3 0.3 0.2 0.05 0.05 0.05
#                 Nm s/rad), as if identified; 0: the thesis's laws without it
#   JACO_EXP_SIM  extra jaco-hostsim options (e.g. "--payload 0.5" for an unknown payload)
#
# Every limit stays as configured. The task experiments are checked on the flange
# pose ([limits] track_pos_err_max_mm / track_rot_err_max_deg), not on the IK
# joint path, which the task laws may leave by a full wrist turn in the same pose.
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
bin=${JACO_BIN:-$here/build/bin}
out_root=${JACO_EXP_OUT:-$here/build/experiments}
lcmtypes=${JACO_LCMTYPES:-$bin/../lcmgen/python}
ff=${JACO_EXP_FF:-1}
py=$here/.venv/bin/python
[ -x "$py" ] || py=python3

usage() { sed -n '2,27p' "$0" | sed 's/^# \{0,1\}//'; exit 2; }
[ $# -ge 1 ] || usage
name=$1
shift
[ "${1:-}" = "--" ] && shift

if [ "$name" = all ]; then
  rc=0
  for n in 5.2 5.3-pinv 5.3-dyn 5.4 5.5; do "$0" "$n" "$@" || rc=1; done
  exit $rc
fi

case "$name" in
  5.2)      ctrl=jt_pid;         traj=task_cubic; dur=20; task=1; fig="Fig 5.1" ;;
  5.3-pinv) ctrl=nullspace_pinv; traj=task_cubic; dur=20; task=1; fig="Fig 5.2" ;;
  5.3-dyn)  ctrl=nullspace_dyn;  traj=task_cubic; dur=20; task=1; fig="Fig 5.3" ;;
  5.4)      ctrl=ct_joint_pd;    traj=sinusoid;   dur=16; task=0; fig="Fig 5.4" ;;
  5.5)      ctrl=posture_ref;    traj=task_cubic; dur=20; task=1; fig="Fig 5.5" ;;
  -h|--help) usage ;;
  *) echo "run.sh: unknown experiment '$name' (5.2 5.3-pinv 5.3-dyn 5.4 5.5 all)" >&2; exit 2 ;;
esac

for b in jaco-hostsim jaco-fw jaco-model; do
  [ -x "$bin/$b" ] || { echo "run.sh: $bin/$b not built (scripts/build.sh, or set JACO_BIN)" >&2; exit 3; }
done

out=$out_root/$name
rm -rf "$out"
mkdir -p "$out"
link=$out/tty

fw_args=(--device "$link" --clock lockstep --allow-non-rt --controller "$ctrl" --trajectory "$traj"
         --duration "$dur" --lcm-url "file://$out/fw.lcmlog?mode=w" --fault-dump "$out/fault.csv")
if [ "$ff" = 1 ]; then
  fc=(0.5 0.5 0.4 0.2 0.2 0.2)
  fv=(0.3 0.3 0.2 0.05 0.05 0.05)
  fw_args+=(--control-friction-ff=true)
  for j in 1 2 3 4 5 6; do
    fw_args+=(--joint$j-fric-coulomb-Nm "${fc[j-1]}" --joint$j-fric-viscous-Nms-rad "${fv[j-1]}")
  done
fi

# shellcheck disable=SC2086
"$bin/jaco-hostsim" --link "$link" --mode lockstep --lcm-url "file://$out/truth.lcmlog?mode=w" \
    --snapshot "$out/end.png" ${JACO_EXP_SIM:-} > "$out/sim.out" 2>&1 &
sim=$!
for _ in $(seq 100); do [ -e "$link" ] && break; sleep 0.05; done
if [ ! -e "$link" ]; then
  echo "run.sh: jaco-hostsim did not create $link:" >&2; cat "$out/sim.out" >&2
  kill "$sim" 2>/dev/null || true; exit 3
fi
set +e
"$bin/jaco-fw" "${fw_args[@]}" "$@" > "$out/fw.out" 2> "$out/fw.err"
fw_rc=$?
set -e
# Lockstep: hostsim exits when the firmware closes the port; do not wait forever.
for _ in $(seq 100); do kill -0 "$sim" 2>/dev/null || break; sleep 0.05; done
kill "$sim" 2>/dev/null || true
wait "$sim" 2>/dev/null || true

if [ ! -s "$out/fw.lcmlog" ]; then
  echo "run.sh: $name: jaco-fw wrote no log (exit $fw_rc):" >&2; cat "$out/fw.err" >&2; exit 3
fi
ref_args=()
[ "$task" = 1 ] && ref_args=(--task-ref cubic)  # errors against the task path itself
"$py" "$here/tools/plot/jaco_plot_task.py" "$out/fw.lcmlog" -o "$out/$name" --metrics "$out/metrics.json" "${ref_args[@]}" \
    --title "$name ($ctrl, $traj, like $fig)" --jaco-model "$bin/jaco-model" --lcmtypes "$lcmtypes"
if [ -x "$bin/jaco-plot" ]; then
  "$bin/jaco-plot" "$out/fw.lcmlog" -o "$out/${name}_joints.png" --title "$name ($ctrl): joints" > /dev/null || true
fi

# One row per experiment in results.md (replaced when re-run).
table=$out_root/results.md
"$py" - "$table" "$name" "$ctrl" "$traj" "$ff" "$fw_rc" "$out/metrics.json" "${JACO_EXP_SIM:-}" <<'EOF'
import json, os, sys
table, name, ctrl, traj, ff, rc, mfile, sim = sys.argv[1:9]
m = json.load(open(mfile))
hdr = ("| experiment | controller | trajectory | friction ff | sim options | pos RMS / max / final (mm) "
       "| ori RMS / max / final (deg) | peak tau 1-6 (Nm) | deadline misses | fault | exit |\n"
       "|---|---|---|---|---|---|---|---|---|---|---|\n")
row = ("| %s | %s | %s | %s | %s | %.2f / %.2f / %.2f | %.2f / %.2f / %.2f | %s | %d | %s | %s |\n"
       % (name, ctrl, traj, "on" if ff == "1" else "off", sim or "-", m["rms_pos_mm"], m["max_pos_mm"],
          m["final_pos_mm"], m["rms_ori_deg"], m["max_ori_deg"], m["final_ori_deg"],
          " ".join("%.2f" % x for x in m["peak_tau_Nm"]), m["deadline_misses"], m["fault"] or "none", rc))
rows = []
if os.path.isfile(table):
    rows = [l for l in open(table) if l.startswith("| ") and not l.startswith("| experiment")
            and not l.startswith("| %s |" % name)]
order = ["5.2", "5.3-pinv", "5.3-dyn", "5.4", "5.5"]
rows.append(row)
rows.sort(key=lambda l: order.index(l.split("|")[1].strip()) if l.split("|")[1].strip() in order else 99)
with open(table, "w") as f:
    f.write(hdr + "".join(rows))
EOF
echo "run.sh: $name: jaco-fw exit $fw_rc; $out; table $table"
tail -n 4 "$out/fw.out" | sed 's/^/  /'
exit "$fw_rc"
