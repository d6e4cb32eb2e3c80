# rs485_proto: the JACO2 actuator bus protocol (freestanding C11).
# Built for the host, the sanitizer and fuzz trees, and arm-none-eabi.
add_library(jaco_rs485_proto STATIC
  src/rs_msg.c
  src/rs_codec.c
  src/rs_link.c
  src/rs_plan.c
  src/rs_text.c
  src/rs_text_num.c)
add_library(jaco::rs485_proto ALIAS jaco_rs485_proto)
target_include_directories(jaco_rs485_proto PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
set_target_properties(jaco_rs485_proto PROPERTIES OUTPUT_NAME jaco_rs485_proto)
jaco_strict_warnings(jaco_rs485_proto)
if(CMAKE_CROSSCOMPILING)
  # Proof of freestanding: no hosted headers, no libc beyond string.h.
  target_compile_options(jaco_rs485_proto PRIVATE -ffreestanding)
endif()

if(JACO_BUILD_FUZZ AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/CMakeLists.txt)
  add_subdirectory(fuzz)
endif()
