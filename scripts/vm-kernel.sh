#!/usr/bin/env bash
# Fetches the kernel of the test VM (tests/vm/jaco-vm-run): Debian's current
# generic amd64 image, of which only boot/vmlinuz-* and the CAN modules are
# unpacked. Nothing is done when DIR already holds that package's files.
set -uo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)

usage() {
  cat <<'USAGE'
Usage: scripts/vm-kernel.sh [DIR]

Puts the test VM's kernel into DIR (default: $JACO_VM_KERNEL_DIR, else
<repo>/.cache/vm-kernel): resolves the package linux-image-amd64 depends on
(apt-cache depends), downloads it with apt-get download (no root needed) and
extracts boot/vmlinuz-* and the modules can-dev, vcan, vxcan, can, can-raw.
DIR/stamp names the package; a DIR whose stamp names the current package is
left as it is. The -cloud-amd64 image has no CAN: the generic one is used.

Exit codes: 0 done (or already there), 2 usage, 3 resolve, download or
extraction failed (the reason is printed).
USAGE
}

case ${1:-} in
  -h|--help) usage; exit 0 ;;
  -*) echo "vm-kernel: unknown option $1 (--help)" >&2; exit 2 ;;
esac
[ $# -le 1 ] || { echo "vm-kernel: one DIR at most (--help)" >&2; exit 2; }
dir=${1:-${JACO_VM_KERNEL_DIR:-$here/.cache/vm-kernel}}
fail() { echo "vm-kernel: $*" >&2; exit 3; }

mkdir -p "$dir" 2>/dev/null && [ -w "$dir" ] || { echo "vm-kernel: cannot create or write $dir" >&2; exit 2; }
dir=$(cd "$dir" && pwd)

command -v apt-cache >/dev/null && command -v apt-get >/dev/null && command -v dpkg-deb >/dev/null ||
  fail "needs apt-cache, apt-get and dpkg-deb (a Debian system)"
pkg=$(apt-cache depends linux-image-amd64 2>/dev/null | awk '/Depends: linux-image-[0-9]/{print $2; exit}')
[ -n "$pkg" ] || fail "apt-cache depends linux-image-amd64 names no linux-image-<abi>-amd64 (apt-get update?)"
ver=$(apt-cache policy "$pkg" 2>/dev/null | awk '/Candidate:/{print $2; exit}')
[ -n "$ver" ] && [ "$ver" != "(none)" ] || fail "no candidate version of $pkg (apt-get update?)"
want="$pkg $ver"

if [ -f "$dir/stamp" ] && [ "$(cat "$dir/stamp")" = "$want" ] && ls "$dir"/boot/vmlinuz-* >/dev/null 2>&1; then
  echo "vm-kernel: $dir has $want"
  exit 0
fi

deb=$(ls "$dir/${pkg}_"*"_amd64.deb" 2>/dev/null | head -n 1)
# apt-get download names the file with the version's ':' as %3a.
if [ -z "$deb" ] || ! dpkg-deb -f "$deb" Version 2>/dev/null | grep -qxF "$ver"; then
  rm -f "$dir/${pkg}_"*.deb
  echo "vm-kernel: downloading $pkg $ver (about 70 MB)"
  if ! (cd "$dir" && apt-get download -q "$pkg=$ver"); then
    # Stale package lists name a kernel the mirror no longer has: refresh them once
    # (as root, or through sudo) and ask again.
    SUDO=""
    [ "$(id -u)" -eq 0 ] || SUDO=sudo
    $SUDO apt-get update -qq || fail "apt-get download $pkg=$ver failed, and apt-get update too"
    pkg=$(apt-cache depends linux-image-amd64 2>/dev/null | awk '/Depends: linux-image-[0-9]/{print $2; exit}')
    ver=$(apt-cache policy "$pkg" 2>/dev/null | awk '/Candidate:/{print $2; exit}')
    (cd "$dir" && apt-get download -q "$pkg=$ver") || fail "apt-get download $pkg=$ver failed"
    want="$pkg $ver"
  fi
  deb=$(ls "$dir/${pkg}_"*"_amd64.deb" 2>/dev/null | head -n 1)
  [ -n "$deb" ] || fail "apt-get download left no ${pkg}_*.deb in $dir"
fi

rm -rf "$dir/boot" "$dir/lib" "$dir/stamp"
mods=(can-dev vcan vxcan can can-raw)
pats=("./boot/vmlinuz-*")
for m in "${mods[@]}"; do pats+=("*/$m.ko"); done
dpkg-deb --fsys-tarfile "$deb" | tar -x -C "$dir" --wildcards "${pats[@]}" ||
  fail "extracting ${pats[*]} from $deb failed"
ls "$dir"/boot/vmlinuz-* >/dev/null 2>&1 || fail "$deb holds no boot/vmlinuz-*"
for m in "${mods[@]}"; do
  [ -n "$(find "$dir/lib" -name "$m.ko" 2>/dev/null)" ] || fail "$deb holds no $m.ko (a kernel without CONFIG_CAN?)"
done
echo "$want" >"$dir/stamp"
# The stamp stands for the package from now on: 70 MB less in the cache.
rm -f "$deb"
echo "vm-kernel: $dir has $want ($(basename "$dir"/boot/vmlinuz-*))"
