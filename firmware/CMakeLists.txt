# firmware/core: OS-free (freestanding C11), built for the host and for Cortex-M.
# firmware/port: the OS behind one OS-neutral contract, one folder per target.
# firmware/app: the jaco-fw executable (Linux), and its options' core (every target).
add_subdirectory(core)
if(CMAKE_CROSSCOMPILING OR JACO_BUILD_FIRMWARE_PORT)
  add_subdirectory(port)
endif()
if((CMAKE_CROSSCOMPILING OR JACO_BUILD_FIRMWARE_PORT) AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/app/CMakeLists.txt)
  add_subdirectory(app)
endif()
# firmware/mcu: the same controller as Cortex-M firmware (cross trees).
if(CMAKE_CROSSCOMPILING AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/mcu/CMakeLists.txt)
  add_subdirectory(mcu)
endif()
