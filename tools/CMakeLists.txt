# Command-line tools, one small program per file (can-utils style).
foreach(d rs485 model fw plot campaign uart_bridge operator)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${d}/CMakeLists.txt)
    add_subdirectory(${d})
  endif()
endforeach()
# The ROS 1 bridge, by its own option (JACO_BUILD_ROS_BRIDGE).
if(JACO_BUILD_ROS_BRIDGE AND TARGET jaco::lcmtypes AND TARGET jaco::core_safety)
  add_subdirectory(ros)
endif()
