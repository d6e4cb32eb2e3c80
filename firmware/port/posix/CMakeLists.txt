# The Linux port: implements the OS-neutral port contract (firmware/port/include/
# jaco/port/: status, clock, bus, telem, stop, opbus) with C11 + POSIX. Its own headers,
# under include/jaco/port/posix/, speak in file descriptors and errno and are
# for this port and its tests only (serial, simlink, ring); rt.h and config.h are the
# posix-only services the contract has no place for (real-time set-up of a
# Linux thread, the INI file and command line).
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(INIH REQUIRED IMPORTED_TARGET inih)

# The operator bus (jaco/port/opbus.h, SocketCAN) with the contract parts it
# needs (status, clock, ring, the background thread): libc and pthread only, so a
# test program links it with -static and runs in a VM with nothing else installed.
# jaco_port_posix takes status, clock, ring and thread from it.
add_library(jaco_port_opbus STATIC
  src/port_opbus.c
  src/port_thread.c
  src/port_status.c
  src/port_clock.c
  src/port_ring.c)
target_include_directories(jaco_port_opbus PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(jaco_port_opbus PUBLIC jaco::port_contract Threads::Threads)
jaco_warnings(jaco_port_opbus)
target_compile_options(jaco_port_opbus PRIVATE -Wconversion -Wsign-conversion)
add_library(jaco::port_opbus ALIAS jaco_port_opbus)

add_library(jaco_port_posix STATIC
  ${JACO_PORT_CONTRACT_SOURCES}
  src/port_bus.c
  src/port_serial.c
  src/port_serial_termios2.c
  src/port_simlink.c
  src/port_rt.c
  src/port_stop.c
  src/port_telem.c
  src/port_config.c)
target_include_directories(jaco_port_posix PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
include(${CMAKE_CURRENT_SOURCE_DIR}/simring.cmake)
include(${CMAKE_CURRENT_SOURCE_DIR}/path.cmake)
target_link_libraries(jaco_port_posix PUBLIC jaco::port_opbus jaco::simring jaco::port_path jaco::port_contract Threads::Threads PkgConfig::INIH m)
jaco_warnings(jaco_port_posix)
target_compile_options(jaco_port_posix PRIVATE -Wconversion -Wsign-conversion)
add_library(jaco::port_posix ALIAS jaco_port_posix)

# The space mouse through spacenavd (jaco/port/posix/spnav.h): a library of its own,
# so only jaco-fw links libspnav (Debian: libspnav-dev).
find_library(JACO_SPNAV_LIBRARY spnav)
find_path(JACO_SPNAV_INCLUDE spnav.h)
if(NOT JACO_SPNAV_LIBRARY OR NOT JACO_SPNAV_INCLUDE)
  message(FATAL_ERROR "jaco-fw's teleoperation needs libspnav (Debian: libspnav-dev; scripts/deps.sh installs it)")
endif()
add_library(jaco_port_spnav STATIC src/port_spnav.c)
target_include_directories(jaco_port_spnav PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE ${JACO_SPNAV_INCLUDE})
target_link_libraries(jaco_port_spnav PUBLIC jaco::port_opbus Threads::Threads PRIVATE ${JACO_SPNAV_LIBRARY})
jaco_warnings(jaco_port_spnav)
target_compile_options(jaco_port_spnav PRIVATE -Wconversion -Wsign-conversion)
add_library(jaco::port_spnav ALIAS jaco_port_spnav)
