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
  # The telemetry frame (jaco/port/telem_frame.h): both ends of a telemetry
  # UART link it, the Cortex-M port and jaco-uart-bridge on the PC.
  add_library(jaco_telem_frame STATIC ${CMAKE_CURRENT_SOURCE_DIR}/src/telem_frame.c)
  target_include_directories(jaco_telem_frame PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  set_target_properties(jaco_telem_frame PROPERTIES POSITION_INDEPENDENT_CODE ON)
  if(CMAKE_CROSSCOMPILING)
    target_compile_options(jaco_telem_frame PRIVATE -ffreestanding)
  endif()
  jaco_strict_warnings(jaco_telem_frame)
  add_library(jaco::telem_frame ALIAS jaco_telem_frame)
else()
  message(STATUS "port: jaco::core_actuator missing (the seams' types), no port library")
endif()

if(CMAKE_CROSSCOMPILING)
  add_subdirectory(cortex_m)
elseif(JACO_BUILD_FIRMWARE_PORT AND TARGET jaco_port_contract)
  add_subdirectory(posix)
endif()
