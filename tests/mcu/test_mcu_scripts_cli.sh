#!/usr/bin/env bash
# The MCU's scripts and build tool on bad input: scripts/mcu-job.sh,
# bench/mcu/mcu-cost.sh and cmake/mcu_size_report.py answer --help, and exit 2
# (nothing run) when a tree, an image or a map is missing; the size report
# exits 1 on a file that is not a map and reads a real one.
# usage: test_mcu_scripts_cli.sh SOURCE_DIR [MAP_FILE]
set -u
src=$1
map=${2:-}
fail=0
check() { # expected-rc description command...
  local want=$1 what=$2; shift 2
  "$@" >/tmp/mcu-cli.$$ 2>&1
  local rc=$?
  if [ "$rc" -ne "$want" ]; then
    echo "FAIL: $what: exit $rc, expected $want"; sed 's/^/    /' /tmp/mcu-cli.$$; fail=1
  else
    echo "ok: $what (exit $rc)"
  fi
}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp" /tmp/mcu-cli.$$' EXIT
check 0 "mcu-job.sh --help" "$src/scripts/mcu-job.sh" --help
grep -q "netduinoplus2" /tmp/mcu-cli.$$ || { echo "FAIL: mcu-job.sh --help does not name the M4F board"; fail=1; }
check 2 "mcu-job.sh without trees" env JACO_BUILD_DIR="$tmp/none" JACO_ARM_BUILD_DIR="$tmp/none" \
  JACO_OUT_DIR="$tmp/out" "$src/scripts/mcu-job.sh"
[ ! -e "$tmp/out" ] || { echo "FAIL: mcu-job.sh created its output directory before refusing"; fail=1; }
check 2 "mcu-job.sh with an image the tree does not have" env JACO_ARM_BUILD_DIR="$tmp" \
  JACO_MCU_IMAGE=nonesuch JACO_OUT_DIR="$tmp/out" "$src/scripts/mcu-job.sh"
check 0 "mcu-cost.sh --help" "$src/bench/mcu/mcu-cost.sh" --help
check 2 "mcu-cost.sh without a host tree" "$src/bench/mcu/mcu-cost.sh" "$tmp" "$tmp/none"
check 0 "mcu_size_report.py --help" python3 "$src/cmake/mcu_size_report.py" --help
check 2 "mcu_size_report.py without a map" python3 "$src/cmake/mcu_size_report.py" "$tmp/missing.map"
echo "not a map" >"$tmp/bad.map"
check 1 "mcu_size_report.py on a file that is not a map" python3 "$src/cmake/mcu_size_report.py" "$tmp/bad.map"
check 2 "mcu_size_report.py without arguments" python3 "$src/cmake/mcu_size_report.py"
if [ -n "$map" ]; then
  check 0 "mcu_size_report.py on $map" python3 "$src/cmake/mcu_size_report.py" "$map"
  grep -q "jaco_core_runtime" /tmp/mcu-cli.$$ || { echo "FAIL: the report names no core module"; fail=1; }
fi
exit $fail
