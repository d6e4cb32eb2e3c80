# Command-line tools, one small program per file (can-utils style).
foreach(d rs485 model fw plot campaign uart_bridge operator)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${d}/CMakeLists.txt)
    add_subdirectory(${d})
  endif()
endforeach()
