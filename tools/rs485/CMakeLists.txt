# rs485 tools, one small program per file (can-utils style), sharing one
# text format (rs485_proto's rs_text) and the hosted helpers in rs_tool.c.
if(NOT TARGET jaco::rs485_proto)
  return()
endif()

add_library(jaco_rs485_tool STATIC rs_tool.c rs_tool_capture.c rs_tool_sniff.c rs_tool_values.c)
add_library(jaco::rs485_tool ALIAS jaco_rs485_tool)
target_include_directories(jaco_rs485_tool PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# jaco::arm: the actuators' ranges rs485-encode checks values against.
target_link_libraries(jaco_rs485_tool PUBLIC jaco::rs485_proto jaco::arm)
jaco_warnings(jaco_rs485_tool)

foreach(tool rs485-decode rs485-encode rs485-budget rs485-roundtrip)
  add_executable(${tool} ${tool}.c)
  target_link_libraries(${tool} PRIVATE jaco::rs485_tool)
  jaco_warnings(${tool})
endforeach()

# The sniffer reads the dongle through the Linux port's serial line
# (termios2/BOTHER, as jaco-fw does).
if(TARGET jaco::port_posix)
  add_executable(rs485-sniff rs485-sniff.c)
  target_link_libraries(rs485-sniff PRIVATE jaco::rs485_tool jaco::port_posix)
  jaco_warnings(rs485-sniff)
endif()
