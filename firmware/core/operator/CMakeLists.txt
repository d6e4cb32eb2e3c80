# The operator bus: the profile's frames and the enable / e-stop state machine
# (freestanding; docs/can-profile.md).
add_library(jaco_core_operator STATIC
  src/operator_frames.c
  src/operator_fsm.c)
add_library(jaco::core_operator ALIAS jaco_core_operator)
target_include_directories(jaco_core_operator PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(jaco_core_operator PUBLIC jaco::core_safety PRIVATE jaco::core_math)
jaco_strict_warnings(jaco_core_operator)
if(CMAKE_CROSSCOMPILING)
  target_compile_options(jaco_core_operator PRIVATE -ffreestanding)
endif()
