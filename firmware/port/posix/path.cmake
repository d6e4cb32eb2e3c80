# Paths checked before a program acts (jaco/port/posix/path.h): one small C
# library that jaco-fw's port and jaco-hostsim (which includes this file itself
# when the port is not built) both link.
if(NOT TARGET jaco_port_path)
  add_library(jaco_port_path STATIC ${CMAKE_CURRENT_LIST_DIR}/src/port_path.c)
  target_include_directories(jaco_port_path PUBLIC ${CMAKE_CURRENT_LIST_DIR}/include)
  jaco_warnings(jaco_port_path)
  target_compile_options(jaco_port_path PRIVATE -Wconversion -Wsign-conversion)
  add_library(jaco::port_path ALIAS jaco_port_path)
endif()
