# Teleoperation: input scaling (eq 6.1-6.2), the mode machine of Fig 6.4 and the
# task-space reference it integrates (freestanding; docs/teleop.md).
if(NOT TARGET jaco::core_control)
  message(STATUS "core_teleop: jaco::core_control not available, skipped")
  return()
endif()
add_library(jaco_core_teleop STATIC
  src/teleop_cfg.c
  src/teleop_fingers.c
  src/teleop_fsm.c
  src/teleop_input.c
  src/teleop_quat.c
  src/teleop_ref.c
  src/teleop_step.c)
add_library(jaco::core_teleop ALIAS jaco_core_teleop)
target_include_directories(jaco_core_teleop PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(jaco_core_teleop PUBLIC jaco::core_control jaco::model PRIVATE jaco::core_math)
jaco_strict_warnings(jaco_core_teleop)
if(CMAKE_CROSSCOMPILING)
  target_compile_options(jaco_core_teleop PRIVATE -ffreestanding)
endif()
