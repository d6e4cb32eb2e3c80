#!/usr/bin/env bash
# The model scalar table: jaco-fw's loop with the model in double, float and fixed point
# ([model] scalar) on two runs of the eq 5.3 sinusoid (ct_joint_pd, Table 5.3 gains, 16 s,
# jaco-hostsim in lockstep):
#   main      the main job (scripts/main-job.sh): hostsim's full arm, friction
#             feed-forward from config/jaco-fw-hostsim.ini
#   modelled  the arm exactly as the model describes it (--no-friction --no-armature,
#             config/jaco-fw.ini): what is left is the model's own precision
# Prints a Markdown table: RMS and max tracking error per joint (deg), compute time per
# cycle (jaco-fw's summary: p50 and mean, us; with --runs N the run with the smallest
# mean, the one a loaded machine disturbed least; tracking is deterministic), the final
# state, and whether hostsim's command record equals the double run's.
#
# Usage: scripts/scalar-table.sh [-o DIR] [--runs N] [--scalars "double float fixed"]
#   -o DIR      where the runs go (DIR/<scenario>-<scalar>[-<run>]/), default
#               out/scalar-table (JACO_OUT_DIR overrides the default)
#   --runs N    runs per cell, 1..20 (default 1)
#   --scalars   any of double float fixed (default all three, double first: the record
#               comparison needs it)
# JACO_BUILD_DIR as for main-job.sh.
# Exit codes: 0 every run ended SAFE; 1 a run did not (its row says which); 2 usage
# (bad option, value or output directory; nothing run).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
out=${JACO_OUT_DIR:-$here/out/scalar-table}
runs=1
scalars="double float fixed"

usage() { sed -n '2,/^set -euo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'; }
die() { echo "scalar-table: $*" >&2; exit 2; }

while [ $# -gt 0 ]; do
  case "$1" in
    -h|--help) usage; exit 0 ;;
    -o) [ $# -ge 2 ] || die "-o needs a directory"; out=$2; shift 2 ;;
    --runs) [ $# -ge 2 ] || die "--runs needs a count"; runs=$2; shift 2 ;;
    --scalars) [ $# -ge 2 ] || die "--scalars needs a list"; scalars=$2; shift 2 ;;
    *) die "unknown argument '$1' (--help)" ;;
  esac
done
case "$runs" in
  ''|*[!0-9]*) die "--runs '$runs' is not a count 1..20" ;;
esac
[ "$runs" -ge 1 ] && [ "$runs" -le 20 ] || die "--runs $runs is not in 1..20"
[ -n "$scalars" ] || die "--scalars is empty"
for s in $scalars; do
  case "$s" in double|float|fixed) ;; *) die "--scalars: '$s' is not double, float or fixed" ;; esac
done
# The output directory: created (or present) and writable before anything runs.
mkdir -p "$out" 2>/dev/null || die "cannot create $out"
[ -d "$out" ] && [ -w "$out" ] || die "$out is not a writable directory"
probe="$out/.scalar-table-probe.$$"
( : >"$probe" ) 2>/dev/null || die "cannot write in $out"
rm -f "$probe"

# summary.txt -> "rms1 .. rms6|max1 .. max6|p50|mean|final"
parse_summary() {
  if [ ! -s "$1" ]; then echo "-|-|-|-|no summary (see the run's log)"; return; fi
  awk '
    /^  joint +RMS/ { t = 1; next }
    t && /^  [1-6] / { rms = rms sprintf("%s%.4f", n ? " " : "", $2); mx = mx sprintf("%s%.4f", n ? " " : "", $3); n++; if (n == 6) t = 0; next }
    /^compute / { for (i = 2; i < NF; i++) { if ($i == "p50") p50 = $(i + 1); if ($i == "mean") mean = $(i + 1) } }
    /^final state/ { final = $3 }
    END { printf "%s|%s|%s|%s|%s\n", rms, mx, p50, mean, final }' "$1"
}

rc=0
echo "| run | scalar | RMS deg, joints 1-6 | max deg, joints 1-6 | compute p50 / mean us | final | record = double's |"
echo "|---|---|---|---|---|---|---|"
for scenario in main modelled; do
  if [ "$scenario" = main ]; then
    arm=""; cfg="$here/config/jaco-fw-hostsim.ini"
  else
    arm="--no-friction --no-armature"; cfg="$here/config/jaco-fw.ini"
  fi
  for s in $scalars; do
    best=""; best_mean=""; final_all=SAFE
    for r in $(seq "$runs"); do
      dir="$out/$scenario-$s"; [ "$runs" -gt 1 ] && dir="$dir-$r"
      JACO_OUT_DIR="$dir" JACO_HOSTSIM_ARM="$arm" JACO_FW_CONFIG="$cfg" JACO_FW_ARGS="--model-scalar $s" \
        "$here/scripts/main-job.sh" >"$out/$scenario-$s-$r.log" 2>&1 || true
      row=$(parse_summary "$dir/summary.txt")
      mean=$(echo "$row" | cut -d'|' -f4)
      [ "$(echo "$row" | cut -d'|' -f5)" = SAFE ] || final_all=$(echo "$row" | cut -d'|' -f5)
      if [ -z "$best" ] || awk -v a="$mean" -v b="$best_mean" 'BEGIN { exit !(a + 0 < b + 0) }'; then
        best=$row; best_mean=$mean; best_dir=$dir
      fi
    done
    [ -n "$final_all" ] || final_all="(none)"
    [ "$final_all" = SAFE ] || rc=1
    same="-"
    ref="$out/$scenario-double"; [ "$runs" -gt 1 ] && ref="$ref-1"
    if [ "$s" != double ] && [ -e "$ref/hostsim-commands.jsonl" ]; then
      if cmp -s "$ref/hostsim-commands.jsonl" "$best_dir/hostsim-commands.jsonl"; then same=yes; else same=no; fi
    fi
    IFS='|' read -r rms mx p50 mean final <<<"$best"
    echo "| $scenario | $s | $rms | $mx | $p50 / $mean | $final_all | $same |"
  done
done
exit "$rc"
