# firmware/core: OS-free (freestanding C11), built for the host and for Cortex-M.
# firmware/port/<target>: the OS behind one small header per service.
# firmware/app: the jaco-fw executable (Linux).
add_subdirectory(core)
if(NOT CMAKE_CROSSCOMPILING AND JACO_BUILD_FIRMWARE_PORT)
  foreach(d port/posix app)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${d}/CMakeLists.txt)
      add_subdirectory(${d})
    endif()
  endforeach()
endif()
if(CMAKE_CROSSCOMPILING AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/port/cortex_m/CMakeLists.txt)
  add_subdirectory(port/cortex_m)
endif()
