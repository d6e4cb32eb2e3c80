# The 2 ms runtime: start-up, cycle, controlled stop (freestanding).
if(NOT TARGET jaco::core_actuator OR NOT TARGET jaco::core_control OR NOT TARGET jaco::core_teleop OR NOT TARGET jaco::core_safety)
  message(STATUS "core_runtime: a core module is missing, skipped")
  return()
endif()
add_library(jaco_core_runtime STATIC
  src/runtime_config.c
  src/runtime_startup.c
  src/runtime_cycle.c
  src/runtime_estimate.c
  src/runtime_fingers.c
  src/runtime_run.c
  src/runtime_stop.c
  src/runtime_trust.c
  src/runtime_monitor.c)
add_library(jaco::core_runtime ALIAS jaco_core_runtime)
target_include_directories(jaco_core_runtime PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(jaco_core_runtime PUBLIC jaco::core_actuator jaco::core_control jaco::core_teleop
  jaco::core_safety jaco::model jaco::rs485_proto PRIVATE jaco::core_math)
jaco_strict_warnings(jaco_core_runtime)
if(CMAKE_CROSSCOMPILING)
  target_compile_options(jaco_core_runtime PRIVATE -ffreestanding)
endif()
