# Safety supervisor, the final limit check and the flight recorder (freestanding).
# JACO_RECORDER_LEN: cycles the flight recorder keeps (512 bytes each on Cortex-M);
# a PUBLIC definition, so every translation unit that sees jc_recorder agrees on it.
set(JACO_RECORDER_LEN 256 CACHE STRING "Flight recorder depth, cycles (a power of two)")
if(NOT JACO_RECORDER_LEN MATCHES "^[1-9][0-9]*$")
  message(FATAL_ERROR "JACO_RECORDER_LEN=${JACO_RECORDER_LEN}: a positive whole number of cycles")
endif()
math(EXPR _jaco_rec_mask "${JACO_RECORDER_LEN} & (${JACO_RECORDER_LEN} - 1)")
if(NOT _jaco_rec_mask EQUAL 0)
  message(FATAL_ERROR "JACO_RECORDER_LEN=${JACO_RECORDER_LEN}: not a power of two (the ring's index is a mask)")
endif()
add_library(jaco_core_safety STATIC
  src/safety_names.c
  src/safety_supervisor.c
  src/safety_limits.c
  src/safety_recorder.c)
add_library(jaco::core_safety ALIAS jaco_core_safety)
target_include_directories(jaco_core_safety PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(jaco_core_safety PUBLIC jaco::arm PRIVATE jaco::core_math)
target_compile_definitions(jaco_core_safety PUBLIC JC_RECORDER_LEN=${JACO_RECORDER_LEN}u)
jaco_strict_warnings(jaco_core_safety)
if(CMAKE_CROSSCOMPILING)
  target_compile_options(jaco_core_safety PRIVATE -ffreestanding)
endif()
