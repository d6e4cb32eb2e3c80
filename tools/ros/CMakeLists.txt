# jaco-ros-bridge: jaco-fw's LCM telemetry on ROS 1 (docs/ros.md). roscpp and the message
# headers are Debian's (scripts/deps.sh); the angle map is a library of its own, so its
# test (the URDF's kinematics against the model's) needs no ROS.
add_library(jaco_ros_map STATIC ros_joint_map.cpp)
target_include_directories(jaco_ros_map PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(jaco_ros_map PUBLIC jaco::arm)
jaco_warnings(jaco_ros_map)
target_compile_options(jaco_ros_map PRIVATE -Wconversion -Wsign-conversion)

find_package(PkgConfig REQUIRED)
pkg_check_modules(ROSCPP QUIET IMPORTED_TARGET roscpp)
find_path(JACO_ROS_SENSOR_MSGS sensor_msgs/JointState.h)
find_path(JACO_ROS_DIAGNOSTIC_MSGS diagnostic_msgs/DiagnosticArray.h)
if(NOT ROSCPP_FOUND OR NOT JACO_ROS_SENSOR_MSGS OR NOT JACO_ROS_DIAGNOSTIC_MSGS)
  message(FATAL_ERROR "jaco-ros-bridge needs roscpp, sensor_msgs and diagnostic_msgs (Debian: "
    "libroscpp-dev libsensor-msgs-dev libdiagnostic-msgs-dev): run scripts/deps.sh, or configure "
    "with -DJACO_BUILD_ROS_BRIDGE=OFF")
endif()

add_executable(jaco-ros-bridge jaco-ros-bridge.cpp)
target_include_directories(jaco-ros-bridge SYSTEM PRIVATE ${JACO_ROS_SENSOR_MSGS} ${JACO_ROS_DIAGNOSTIC_MSGS})
target_link_libraries(jaco-ros-bridge PRIVATE jaco_ros_map jaco::lcmtypes jaco::core_safety PkgConfig::ROSCPP)
jaco_warnings(jaco-ros-bridge)
