# rs485 protocol throughput benchmark (prints numbers; not a test).
if(NOT TARGET jaco::rs485_proto)
  return()
endif()
add_executable(bench_rs485 bench_rs485.c)
target_link_libraries(bench_rs485 PRIVATE jaco::rs485_proto)
jaco_warnings(bench_rs485)
