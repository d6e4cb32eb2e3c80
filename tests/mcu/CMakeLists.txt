# The MCU firmware closed on hostsim: the Cortex-M7 image (firmware/mcu) under
# qemu's mps2-an500, its bus UART on hostsim's simulation link socket, its
# telemetry UART on a socket that jaco-uart-bridge republishes on LCM.
# Registered in the host tree when scripts/test.sh passes the M7 tree.
set(JACO_ARM_M7_BUILD_DIR "" CACHE PATH "Cortex-M7 cross build tree")

# The MCU scripts' and the size report's bad-input paths (and the report on a
# real map when the M7 tree is there).
set(_map "")
if(JACO_ARM_M7_BUILD_DIR)
  set(_map ${JACO_ARM_M7_BUILD_DIR}/bin/jaco-fw-mcu-mainjob.elf.map)
endif()
add_test(NAME mcu_scripts_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_mcu_scripts_cli.sh ${CMAKE_SOURCE_DIR} ${_map})
set_tests_properties(mcu_scripts_cli PROPERTIES LABELS "mcu;tools" TIMEOUT 60)

if(NOT JACO_ARM_M7_BUILD_DIR OR NOT TARGET fw_hil_util OR NOT TARGET jaco-uart-bridge)
  return()
endif()
find_program(JACO_QEMU_ARM qemu-system-arm REQUIRED)
# The bus rate the images were configured with: the PC run is given the same.
load_cache(${JACO_ARM_M7_BUILD_DIR} READ_WITH_PREFIX _m7_ JACO_MCU_BUS_BAUD)
if(NOT _m7_JACO_MCU_BUS_BAUD)
  message(FATAL_ERROR "JACO_ARM_M7_BUILD_DIR=${JACO_ARM_M7_BUILD_DIR}: no MCU images configured there")
endif()
jaco_add_test(NAME mcu_hil SOURCES test_mcu_hil.cpp LIBS fw_hil_util LABELS mcu hil cross TIMEOUT 900)
target_compile_definitions(test_mcu_hil PRIVATE
  JMH_QEMU="${JACO_QEMU_ARM}"
  JMH_ELF_DIR="${JACO_ARM_M7_BUILD_DIR}/bin"
  JMH_BRIDGE="$<TARGET_FILE:jaco-uart-bridge>" JMH_BUS_BAUD="${_m7_JACO_MCU_BUS_BAUD}"
  JACO_HOSTSIM_INI="${CMAKE_SOURCE_DIR}/config/jaco-fw-hostsim.ini")
target_include_directories(test_mcu_hil PRIVATE ${CMAKE_SOURCE_DIR}/tests/fw)
add_dependencies(test_mcu_hil jaco-fw jaco-hostsim jaco-uart-bridge)
# The Cortex-M4F tree (netduinoplus2), when scripts/test.sh passes it.
set(JACO_ARM_N2_BUILD_DIR "" CACHE PATH "Cortex-M4F netduinoplus2 cross build tree")
if(JACO_ARM_N2_BUILD_DIR)
  load_cache(${JACO_ARM_N2_BUILD_DIR} READ_WITH_PREFIX _n2_ JACO_MCU_BUS_BAUD)
  target_compile_definitions(test_mcu_hil PRIVATE JMH_N2_ELF_DIR="${JACO_ARM_N2_BUILD_DIR}/bin"
    JMH_N2_BUS_BAUD="${_n2_JACO_MCU_BUS_BAUD}")
endif()
# Lockstep replies are awaited against deadlines (as fw_hil): run alone.
set_tests_properties(mcu_hil PROPERTIES RUN_SERIAL TRUE)
