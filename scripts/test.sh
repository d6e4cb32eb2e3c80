#!/usr/bin/env bash
# The whole test suite, from a fresh Debian 12 machine: installs what is missing,
# builds every tree the tests need, and runs one ctest over all of them.
#   build/            host build, warnings as errors (unit, HIL, tool tests)
#   build-asan/       rs485_proto and the core under ASan+UBSan
#   build-fuzz/       libFuzzer targets (clang-14)
#   build-arm-m4/ m7/ freestanding Cortex-M builds, run under qemu-system-arm
# Environment: JACO_FUZZ_SECONDS (default 60) bounds each fuzz run.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
"$here/scripts/deps.sh"
jobs=$(nproc)
gen=(-G Ninja)

cmake -S . -B build-asan "${gen[@]}" -DCMAKE_BUILD_TYPE=Debug -DJACO_SANITIZE=ON -DJACO_WERROR=ON \
  -DJACO_BUILD_HOSTSIM=OFF -DJACO_BUILD_FIRMWARE_PORT=OFF -DJACO_BUILD_TOOLS=OFF -DJACO_BUILD_BENCH=OFF
cmake --build build-asan -j"$jobs"

CC=clang-14 CXX=clang++-14 cmake -S . -B build-fuzz "${gen[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DJACO_BUILD_FUZZ=ON -DJACO_BUILD_TESTS=OFF -DJACO_BUILD_HOSTSIM=OFF -DJACO_BUILD_FIRMWARE_PORT=OFF \
  -DJACO_BUILD_TOOLS=OFF -DJACO_BUILD_BENCH=OFF
cmake --build build-fuzz -j"$jobs"

for cpu in m4 m7; do
  cmake -S . -B "build-arm-$cpu" "${gen[@]}" -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_TOOLCHAIN_FILE="$here/cmake/toolchain-arm-none-eabi.cmake" -DJACO_ARM_CPU=$cpu -DJACO_WERROR=ON
  cmake --build "build-arm-$cpu" -j"$jobs"
done

cmake -S . -B build "${gen[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DJACO_WERROR=ON \
  -DJACO_ASAN_BUILD_DIR="$here/build-asan" -DJACO_FUZZ_BUILD_DIR="$here/build-fuzz" \
  -DJACO_ARM_M4_BUILD_DIR="$here/build-arm-m4" -DJACO_ARM_M7_BUILD_DIR="$here/build-arm-m7" \
  -DJACO_FUZZ_SECONDS="${JACO_FUZZ_SECONDS:-60}"
cmake --build build -j"$jobs"

ctest --test-dir build --output-on-failure -j"$jobs"
