# Cross-target proof of the firmware core, registered in the host tree when scripts/test.sh
# passes the Cortex-M trees: the model self-test under qemu must print exactly what the host
# prints, the Cortex-M fixed library must be integer only, the Cortex-M port's clock
# must run at the host's rate, and its UART services must carry bytes, telemetry frames
# and stop requests to and from the host over Unix sockets.
set(JACO_ARM_M4_BUILD_DIR "" CACHE PATH "Cortex-M4 cross build tree")
set(JACO_ARM_M7_BUILD_DIR "" CACHE PATH "Cortex-M7 cross build tree")

set(_port ${PROJECT_SOURCE_DIR}/firmware/port/cortex_m)
if(NOT TARGET jaco_model_fixed OR NOT TARGET jaco_model_float OR NOT TARGET jaco_model_double)
  return()
endif()
if(NOT JACO_ARM_M4_BUILD_DIR AND NOT JACO_ARM_M7_BUILD_DIR)
  return()
endif()

find_program(JACO_QEMU_ARM qemu-system-arm REQUIRED)
find_program(JACO_ARM_SIZE arm-none-eabi-size REQUIRED)
find_program(JACO_ARM_OBJDUMP arm-none-eabi-objdump REQUIRED)
find_program(JACO_ARM_NM arm-none-eabi-nm REQUIRED)

add_executable(jaco_model_golden_host ${_port}/model_golden.c golden_host_main.c)
target_include_directories(jaco_model_golden_host PRIVATE ${_port})
target_link_libraries(jaco_model_golden_host PRIVATE jaco::model_fixed jaco::model_float jaco::model_double)
set_target_properties(jaco_model_golden_host PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
jaco_warnings(jaco_model_golden_host)

foreach(cpu m4 m7)
  if(cpu STREQUAL "m4")
    set(_dir ${JACO_ARM_M4_BUILD_DIR})
    set(_machine mps2-an386)
  else()
    set(_dir ${JACO_ARM_M7_BUILD_DIR})
    set(_machine mps2-an500)
  endif()
  if(NOT _dir)
    continue()
  endif()
  jaco_add_test(NAME cross_model_golden_${cpu} SOURCES test_cross_golden.cpp LABELS cross model TIMEOUT 180)
  add_dependencies(test_cross_model_golden_${cpu} jaco_model_golden_host)
  target_compile_definitions(test_cross_model_golden_${cpu} PRIVATE
    JCM_QEMU="${JACO_QEMU_ARM}" JCM_MACHINE="${_machine}" JCM_SIZE="${JACO_ARM_SIZE}"
    JCM_ELF="${_dir}/bin/jaco-model-selftest.elf" JCM_HOST="$<TARGET_FILE:jaco_model_golden_host>"
    JCM_LIBS="${_dir}/lib/libjaco_model_fixed.a ${_dir}/lib/libjaco_model_float.a ${_dir}/lib/libjaco_model_double.a")

  # The Cortex-M port's clock and its NOT_SUPPORTED services, timed against the host.
  jaco_add_test(NAME cross_port_${cpu} SOURCES test_cross_port.cpp LABELS cross port TIMEOUT 90)
  target_compile_definitions(test_cross_port_${cpu} PRIVATE JCP_QEMU="${JACO_QEMU_ARM}"
    JCP_MACHINE="${_machine}" JCP_ELF="${_dir}/bin/jaco-port-selftest.elf")

  # The UART driver, bus, telemetry link and stop input, from the host end of both UARTs.
  if(TARGET jaco_telem_frame)
    jaco_add_test(NAME cross_port_uart_${cpu} SOURCES test_cross_uart.cpp LIBS jaco::telem_frame
      LABELS cross port TIMEOUT 240)
    target_compile_definitions(test_cross_port_uart_${cpu} PRIVATE JCU_QEMU="${JACO_QEMU_ARM}"
      JCU_MACHINE="${_machine}" JCU_NM="${JACO_ARM_NM}" JCU_ELF="${_dir}/bin/jaco-port-uart-selftest.elf")
  endif()

  jaco_add_test(NAME cross_model_fixed_integer_only_${cpu}
    SOURCES ${PROJECT_SOURCE_DIR}/tests/model/test_model_disasm.cpp LABELS cross model TIMEOUT 60)
  target_compile_definitions(test_cross_model_fixed_integer_only_${cpu} PRIVATE
    JCM_OBJDUMP="${JACO_ARM_OBJDUMP}" JCM_NM="${JACO_ARM_NM}" JCM_ARCH="arm"
    JCM_LIB="${_dir}/lib/libjaco_model_fixed.a" JCM_LIB_FLOAT="${_dir}/lib/libjaco_model_float.a")
endforeach()
