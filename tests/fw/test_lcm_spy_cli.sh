#!/usr/bin/env bash
# jaco-lcm-spy's paths before Java: --help, every bad URL (exit 2), no display or an X server
# that does not answer (exit 3), a missing types jar (exit 1), and a good call that reaches
# java with the URL (a stand-in java; a fake X server on loopback that only accepts).
#   test_lcm_spy_cli.sh BUILT_SCRIPT SOURCE_SCRIPT PYTHON
set -u
spy=$1 src=$2 py=$3
tmp=$(mktemp -d)
fake_x=""
trap '[ -n "$fake_x" ] && kill "$fake_x" 2>/dev/null; rm -rf "$tmp"' EXIT
fail=0
expect() {
  want=$1 pat=$2; shift 2
  out=$(timeout 20 "$spy" "$@" 2>&1 </dev/null); got=$?
  if [ "$got" != "$want" ]; then echo "FAIL: jaco-lcm-spy $* -> $got, want $want: $out"; fail=1; return; fi
  if ! grep -q -- "$pat" <<<"$out"; then echo "FAIL: jaco-lcm-spy $*: no '$pat' in: $out"; fail=1; fi
  if grep -q "Exception\|at lcm\." <<<"$out"; then echo "FAIL: jaco-lcm-spy $*: a Java trace: $out"; fail=1; fi
}

# A stand-in java that prints what it was given, and a listener where an X server would be.
cat >"$tmp/java" <<'EOF'
#!/bin/sh
echo "java-ran $*"
EOF
chmod +x "$tmp/java"
export JAVA="$tmp/java"
"$py" -c '
import socket, sys
s = socket.socket(); s.bind(("127.0.0.1", 0)); s.listen(8)
print(s.getsockname()[1], flush=True)
while True:
    s.accept()[0].close()
' >"$tmp/xport" &
fake_x=$!
for _ in $(seq 100); do [ -s "$tmp/xport" ] && break; sleep 0.05; done
xport=$(cat "$tmp/xport")
[ -n "$xport" ] && [ "$xport" -gt 6000 ] || { echo "FAIL: fake X listener did not start ($xport)"; exit 1; }
export DISPLAY="127.0.0.1:$((xport - 6000))"
unset WAYLAND_DISPLAY

expect 0 "usage: jaco-lcm-spy" --help
expect 0 "exit codes" -h
expect 2 "unknown option" --bogus
expect 2 "one LCM URL at most" udpm:// tcpq://127.0.0.1:7700
expect 2 "not an LCM URL" nonsense
expect 2 "not an LCM URL" http://127.0.0.1:80
expect 2 "udpm wants" udpm://239.255.76.67
expect 2 "udpm wants" "udpm://239.255.76.67:x?ttl=0"
expect 2 "not a multicast" "udpm://10.0.0.1:7667?ttl=0"
expect 2 "not an IPv4" "udpm://239.255.300.1:7667"
expect 2 "out of 1..65535" "udpm://239.255.76.67:70000"
expect 2 "tcpq wants" tcpq://
expect 2 "tcpq wants" tcpq://127.0.0.1
expect 2 "out of 1..65535" tcpq://127.0.0.1:0
expect 2 "only its own process" memq://
expect 2 "no such file" "file://$tmp/missing.lcmlog"
expect 2 "file wants" file://
: >"$tmp/log.lcmlog"
expect 2 "only reads" "file://$tmp/log.lcmlog?mode=w"

# Good URLs reach java with the URL, exactly once each.
for url in "udpm://239.255.76.67:7667?ttl=0" udpm:// tcpq://127.0.0.1:7700 "file://$tmp/log.lcmlog?speed=2"; do
  expect 0 "java-ran .*lcm.spy.Spy --lcm-url=$url\$" "$url"
done
expect 0 "java-ran .*--lcm-url=udpm://239.255.76.67:7667?ttl=0\$"

# The display: unset, Wayland only, malformed, no local socket, a TCP server that is gone.
(unset DISPLAY; expect 3 "DISPLAY is not set" tcpq://127.0.0.1:7700; exit "$fail") || fail=1
(unset DISPLAY; export WAYLAND_DISPLAY=wayland-0; expect 3 "XWayland" udpm://; exit "$fail") || fail=1
(export DISPLAY=garbage; expect 3 "not HOST:N" udpm://; exit "$fail") || fail=1
(export DISPLAY=:7391; expect 3 "no X server" udpm://; exit "$fail") || fail=1
kill "$fake_x"; wait "$fake_x" 2>/dev/null; fake_x=""
expect 3 "no X server answers" udpm://
# The URL is checked before the display.
(unset DISPLAY; expect 2 "only its own process" memq://; exit "$fail") || fail=1

# The types jar: the source script, unconfigured, names a jar that does not exist.
cp "$src" "$tmp/spy-src" && chmod +x "$tmp/spy-src"
"$py" -c '
import socket, sys
s = socket.socket(); s.bind(("127.0.0.1", 0)); s.listen(8)
print(s.getsockname()[1], flush=True)
while True:
    s.accept()[0].close()
' >"$tmp/xport2" &
fake_x=$!
for _ in $(seq 100); do [ -s "$tmp/xport2" ] && break; sleep 0.05; done
export DISPLAY="127.0.0.1:$(($(cat "$tmp/xport2") - 6000))"
spy="$tmp/spy-src"
expect 1 "missing (build the jaco_lcmtypes_jar" udpm://
spy=$1
JAVA="$tmp/no-such-java" expect 1 "not found" udpm://

[ "$fail" = 0 ] && echo "jaco-lcm-spy: bad inputs refused before java"
exit "$fail"
