# The Linux port: every OS service jaco-fw needs, one small header each under
# include/jaco/port/ (serial, clock, rt, signals, telem, config). C11 + POSIX.
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(INIH REQUIRED IMPORTED_TARGET inih)

add_library(jaco_port_posix STATIC
  src/port_status.c
  src/port_clock.c
  src/port_serial.c
  src/port_serial_termios2.c
  src/port_rt.c
  src/port_signals.c
  src/port_telem.c
  src/port_config.c)
target_include_directories(jaco_port_posix PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(jaco_port_posix PUBLIC Threads::Threads PkgConfig::INIH m)
jaco_warnings(jaco_port_posix)
target_compile_options(jaco_port_posix PRIVATE -Wconversion -Wsign-conversion)
add_library(jaco::port_posix ALIAS jaco_port_posix)
