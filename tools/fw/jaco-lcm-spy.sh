#!/bin/sh
# jaco-lcm-spy: Debian's lcm-spy with the project's types, so JACO_FW_* and
# JACO_SIM_TRUTH decode. Usage: jaco-lcm-spy [LCM URL] (default: udpm, like
# jaco-fw). Needs liblcm-java, libjchart2d-java and a display.
types="@JACO_TYPES_JAR@"
[ -f "$types" ] || { echo "jaco-lcm-spy: $types missing (build the jaco_lcmtypes_jar target)" >&2; exit 1; }
url=${1:-udpm://239.255.76.67:7667?ttl=0}
# Java 17 rejects the -Xincgc that Debian's wrapper passes; call the class directly.
export JDK_JAVA_OPTIONS=-XX:+IgnoreUnrecognizedVMOptions
exec java -cp "/usr/share/java/lcm.jar:/usr/share/java/jchart2d.jar:$types" lcm.spy.Spy --lcm-url="$url"
