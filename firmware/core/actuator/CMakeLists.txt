# Bus master and joint map (freestanding; protocol from rs485_proto).
if(NOT TARGET jaco::model OR NOT TARGET jaco::rs485_proto)
  message(STATUS "core_actuator: jaco::model or jaco::rs485_proto missing, skipped")
  return()
endif()
add_library(jaco_core_actuator STATIC
  src/actuator_joint_map.c
  src/actuator_bus_master.c
  src/actuator_bus_guard.c)
add_library(jaco::core_actuator ALIAS jaco_core_actuator)
target_include_directories(jaco_core_actuator PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(jaco_core_actuator PUBLIC jaco::model jaco::rs485_proto PRIVATE jaco::core_math)
jaco_strict_warnings(jaco_core_actuator)
if(CMAKE_CROSSCOMPILING)
  target_compile_options(jaco_core_actuator PRIVATE -ffreestanding)
endif()
