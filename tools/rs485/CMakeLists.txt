# rs485 tools, one small program per file (can-utils style), sharing one
# text syntax (rs_text.c).
if(NOT TARGET jaco::rs485_proto)
  return()
endif()

add_library(jaco_rs485_text STATIC rs_text.c)
add_library(jaco::rs485_text ALIAS jaco_rs485_text)
target_include_directories(jaco_rs485_text PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(jaco_rs485_text PUBLIC jaco::rs485_proto)
jaco_warnings(jaco_rs485_text)

foreach(tool rs485-decode rs485-encode rs485-budget rs485-roundtrip)
  add_executable(${tool} ${tool}.c)
  target_link_libraries(${tool} PRIVATE jaco::rs485_text)
  jaco_warnings(${tool})
endforeach()
