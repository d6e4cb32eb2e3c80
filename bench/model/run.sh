#!/usr/bin/env bash
# Model benchmark with its peers (not part of CI): installs Orocos KDL (Debian) and Pinocchio
# (PyPI, in a venv under the build tree), configures the build tree with them, builds
# jaco-bench-model and runs it. Usage: bench/model/run.sh [extra benchmark args]
#   BUILD_DIR (default build) is the CMake tree to use.
set -euo pipefail
here=$(cd "$(dirname "$0")/../.." && pwd)
build=${BUILD_DIR:-build}
case "$build" in /*) ;; *) build="$here/$build" ;; esac
venv="$build/bench-venv"

if ! dpkg-query -W -f='${Status}' liborocos-kdl-dev 2>/dev/null | grep -q "install ok installed"; then
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO=sudo
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends liborocos-kdl-dev libeigen3-dev
fi
if [ ! -x "$venv/bin/cmeel" ]; then
  mkdir -p "$build"
  python3 -m venv "$venv"
  "$venv/bin/pip" install -q libpinocchio cmeel-urdfdom-headers
fi
prefix=$("$venv/bin/cmeel" cmake)

cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DJACO_BUILD_BENCH=ON \
  -DJACO_BENCH_PEERS=ON -DCMAKE_PREFIX_PATH="$prefix"
cmake --build "$build" -j"$(nproc)" --target jaco-bench-model
# Pinocchio's shared libraries live in the venv.
export LD_LIBRARY_PATH="$prefix/../..:$prefix/../../lib:${LD_LIBRARY_PATH:-}"
"$build/bin/jaco-bench-model" "$@"
