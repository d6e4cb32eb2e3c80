# libFuzzer targets (clang only; the fuzz tree has tests off). The library
# sources are compiled into the fuzzer with its instrumentation, so the
# shared jaco_rs485_proto target stays uninstrumented for other users.
if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
  message(WARNING "JACO_BUILD_FUZZ needs clang; rs485 fuzzer not built")
  return()
endif()
add_executable(fuzz_rs485_decoder fuzz_rs485_decoder.c
  ../src/rs_msg.c ../src/rs_codec.c ../src/rs_link.c ../src/rs_plan.c
  ../src/rs_text.c ../src/rs_text_num.c)
target_include_directories(fuzz_rs485_decoder PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../include)
target_compile_options(fuzz_rs485_decoder PRIVATE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
target_link_options(fuzz_rs485_decoder PRIVATE -fsanitize=fuzzer,address,undefined)
jaco_strict_warnings(fuzz_rs485_decoder)
