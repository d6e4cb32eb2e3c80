#!/bin/sh
# scripts/scalar-table.sh's bad-input paths: every one exits 2 before anything runs (no run
# directory, no log appears; the build tree is one that does not exist, so a run that did
# start would fail with 1 instead), and --help exits 0.
set -u
script=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
export JACO_BUILD_DIR="$tmp/no-build"
expect() {
  want=$1; shift
  out=$("$script" "$@" 2>&1); got=$?
  if [ "$got" != "$want" ]; then echo "FAIL: scalar-table.sh $* -> $got, want $want: $out"; fail=1; fi
}
expect 0 --help
"$script" --help | grep -q "Exit codes" || { echo "FAIL: --help does not document the exit codes"; fail=1; }
expect 2 --bogus
expect 2 -o
expect 2 --runs
expect 2 --runs 0 -o "$tmp/out"
expect 2 --runs 21 -o "$tmp/out"
expect 2 --runs 2x -o "$tmp/out"
expect 2 --runs -1 -o "$tmp/out"
expect 2 --scalars "" -o "$tmp/out"
expect 2 --scalars "double half" -o "$tmp/out"
: >"$tmp/file"
expect 2 -o "$tmp/file"
expect 2 -o "$tmp/file/sub"
expect 2 -o /proc/scalar-table-test
mkdir -p "$tmp/ro" && chmod 555 "$tmp/ro"
# root writes anywhere: only where the mode is honoured is this a bad path
if [ "$(id -u)" != 0 ]; then expect 2 -o "$tmp/ro"; fi
if [ -e "$tmp/out" ] && [ -n "$(ls -A "$tmp/out")" ]; then echo "FAIL: a bad call left files in $tmp/out"; fail=1; fi
# A good call against the missing build tree runs and reports the failed runs: exit 1.
expect 1 --scalars fixed -o "$tmp/good"
[ "$fail" = 0 ] && echo "scalar-table.sh: bad inputs refused"
exit "$fail"
