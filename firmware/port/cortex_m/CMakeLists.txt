# Cortex-M port (cross builds only), for the QEMU MPS2 boards (mps2/: board
# constants, start-up code, linker script, the clock's timer): the port library implementing
# what it can of the contract (include/jaco/port/cortex_m/port_cortex_m.h
# lists it), and two ELFs run by tests/cross under qemu:
#   bin/jaco-model-selftest.elf  the model's golden set, bit-compared with the host
#   bin/jaco-port-selftest.elf   the port's clock and its services' argument checks
#   bin/jaco-port-uart-selftest.elf  the UART driver, bus, telemetry link, stop input, tick and
#                                stack mark, driven by a host test over two Unix sockets
set(_ld ${CMAKE_CURRENT_SOURCE_DIR}/mps2/mps2.ld)
function(jaco_cortex_m_elf target)
  set_target_properties(${target} PROPERTIES SUFFIX ".elf" LINK_DEPENDS ${_ld})
  target_link_options(${target} PRIVATE -nostartfiles --specs=rdimon.specs
    -T${_ld} -Wl,-Map=$<TARGET_FILE:${target}>.map)
  jaco_warnings(${target})
endfunction()

if(TARGET jaco_model_fixed AND TARGET jaco_model_float AND TARGET jaco_model_double)
  add_executable(jaco-model-selftest mps2/startup.c model_golden.c selftest_main.c)
  target_link_libraries(jaco-model-selftest PRIVATE jaco::model_fixed jaco::model_float jaco::model_double)
  jaco_cortex_m_elf(jaco-model-selftest)
endif()

if(TARGET jaco_port_contract)
  add_library(jaco_port_cortex_m STATIC
    ${JACO_PORT_CONTRACT_SOURCES}
    mps2/port_board.c
    mps2/port_clock.c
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

  add_executable(jaco-port-selftest mps2/startup.c port_selftest_main.c)
  target_link_libraries(jaco-port-selftest PRIVATE jaco::port_cortex_m)
  jaco_cortex_m_elf(jaco-port-selftest)

  # No stdio (its buffers are allocated): the test checks the image has no allocator.
  add_executable(jaco-port-uart-selftest mps2/startup.c port_uart_selftest_main.c)
  target_link_libraries(jaco-port-uart-selftest PRIVATE jaco::port_cortex_m)
  jaco_cortex_m_elf(jaco-port-uart-selftest)
endif()
