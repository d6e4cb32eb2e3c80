# bench_hostsim: real-time factor of the simulator (physics, in-process, over the pty) and
# render time per frame. Prints measured numbers; not part of the test suite.
# The ring cases drive the simulation link through jaco-fw's own port code.
if(TARGET jaco::hostsim_lib AND TARGET jaco::port_posix)
  add_executable(bench_hostsim bench_hostsim.cpp)
  target_link_libraries(bench_hostsim PRIVATE jaco::hostsim_lib jaco::port_posix jaco::rs485_proto)
  jaco_warnings(bench_hostsim)
endif()
# bench_reply_timing + bench_reply_timing.sh: when realtime replies reach a client over the
# pty, both duplex modes (prints measured numbers; not a test).
if(TARGET jaco::hostsim_lib AND TARGET jaco-hostsim)
  add_executable(bench_reply_timing bench_reply_timing.cpp)
  target_link_libraries(bench_reply_timing PRIVATE jaco::hostsim_lib jaco::rs485_proto)
  jaco_warnings(bench_reply_timing)
  file(COPY bench_reply_timing.sh DESTINATION ${CMAKE_BINARY_DIR}/bin
       FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
endif()
