# jaco-pendant: plays the operator's pendant on SocketCAN (docs/can-profile.md).
# The script parser, the frames of a period and the candump lines are a library
# of their own, so the tests link them on any host.
if(NOT TARGET jaco::core_operator OR NOT CMAKE_SYSTEM_NAME STREQUAL "Linux")
  return()
endif()
find_library(JACO_SPNAV_LIBRARY spnav)
find_path(JACO_SPNAV_INCLUDE spnav.h)
if(NOT JACO_SPNAV_LIBRARY OR NOT JACO_SPNAV_INCLUDE)
  message(FATAL_ERROR "jaco-pendant needs libspnav (Debian: libspnav-dev; scripts/deps.sh installs it)")
endif()

add_library(jaco_pendant STATIC pendant_script.c pendant_tx.c pendant_rx.c pendant_log.c pendant_can.c)
target_include_directories(jaco_pendant PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(jaco_pendant PUBLIC jaco::core_operator m)
jaco_warnings(jaco_pendant)
target_compile_options(jaco_pendant PRIVATE -Wconversion -Wsign-conversion)

add_executable(jaco-pendant jaco-pendant.c pendant_run.c pendant_input.c)
target_include_directories(jaco-pendant PRIVATE ${JACO_SPNAV_INCLUDE})
target_link_libraries(jaco-pendant PRIVATE jaco_pendant ${JACO_SPNAV_LIBRARY})
jaco_warnings(jaco-pendant)
target_compile_options(jaco-pendant PRIVATE -Wconversion -Wsign-conversion)
