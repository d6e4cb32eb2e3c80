# The simulation link's shared-memory rings (jaco/port/posix/simring.h): one
# small C library both ends link, jaco-fw's port and jaco-hostsim (which
# includes this file itself when the port is not built).
if(NOT TARGET jaco_simring)
  add_library(jaco_simring STATIC ${CMAKE_CURRENT_LIST_DIR}/src/port_simring.c)
  target_include_directories(jaco_simring PUBLIC ${CMAKE_CURRENT_LIST_DIR}/include)
  jaco_warnings(jaco_simring)
  target_compile_options(jaco_simring PRIVATE -Wconversion -Wsign-conversion)
  add_library(jaco::simring ALIAS jaco_simring)
endif()
