#!/usr/bin/env bash
# Tests of tests/vm/jaco-vm-run itself (and of scripts/vm-kernel.sh's bad input).
#   test_jaco_vm_run.sh usage RUNNER               bad input, no VM needed
#   test_jaco_vm_run.sh kernel-usage VM_KERNEL_SH  scripts/vm-kernel.sh's bad input
#   test_jaco_vm_run.sh fail RUNNER KDIR OUT       a failing script's rc comes back as 1
#   test_jaco_vm_run.sh hang RUNNER KDIR OUT       a hanging script ends in 4 at --timeout
set -uo pipefail
mode=${1:?mode}
run=${2:?runner}
fails=0
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# expect RC WHAT COMMAND...: the command's exit code (and, with WHAT, its stderr).
expect() {
  local want=$1 what=$2; shift 2
  "$@" >"$tmp/o" 2>"$tmp/e"
  local got=$?
  if [ "$got" -ne "$want" ]; then
    echo "FAIL: rc $got, want $want: $*"; cat "$tmp/o" "$tmp/e"; fails=$((fails + 1)); return
  fi
  if [ -n "$what" ] && ! grep -q -- "$what" "$tmp/e"; then
    echo "FAIL: stderr lacks '$what': $*"; cat "$tmp/e"; fails=$((fails + 1)); return
  fi
  echo "ok: rc $got: $*"
}

case $mode in
  usage)
    echo 'exit 0' >"$tmp/s.sh"
    mkdir -p "$tmp/k/boot"
    expect 0 "" "$run" --help
    expect 2 "no SCRIPT" "$run" --kernel-dir "$tmp/k" --out "$tmp/o1"
    expect 2 "unknown option" "$run" --bogus "$tmp/s.sh"
    expect 2 "needs a value" "$run" --out
    expect 2 "no such file" "$run" --kernel-dir "$tmp/k" --out "$tmp/o1" "$tmp/missing.sh"
    expect 2 "no --out" "$run" --kernel-dir "$tmp/k" "$tmp/s.sh"
    expect 2 "timeout" "$run" --kernel-dir "$tmp/k" --out "$tmp/o1" --timeout 0 "$tmp/s.sh"
    expect 2 "not K=V" "$run" --kernel-dir "$tmp/k" --out "$tmp/o1" --env 1x "$tmp/s.sh"
    expect 2 "not an executable" "$run" --kernel-dir "$tmp/k" --out "$tmp/o1" --exe "$tmp/none" "$tmp/s.sh"
    # The set-up: a kernel directory that does not exist, or holds no kernel.
    expect 3 "does not exist" "$run" --kernel-dir "$tmp/nokernel" --out "$tmp/o1" "$tmp/s.sh"
    expect 3 "no boot/vmlinuz" "$run" --kernel-dir "$tmp/k" --out "$tmp/o1" "$tmp/s.sh"
    touch "$tmp/k/boot/vmlinuz-0-test"
    expect 3 "can-dev.ko" "$run" --kernel-dir "$tmp/k" --out "$tmp/o1" "$tmp/s.sh"
    # Without qemu on PATH (busybox still found).
    mkdir -p "$tmp/bin" && ln -s "$(command -v busybox)" "$tmp/bin/busybox"
    expect 3 "no qemu-system-x86_64" env PATH="$tmp/bin:/usr/bin/nonexistent" /bin/bash "$run" \
      --kernel-dir "$tmp/k" --out "$tmp/o1" "$tmp/s.sh"
    # An --out that cannot be created (under a file: fails as root too) or
    # that holds someone else's files.
    for m in can-dev vcan vxcan can can-raw; do mkdir -p "$tmp/k/lib/modules/x"; : >"$tmp/k/lib/modules/x/$m.ko"; done
    : >"$tmp/afile"
    expect 2 "cannot create or write" "$run" --kernel-dir "$tmp/k" --out "$tmp/afile/out" "$tmp/s.sh"
    mkdir -p "$tmp/theirs" && : >"$tmp/theirs/keep.txt"
    expect 2 "not a jaco-vm-run directory" "$run" --kernel-dir "$tmp/k" --out "$tmp/theirs" "$tmp/s.sh"
    [ -f "$tmp/theirs/keep.txt" ] || { echo "FAIL: a foreign --out was emptied"; fails=$((fails + 1)); }
    ;;
  kernel-usage)
    # scripts/vm-kernel.sh's bad input (no download: every case stops before it).
    expect 0 "" "$run" --help
    expect 2 "unknown option" "$run" --bogus
    expect 2 "one DIR at most" "$run" "$tmp/a" "$tmp/b"
    : >"$tmp/afile"
    expect 2 "cannot create or write" "$run" "$tmp/afile/k"
    ;;
  fail)
    kdir=${3:?kernel dir} out=${4:?out}
    printf 'echo about to fail\necho partial >/tmp/out/partial.txt\nexit 7\n' >"$tmp/s.sh"
    expect 1 "rc=7" "$run" --kernel-dir "$kdir" --out "$out" --timeout 200 "$tmp/s.sh"
    grep -q '^about to fail$' "$out/console.log" || { echo "FAIL: the script's output is not in console.log"; fails=$((fails + 1)); }
    [ "$(cat "$out/partial.txt" 2>/dev/null)" = partial ] || { echo "FAIL: /tmp/out/partial.txt did not come back"; fails=$((fails + 1)); }
    ;;
  hang)
    kdir=${3:?kernel dir} out=${4:?out}
    printf 'echo hanging now\nwhile :; do sleep 1; done\n' >"$tmp/s.sh"
    expect 4 "timed out" "$run" --kernel-dir "$kdir" --out "$out" --timeout 25 "$tmp/s.sh"
    grep -q '^hanging now$' "$out/console.log" || { echo "FAIL: the script did not start before the timeout"; fails=$((fails + 1)); }
    ;;
  *) echo "unknown mode $mode"; exit 2 ;;
esac
echo "$fails failed"
[ "$fails" -eq 0 ]
