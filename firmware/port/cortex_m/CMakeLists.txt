# Cortex-M port (cross builds only): the port library implementing what it can
# of the contract (include/jaco/port/cortex_m/port_cortex_m.h lists it) over one
# board folder, and the ELFs tests/cross runs under qemu:
#   bin/jaco-model-selftest.elf    the model's golden set, bit-compared with the host
#   bin/jaco-port-selftest.elf     the port's clock and its services' refusals
#   bin/jaco-port-uart-selftest.elf  the UART driver, bus, telemetry link, stop input, tick and
#                                  stack mark, driven by a host test over two Unix sockets (mps2)
#   bin/jaco-runtime-fit.elf       the whole core linked for the real chip's map (netduinoplus2)
#   bin/jaco-board-selftest.elf    the board's UARTs and its clock across wraps (netduinoplus2)
# JACO_CORTEX_M_BOARD picks the board folder (board constants, start-up code,
# linker script, the clock's timer, the UARTs):
#   mps2           QEMU mps2-an386 (M4) / mps2-an500 (M7)
#   netduinoplus2  QEMU netduinoplus2, STM32F405 (M4F), linked for the real chip's map
set(JACO_CORTEX_M_BOARD mps2 CACHE STRING "Cortex-M board folder: mps2 or netduinoplus2")
set_property(CACHE JACO_CORTEX_M_BOARD PROPERTY STRINGS mps2 netduinoplus2)
set(_board ${CMAKE_CURRENT_SOURCE_DIR}/${JACO_CORTEX_M_BOARD})
if(NOT EXISTS ${_board}/board.h OR NOT EXISTS ${_board}/${JACO_CORTEX_M_BOARD}.ld)
  message(FATAL_ERROR "JACO_CORTEX_M_BOARD=${JACO_CORTEX_M_BOARD}: no board folder ${_board} with board.h and ${JACO_CORTEX_M_BOARD}.ld")
endif()
if(JACO_CORTEX_M_BOARD STREQUAL "netduinoplus2" AND NOT JACO_ARM_CPU STREQUAL "m4")
  message(FATAL_ERROR "netduinoplus2 is a Cortex-M4F: configure it with -DJACO_ARM_CPU=m4")
endif()
message(STATUS "Cortex-M board: ${JACO_CORTEX_M_BOARD} (${JACO_ARM_CPU}), flight recorder ${JACO_RECORDER_LEN} cycles")
set(_ld ${_board}/${JACO_CORTEX_M_BOARD}.ld)
set(_ld_deps ${_ld})
if(JACO_CORTEX_M_BOARD STREQUAL "netduinoplus2")
  # QEMU 7.2 maps no CCM: its image puts the CCM's 64 KiB where QEMU has SRAM
  # and the chip has none (netduinoplus2-qemu.ld); "chip" links for flashing.
  set(JACO_NETDUINOPLUS2_MAP qemu CACHE STRING "netduinoplus2 memory map: qemu (CCM stand-in at 0x20020000) or chip")
  set_property(CACHE JACO_NETDUINOPLUS2_MAP PROPERTY STRINGS qemu chip)
  if(JACO_NETDUINOPLUS2_MAP STREQUAL "qemu")
    set(_ld ${_board}/netduinoplus2-qemu.ld)
  elseif(NOT JACO_NETDUINOPLUS2_MAP STREQUAL "chip")
    message(FATAL_ERROR "JACO_NETDUINOPLUS2_MAP=${JACO_NETDUINOPLUS2_MAP}: qemu or chip")
  endif()
  set(_ld_deps ${_ld} ${_board}/netduinoplus2-sections.ld)
endif()
set(_startup ${_board}/startup.c)
# The board's part of the port library: its clock, and its UART functions
# where it has them.
set(_board_sources ${_board}/port_clock.c)
if(EXISTS ${_board}/port_board.c)
  list(APPEND _board_sources ${_board}/port_board.c)
endif()
# jaco_cortex_m_elf(target): an executable of any directory becomes an image
# for the tree's board: its start-up code (vector table, reset handler) is
# added to the target, and it links with the board's linker script. Global
# properties, because a function sees its caller's variables, not these.
set_property(GLOBAL PROPERTY JACO_CORTEX_M_STARTUP ${_startup})
set_property(GLOBAL PROPERTY JACO_CORTEX_M_LD ${_ld})
set_property(GLOBAL PROPERTY JACO_CORTEX_M_LD_DEPS ${_ld_deps})
set_property(GLOBAL PROPERTY JACO_CORTEX_M_BOARD_DIR ${_board})
function(jaco_cortex_m_elf target)
  get_property(_startup GLOBAL PROPERTY JACO_CORTEX_M_STARTUP)
  get_property(_ld GLOBAL PROPERTY JACO_CORTEX_M_LD)
  get_property(_ld_deps GLOBAL PROPERTY JACO_CORTEX_M_LD_DEPS)
  get_property(_board GLOBAL PROPERTY JACO_CORTEX_M_BOARD_DIR)
  target_sources(${target} PRIVATE ${_startup})
  set_target_properties(${target} PROPERTIES SUFFIX ".elf" LINK_DEPENDS "${_ld_deps}")
  target_link_options(${target} PRIVATE -nostartfiles --specs=rdimon.specs
    -L${_board} -T${_ld} -Wl,-Map=$<TARGET_FILE:${target}>.map)
  jaco_warnings(${target})
endfunction()

if(TARGET jaco_model_fixed AND TARGET jaco_model_float AND TARGET jaco_model_double)
  add_executable(jaco-model-selftest model_golden.c selftest_main.c)
  target_link_libraries(jaco-model-selftest PRIVATE jaco::model_fixed jaco::model_float jaco::model_double)
  jaco_cortex_m_elf(jaco-model-selftest)
endif()

if(TARGET jaco_port_contract)
  add_library(jaco_port_cortex_m STATIC
    ${JACO_PORT_CONTRACT_SOURCES}
    ${_board_sources}
    src/port_bus.c
    src/port_status.c
    src/port_stop.c
    src/port_telem.c
    src/port_text.c
    src/port_tick.c
    src/port_uart.c)
  target_include_directories(jaco_port_cortex_m PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(jaco_port_cortex_m PUBLIC jaco::port_contract jaco::telem_frame)
  jaco_strict_warnings(jaco_port_cortex_m)
  add_library(jaco::port_cortex_m ALIAS jaco_port_cortex_m)

  add_executable(jaco-port-selftest port_selftest_main.c selftest_semihost.c)
  target_link_libraries(jaco-port-selftest PRIVATE jaco::port_cortex_m)
  jaco_cortex_m_elf(jaco-port-selftest)

  # The whole core in the board's memory map (the link fails if it does not
  # fit): for the board whose map is the real chip's.
  if(TARGET jaco_core_runtime AND JACO_CORTEX_M_BOARD STREQUAL "netduinoplus2")
    add_executable(jaco-runtime-fit model_golden.c runtime_fit_main.c)
    target_link_libraries(jaco-runtime-fit PRIVATE jaco::core_runtime jaco::model_fixed jaco::model_float
      jaco::model_double jaco::port_cortex_m)
    jaco_cortex_m_elf(jaco-runtime-fit)
  endif()

  # The board's UART functions (polled and through their interrupt) and its
  # clock across wraps.
  if(EXISTS ${_board}/port_board.c)
    add_executable(jaco-board-selftest board_selftest_main.c selftest_semihost.c)
    target_link_libraries(jaco-board-selftest PRIVATE jaco::port_cortex_m)
    jaco_cortex_m_elf(jaco-board-selftest)
  endif()

  # No stdio (its buffers are allocated): the test checks the image has no allocator.
  if(JACO_CORTEX_M_BOARD STREQUAL "mps2")
    add_executable(jaco-port-uart-selftest port_uart_selftest_main.c selftest_semihost.c)
    target_link_libraries(jaco-port-uart-selftest PRIVATE jaco::port_cortex_m)
    jaco_cortex_m_elf(jaco-port-uart-selftest)
  endif()
endif()
