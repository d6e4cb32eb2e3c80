# Cross-target proof of the firmware core, registered in the host tree when scripts/test.sh
# passes the Cortex-M trees: the model self-test under qemu must print exactly what the host
# prints, the Cortex-M fixed library must be integer only, and the Cortex-M port's clock
# must run at the host's rate, its UART services must carry bytes, telemetry frames and
# stop requests to and from the host over Unix sockets (mps2). The netduinoplus2 tree (STM32F405) adds its board's UARTs
# over host sockets, its clock across counter wraps, and the whole core fitted to the chip.
set(JACO_ARM_M4_BUILD_DIR "" CACHE PATH "Cortex-M4 cross build tree (mps2-an386)")
set(JACO_ARM_M7_BUILD_DIR "" CACHE PATH "Cortex-M7 cross build tree (mps2-an500)")
set(JACO_ARM_N2_BUILD_DIR "" CACHE PATH "Cortex-M4F cross build tree of the netduinoplus2 board (STM32F405)")

set(_port ${PROJECT_SOURCE_DIR}/firmware/port/cortex_m)
if(NOT TARGET jaco_model_fixed OR NOT TARGET jaco_model_float OR NOT TARGET jaco_model_double)
  return()
endif()
if(NOT JACO_ARM_M4_BUILD_DIR AND NOT JACO_ARM_M7_BUILD_DIR AND NOT JACO_ARM_N2_BUILD_DIR)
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

# The MCU's compiled-in configuration as the host converts it (the cross trees'
# bin/jaco-config-selftest.elf prints the same, firmware/app/CMakeLists.txt).
set(_have_config_selftest OFF)
if(TARGET jaco-fw-config-gen AND TARGET jaco_fw_options)
  include(JacoMcuConfig)
  jaco_mcu_config(cross_hostsim OUT_VAR _cross_cfg_c ARGS ${JACO_MCU_CONFIG_HOSTSIM_ARGS}
    DEPENDS ${JACO_MCU_CONFIG_HOSTSIM_INI})
  set(_selftest ${PROJECT_SOURCE_DIR}/firmware/app/selftest)
  add_executable(jaco_config_selftest_host ${_selftest}/fw_config_dump.c ${_selftest}/fw_config_selftest_main.c)
  target_include_directories(jaco_config_selftest_host PRIVATE ${_selftest})
  target_link_libraries(jaco_config_selftest_host PRIVATE jaco_fw_config_cross_hostsim jaco_fw_options)
  set_target_properties(jaco_config_selftest_host PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  jaco_warnings(jaco_config_selftest_host)
  set(_have_config_selftest ON)
endif()

foreach(cpu m4 m7 n2)
  if(cpu STREQUAL "m4")
    set(_dir ${JACO_ARM_M4_BUILD_DIR})
    set(_machine mps2-an386)
  elseif(cpu STREQUAL "m7")
    set(_dir ${JACO_ARM_M7_BUILD_DIR})
    set(_machine mps2-an500)
  else()
    set(_dir ${JACO_ARM_N2_BUILD_DIR})
    set(_machine netduinoplus2)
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

  # The Cortex-M port's clock and its services' refusals, timed against the host.
  jaco_add_test(NAME cross_port_${cpu} SOURCES test_cross_port.cpp LABELS cross port TIMEOUT 90)
  target_compile_definitions(test_cross_port_${cpu} PRIVATE JCP_QEMU="${JACO_QEMU_ARM}"
    JCP_MACHINE="${_machine}" JCP_ELF="${_dir}/bin/jaco-port-selftest.elf")

  # The UART driver, bus, telemetry link and stop input, from the host end of both UARTs.
  if(TARGET jaco_telem_frame AND NOT cpu STREQUAL "n2")
    jaco_add_test(NAME cross_port_uart_${cpu} SOURCES test_cross_uart.cpp LIBS jaco::telem_frame
      LABELS cross port TIMEOUT 240)
    # Alone: QEMU's clock is the host's, and the echo and the tick windows are
    # timed by it (a loaded CI host once starved a run past a step's wait).
    set_tests_properties(cross_port_uart_${cpu} PROPERTIES RUN_SERIAL TRUE)
    target_compile_definitions(test_cross_port_uart_${cpu} PRIVATE JCU_QEMU="${JACO_QEMU_ARM}"
      JCU_MACHINE="${_machine}" JCU_NM="${JACO_ARM_NM}" JCU_ELF="${_dir}/bin/jaco-port-uart-selftest.elf")
  endif()

  if(_have_config_selftest)
    jaco_add_test(NAME cross_config_${cpu} SOURCES test_cross_config.cpp LABELS cross fw TIMEOUT 90)
    add_dependencies(test_cross_config_${cpu} jaco_config_selftest_host)
    target_compile_definitions(test_cross_config_${cpu} PRIVATE JCC_QEMU="${JACO_QEMU_ARM}"
      JCC_MACHINE="${_machine}" JCC_ELF="${_dir}/bin/jaco-config-selftest.elf"
      JCC_HOST="$<TARGET_FILE:jaco_config_selftest_host>")
  endif()

  jaco_add_test(NAME cross_model_fixed_integer_only_${cpu}
    SOURCES ${PROJECT_SOURCE_DIR}/tests/model/test_model_disasm.cpp LABELS cross model TIMEOUT 60)
  target_compile_definitions(test_cross_model_fixed_integer_only_${cpu} PRIVATE
    JCM_OBJDUMP="${JACO_ARM_OBJDUMP}" JCM_NM="${JACO_ARM_NM}" JCM_ARCH="arm"
    JCM_LIB="${_dir}/lib/libjaco_model_fixed.a" JCM_LIB_FLOAT="${_dir}/lib/libjaco_model_float.a")

  if(cpu STREQUAL "n2")
    # The tree's own recorder depth, which the image must report.
    load_cache(${_dir} READ_WITH_PREFIX _n2_ JACO_RECORDER_LEN JACO_CORTEX_M_BOARD JACO_NETDUINOPLUS2_MAP)
    if(NOT _n2_JACO_CORTEX_M_BOARD STREQUAL "netduinoplus2" OR NOT _n2_JACO_NETDUINOPLUS2_MAP STREQUAL "qemu")
      message(FATAL_ERROR "JACO_ARM_N2_BUILD_DIR=${_dir}: not a netduinoplus2 tree with the qemu map "
        "(board '${_n2_JACO_CORTEX_M_BOARD}', map '${_n2_JACO_NETDUINOPLUS2_MAP}')")
    endif()
    jaco_add_test(NAME cross_board_${cpu} SOURCES test_cross_board.cpp LABELS cross port TIMEOUT 90)
    target_compile_definitions(test_cross_board_${cpu} PRIVATE JCB_QEMU="${JACO_QEMU_ARM}"
      JCB_MACHINE="${_machine}" JCB_ELF="${_dir}/bin/jaco-board-selftest.elf")
    # The real STM32F405: 1 MiB flash, 128 KiB SRAM, 64 KiB CCM.
    jaco_add_test(NAME cross_runtime_fit_${cpu} SOURCES test_cross_fit.cpp LABELS cross TIMEOUT 120)
    target_compile_definitions(test_cross_runtime_fit_${cpu} PRIVATE JCF_QEMU="${JACO_QEMU_ARM}"
      JCF_MACHINE="${_machine}" JCF_SIZE="${JACO_ARM_SIZE}" JCF_ELF="${_dir}/bin/jaco-runtime-fit.elf"
      JCF_RECORDER_LEN=${_n2_JACO_RECORDER_LEN} JCF_FLASH=1048576 JCF_RAM=131072 JCF_CCM=65536)
  endif()
endforeach()
