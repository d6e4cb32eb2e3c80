#!/usr/bin/env bash
# Configures and builds the host tree in build/ (executables in build/bin/).
# Extra arguments go to cmake's configure step. scripts/test.sh configures
# build/ through this script too, adding only the other trees' directories
# (they add tests, no compile option), so it reuses what setup.sh built here.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cmake -S "$here" -B "$here/build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DJACO_WERROR=ON "$@"
cmake --build "$here/build" -j"$(nproc)"
