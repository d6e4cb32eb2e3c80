# The arm's constants (jaco/arm.h): header only, used by core, rs485_proto, hostsim and tools.
add_library(jaco_arm INTERFACE)
add_library(jaco::arm ALIAS jaco_arm)
target_include_directories(jaco_arm INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
