# The port: one OS-neutral contract (include/jaco/port/: status, clock, bus,
# telem, stop; plain C11, no OS types) and one folder per target implementing
# it: posix/ (Linux, jaco-fw) and cortex_m/ (bare metal, QEMU MPS2 boards).
# src/ holds the parts written once against the contract (status names, the
# core's jc_bus/jc_clock seams); each port library compiles them in.
if(TARGET jaco::core_actuator)
  add_library(jaco_port_contract INTERFACE)
  target_include_directories(jaco_port_contract INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(jaco_port_contract INTERFACE jaco::core_actuator)
  add_library(jaco::port_contract ALIAS jaco_port_contract)
  set(JACO_PORT_CONTRACT_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/port_seam.c)
else()
  message(STATUS "port: jaco::core_actuator missing (the seams' types), no port library")
endif()

if(CMAKE_CROSSCOMPILING)
  add_subdirectory(cortex_m)
elseif(JACO_BUILD_FIRMWARE_PORT AND TARGET jaco_port_contract)
  add_subdirectory(posix)
endif()
