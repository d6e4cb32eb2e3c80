# rs485_proto tests: one file per module, the tools, the fuzzer and the
# freestanding cross build.
if(NOT TARGET jaco::rs485_proto)
  return()
endif()

foreach(m msg codec link plan text)
  jaco_add_test(NAME rs485_${m} SOURCES test_rs_${m}.cpp LIBS jaco::rs485_proto
    LABELS rs485 TIMEOUT 120)
endforeach()

# Tool tests run the built binaries on small hand-written captures.
if(TARGET rs485-decode AND TARGET rs485-encode AND TARGET rs485-budget AND TARGET rs485-roundtrip)
  find_package(Python3 COMPONENTS Interpreter REQUIRED)
  add_test(NAME rs485_tools
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_rs485_tools.py
      --bin $<TARGET_FILE_DIR:rs485-decode>
      --captures ${CMAKE_CURRENT_SOURCE_DIR}/captures)
  set_tests_properties(rs485_tools PROPERTIES TIMEOUT 120 LABELS rs485)
endif()

# The sniffer: usage errors, bit-level synthesised captures for detection,
# live listening over a pty pair.
if(TARGET rs485-sniff AND TARGET rs485-decode AND TARGET rs485-encode)
  find_package(Python3 COMPONENTS Interpreter REQUIRED)
  add_test(NAME rs485_sniff
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_rs485_sniff.py
      --bin $<TARGET_FILE_DIR:rs485-sniff>)
  set_tests_properties(rs485_sniff PROPERTIES TIMEOUT 180 LABELS rs485)
endif()

# libFuzzer run in the fuzz tree (built by scripts/test.sh with clang-14).
set(JACO_FUZZ_BUILD_DIR "" CACHE PATH "Build tree configured with JACO_BUILD_FUZZ=ON")
set(JACO_FUZZ_SECONDS "60" CACHE STRING "Seconds per fuzz run")
if(JACO_FUZZ_BUILD_DIR)
  set(_corpus ${CMAKE_CURRENT_BINARY_DIR}/fuzz_rs485_corpus)
  add_test(NAME fuzz_rs485_decoder
    COMMAND ${CMAKE_COMMAND}
      -DFUZZER=${JACO_FUZZ_BUILD_DIR}/bin/fuzz_rs485_decoder
      -DSEED_DIR=${CMAKE_CURRENT_SOURCE_DIR}/corpus
      -DWORK_DIR=${_corpus}
      -DSECONDS=${JACO_FUZZ_SECONDS}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.cmake)
  math(EXPR _fuzz_timeout "${JACO_FUZZ_SECONDS} + 120")
  set_tests_properties(fuzz_rs485_decoder PROPERTIES TIMEOUT ${_fuzz_timeout} LABELS "rs485;fuzz")
endif()

# Freestanding proof: the Cortex-M4/M7 library references nothing but string.h
# functions and libgcc helpers.
find_program(JACO_ARM_NM arm-none-eabi-nm)
find_program(JACO_ARM_SIZE arm-none-eabi-size)
set(JACO_ARM_M4_BUILD_DIR "" CACHE PATH "Cross build tree for Cortex-M4")
set(JACO_ARM_M7_BUILD_DIR "" CACHE PATH "Cross build tree for Cortex-M7")
if(JACO_ARM_M4_BUILD_DIR)
  add_test(NAME rs485_freestanding_m4
    COMMAND ${CMAKE_COMMAND}
      -DLIB=${JACO_ARM_M4_BUILD_DIR}/lib/libjaco_rs485_proto.a
      -DNM=${JACO_ARM_NM} -DSIZE=${JACO_ARM_SIZE}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/check_freestanding.cmake)
  set_tests_properties(rs485_freestanding_m4 PROPERTIES TIMEOUT 60 LABELS "rs485;cross")
endif()
if(JACO_ARM_M7_BUILD_DIR)
  add_test(NAME rs485_freestanding_m7
    COMMAND ${CMAKE_COMMAND}
      -DLIB=${JACO_ARM_M7_BUILD_DIR}/lib/libjaco_rs485_proto.a
      -DNM=${JACO_ARM_NM} -DSIZE=${JACO_ARM_SIZE}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/check_freestanding.cmake)
  set_tests_properties(rs485_freestanding_m7 PROPERTIES TIMEOUT 60 LABELS "rs485;cross")
endif()
