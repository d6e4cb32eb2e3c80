#!/usr/bin/env bash
# jaco-lcm-spy: Debian's lcm-spy with the project's types, so JACO_FW_* and
# JACO_SIM_TRUTH decode. The URL and the display are checked before Java
# starts: a wrong one gives a line and an exit code, not a stack trace or an
# empty window.
set -u
types="@JACO_TYPES_JAR@"
default_url="udpm://239.255.76.67:7667?ttl=0"

usage() {
  cat <<EOF
usage: jaco-lcm-spy [LCM_URL]

Shows every LCM channel's messages and rates, decoded with the project's types
(lcmtypes/). LCM_URL (default $default_url, jaco-fw's default):
  udpm://ADDR:PORT[?ttl=N...]   UDP multicast, ADDR in 224.0.0.0/4 (jaco-fw's default bus)
  tcpq://HOST:PORT              an LCM TCP server (java -cp /usr/share/java/lcm.jar
                                lcm.lcm.TCPService PORT), as scripts/main-job.sh --live uses
  file://PATH[?speed=S]         replay a log (jaco-fw --lcm-url file://..., lcm-logger)
memq:// is refused: it reaches only its own process.
Needs an X display (DISPLAY; under Wayland, XWayland's), liblcm-java and
libjchart2d-java. JAVA names the java to run (default: java).

exit codes: 0 lcm-spy closed (or --help), 1 types jar or java missing,
  2 bad usage or URL, 3 no reachable X display; else lcm-spy's own code.
EOF
}

die() { echo "jaco-lcm-spy: $2" >&2; exit "$1"; }

case "${1-}" in
  -h|--help) usage; exit 0 ;;
  -*) die 2 "unknown option '$1' (try --help)" ;;
esac
[ $# -le 1 ] || die 2 "one LCM URL at most, got $# arguments (try --help)"
url=${1:-$default_url}

port_ok() { [[ $1 =~ ^[0-9]{1,5}$ ]] && [ "$1" -ge 1 ] && [ "$1" -le 65535 ]; }

# The URL: the forms Java's LCM accepts, each with the parts it needs.
case "$url" in
  udpm://*)
    rest=${url#udpm://}; addr=${rest%%\?*}
    if [ -n "$addr" ]; then
      [[ $addr =~ ^([0-9]{1,3})\.([0-9]{1,3})\.([0-9]{1,3})\.([0-9]{1,3}):([0-9]+)$ ]] ||
        die 2 "'$url': udpm wants udpm://ADDR:PORT (e.g. $default_url)"
      a=${BASH_REMATCH[1]}
      for o in "${BASH_REMATCH[@]:2:3}"; do [ "$o" -le 255 ] || die 2 "'$url': $addr is not an IPv4 address"; done
      [ "$a" -ge 224 ] && [ "$a" -le 239 ] || die 2 "'$url': $addr is not a multicast address (224.0.0.0/4)"
      port=${BASH_REMATCH[5]}
      port_ok "$port" || die 2 "'$url': port $port out of 1..65535"
    fi ;;
  tcpq://*)
    rest=${url#tcpq://}; hp=${rest%%\?*}
    [[ $hp =~ ^([A-Za-z0-9.-]+):([0-9]+)$ ]] || die 2 "'$url': tcpq wants tcpq://HOST:PORT (e.g. tcpq://127.0.0.1:7700)"
    port=${BASH_REMATCH[2]}
    port_ok "$port" || die 2 "'$url': port $port out of 1..65535" ;;
  file://*)
    rest=${url#file://}; path=${rest%%\?*}
    [ -n "$path" ] || die 2 "'$url': file wants file://PATH of a log"
    case "$rest" in *mode=w*|*mode=a*) die 2 "'$url': lcm-spy only reads a log (no mode=w/a)" ;; esac
    [ -f "$path" ] || die 2 "'$url': $path: no such file"
    [ -r "$path" ] || die 2 "'$url': $path: not readable" ;;
  memq://*) die 2 "'$url': memq:// reaches only its own process; use udpm:// or tcpq://" ;;
  *) die 2 "'$url': not an LCM URL (udpm://, tcpq://, file://; try --help)" ;;
esac

# The display: Java's lcm-spy draws with X11 (XWayland under Wayland).
if [ -z "${DISPLAY-}" ]; then
  if [ -n "${WAYLAND_DISPLAY-}" ]; then
    die 3 "DISPLAY is not set (WAYLAND_DISPLAY is, but lcm-spy needs X11: start XWayland)"
  fi
  die 3 "no display: DISPLAY is not set (lcm-spy is a window; log instead with lcm-logger URL FILE)"
fi
[[ $DISPLAY =~ ^([^:]*):([0-9]+)(\.[0-9]+)?$ ]] || die 3 "DISPLAY='$DISPLAY' is not HOST:N[.S]"
xhost=${BASH_REMATCH[1]}; xnum=${BASH_REMATCH[2]}
case "$xhost" in
  ""|unix)
    [ -S "/tmp/.X11-unix/X$xnum" ] || die 3 "DISPLAY='$DISPLAY': no X server (no /tmp/.X11-unix/X$xnum)" ;;
  *)
    # TCP display (ssh -X): port 6000 + N answers within 2 s, or there is no server.
    xport=$((6000 + xnum))
    timeout 2 bash -c 'exec 3<>"/dev/tcp/$0/$1"' "$xhost" "$xport" 2>/dev/null ||
      die 3 "DISPLAY='$DISPLAY': no X server answers on $xhost:$xport" ;;
esac

[ -f "$types" ] || die 1 "$types missing (build the jaco_lcmtypes_jar target)"
java=${JAVA:-java}
command -v "$java" >/dev/null 2>&1 || die 1 "'$java' not found (apt-get install default-jre liblcm-java libjchart2d-java)"
for jar in /usr/share/java/lcm.jar /usr/share/java/jchart2d.jar; do
  [ -f "$jar" ] || die 1 "$jar missing (apt-get install liblcm-java libjchart2d-java)"
done
# Java 17 rejects the -Xincgc that Debian's wrapper passes; call the class directly.
export JDK_JAVA_OPTIONS=-XX:+IgnoreUnrecognizedVMOptions
exec "$java" -cp "/usr/share/java/lcm.jar:/usr/share/java/jchart2d.jar:$types" lcm.spy.Spy --lcm-url="$url"
