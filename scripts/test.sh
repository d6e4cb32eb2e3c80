#!/usr/bin/env bash
# The whole test suite, from a fresh Debian 12 machine: installs what is missing,
# builds every tree the tests need, and runs one ctest over all of them.
#   build/            host build (scripts/build.sh, warnings as errors): unit, HIL, tool tests
#   build-asan/       rs485_proto and the core under ASan+UBSan
#   build-fuzz/       libFuzzer targets (clang-14)
#   build-arm-m4/ m7/ freestanding Cortex-M builds (mps2 boards), run under qemu-system-arm
#   build-arm-n2/     the Cortex-M4F netduinoplus2 board (STM32F405), the flight recorder
#                     at 128 cycles so the core fits the chip's 128 KiB SRAM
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
# About 12 s on an idle 2-core machine (the M4 tree's time: the same core, two more ELFs).
cmake -S . -B build-arm-n2 "${gen[@]}" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_TOOLCHAIN_FILE="$here/cmake/toolchain-arm-none-eabi.cmake" -DJACO_ARM_CPU=m4 -DJACO_WERROR=ON \
  -DJACO_CORTEX_M_BOARD=netduinoplus2 -DJACO_RECORDER_LEN=128
cmake --build build-arm-n2 -j"$jobs"

# The host tree with scripts/build.sh's own options (a tree setup.sh built is
# reused, not rebuilt); the other trees' directories only add their tests.
"$here/scripts/build.sh" \
  -DJACO_ASAN_BUILD_DIR="$here/build-asan" -DJACO_FUZZ_BUILD_DIR="$here/build-fuzz" \
  -DJACO_ARM_M4_BUILD_DIR="$here/build-arm-m4" -DJACO_ARM_M7_BUILD_DIR="$here/build-arm-m7" \
  -DJACO_ARM_N2_BUILD_DIR="$here/build-arm-n2" \
  -DJACO_FUZZ_SECONDS="${JACO_FUZZ_SECONDS:-60}"

ctest --test-dir build --output-on-failure -j"$jobs"
