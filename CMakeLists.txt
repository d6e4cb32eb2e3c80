# Kinova JACO2 real-time controller: protocol library, firmware, simulator, tools.
cmake_minimum_required(VERSION 3.20)
project(jaco2_rt VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

# Cross builds (cmake/toolchain-*.cmake) build only the freestanding parts.
if(CMAKE_CROSSCOMPILING)
  set(_jaco_host OFF)
else()
  set(_jaco_host ON)
endif()

option(JACO_BUILD_TESTS     "Build the test suite"                       ${_jaco_host})
option(JACO_BUILD_TOOLS     "Build the command-line tools"               ${_jaco_host})
option(JACO_BUILD_HOSTSIM   "Build the ODE simulator"                    ${_jaco_host})
option(JACO_BUILD_FIRMWARE_PORT "Build the Linux port and jaco-fw"       ${_jaco_host})
option(JACO_BUILD_BENCH     "Build the benchmarks (not part of CI)"      ${_jaco_host})
# With the tools: ON and roscpp missing is a configure error (scripts/deps.sh installs it).
option(JACO_BUILD_ROS_BRIDGE "Build jaco-ros-bridge (ROS 1, docs/ros.md)" ON)
option(JACO_BUILD_FUZZ      "Build libFuzzer targets (needs clang)"      OFF)
option(JACO_WERROR          "Treat warnings as errors (CI)"              OFF)
option(JACO_SANITIZE        "Build with ASan and UBSan"                  OFF)

# Every executable lands in build/bin, every library in build/lib.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(JacoWarnings)

# Bit-identical float results across x86-64 and Cortex-M need contraction off
# everywhere (docs/cortex-m.md); GNU C defaults to -ffp-contract=fast.
add_compile_options($<$<COMPILE_LANGUAGE:C>:-ffp-contract=off>)

if(JACO_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# The Python of the tools and tests: the project's venv (scripts/deps.sh: Debian's
# matplotlib and python-can, PyPI's lcm and cantools), else Debian's python3, with which
# whatever needs the venv's modules fails loudly rather than being skipped.
if(EXISTS ${CMAKE_SOURCE_DIR}/.venv/bin/python)
  set(JACO_PYTHON ${CMAKE_SOURCE_DIR}/.venv/bin/python)
else()
  set(JACO_PYTHON /usr/bin/python3)
endif()

if(JACO_BUILD_TESTS AND NOT CMAKE_CROSSCOMPILING)
  enable_testing()
  include(JacoTest)
endif()

# The arm's constants come first: rs485_proto, the core, hostsim and the tools use them.
add_subdirectory(firmware/core/arm)
add_subdirectory(rs485_proto)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/firmware/CMakeLists.txt)
  add_subdirectory(firmware)
endif()
if(NOT CMAKE_CROSSCOMPILING)
  add_subdirectory(lcmtypes)
  if(JACO_BUILD_HOSTSIM AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/hostsim/CMakeLists.txt)
    add_subdirectory(hostsim)
  endif()
  if(JACO_BUILD_TOOLS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tools/CMakeLists.txt)
    add_subdirectory(tools)
  endif()
  if(JACO_BUILD_TESTS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tests/CMakeLists.txt)
    add_subdirectory(tests)
  endif()
  if(JACO_BUILD_BENCH)
    add_subdirectory(bench)
  endif()
endif()
