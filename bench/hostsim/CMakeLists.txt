# bench_hostsim: real-time factor of the simulator (physics, in-process, over the pty) and
# render time per frame. Prints measured numbers; not part of the test suite.
if(TARGET jaco::hostsim_lib)
  add_executable(bench_hostsim bench_hostsim.cpp)
  target_link_libraries(bench_hostsim PRIVATE jaco::hostsim_lib jaco::rs485_proto)
  jaco_warnings(bench_hostsim)
endif()
