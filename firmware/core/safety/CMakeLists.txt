# Safety supervisor, the final limit check and the flight recorder (freestanding).
add_library(jaco_core_safety STATIC
  src/safety_names.c
  src/safety_supervisor.c
  src/safety_limits.c
  src/safety_recorder.c)
add_library(jaco::core_safety ALIAS jaco_core_safety)
target_include_directories(jaco_core_safety PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(jaco_core_safety PUBLIC jaco::arm PRIVATE jaco::core_math)
jaco_strict_warnings(jaco_core_safety)
if(CMAKE_CROSSCOMPILING)
  target_compile_options(jaco_core_safety PRIVATE -ffreestanding)
endif()
