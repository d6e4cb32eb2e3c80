# jaco-uart-bridge: the MCU's telemetry UART (jaco::telem_frame) republished on
# LCM. The tty set-up is the Linux port's serial line (raw 8N1, BOTHER rates).
if(NOT TARGET jaco::telem_frame OR NOT TARGET jaco::port_posix)
  return()
endif()
find_package(PkgConfig REQUIRED)
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)

add_library(jaco_uart_bridge STATIC uart_bridge.c uart_bridge_line.c uart_bridge_lcm.c)
target_include_directories(jaco_uart_bridge PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(jaco_uart_bridge PUBLIC jaco::telem_frame jaco::port_posix PkgConfig::LCM)
jaco_warnings(jaco_uart_bridge)
target_compile_options(jaco_uart_bridge PRIVATE -Wconversion -Wsign-conversion)

add_executable(jaco-uart-bridge jaco-uart-bridge.c)
# rs485_proto for the one baud range (RS_BAUD_MIN/MAX): the adapters are the bus dongles' chips.
target_link_libraries(jaco-uart-bridge PRIVATE jaco_uart_bridge jaco::rs485_proto m)
jaco_warnings(jaco-uart-bridge)
target_compile_options(jaco-uart-bridge PRIVATE -Wconversion -Wsign-conversion)
