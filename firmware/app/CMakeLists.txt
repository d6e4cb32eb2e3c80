# jaco-fw: the controller executable (Linux port + the OS-free core).
# lcmtypes/ is added after firmware/ (top-level order), so its target is
# referenced by name and resolved at generate time; our jaco_fw_*.lcm files
# guarantee it exists.
if(NOT TARGET jaco::core_runtime OR NOT TARGET jaco_port_posix)
  message(STATUS "jaco-fw: core runtime or port missing, skipped")
  return()
endif()

# Everything but main() in a library, so tests can check option handling.
add_library(jaco_fw_app STATIC src/fw_options.c src/fw_stats.c src/fw_run.c src/fw_telem_encode.c
  src/fw_telemetry.c src/fw_monitor.c)
target_include_directories(jaco_fw_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(jaco_fw_app PUBLIC jaco::core_runtime jaco::core_math jaco::port_posix jaco_lcmtypes m)
jaco_warnings(jaco_fw_app)

add_executable(jaco-fw src/fw_main.c)
target_link_libraries(jaco-fw PRIVATE jaco_fw_app)
jaco_warnings(jaco-fw)
