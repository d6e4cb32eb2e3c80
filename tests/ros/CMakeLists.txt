# jaco-ros-bridge (docs/ros.md): the angle map against kinova-ros's j2n6s300 description
# (no ROS needed), the command line's bad-input paths, and the bridge against a real roscore
# fed a replayed LCM log (a missing roscore, rospy or LCM module fails the test).
if(NOT TARGET jaco_ros_map)
  return()
endif()
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
jaco_add_test(NAME ros_urdf_map SOURCES test_ros_urdf_map.cpp
  LIBS jaco_ros_map jaco::model_double Eigen3::Eigen LABELS ros TIMEOUT 60)
target_compile_definitions(test_ros_urdf_map PRIVATE
  JACO_ROS_URDF_CSV="${CMAKE_SOURCE_DIR}/tools/ros/j2n6s300_urdf_joints.csv")

if(TARGET jaco-ros-bridge)
  add_test(NAME ros_bridge_cli
    COMMAND ${JACO_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_ros_bridge_cli.py --bin ${CMAKE_BINARY_DIR}/bin)
  set_tests_properties(ros_bridge_cli PROPERTIES TIMEOUT 120 LABELS "ros;tools")
  add_test(NAME ros_bridge_roscore
    COMMAND ${JACO_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_ros_bridge_roscore.py --bin ${CMAKE_BINARY_DIR}/bin
      --lcmgen ${CMAKE_BINARY_DIR}/lcmgen/python)
  set_tests_properties(ros_bridge_roscore PROPERTIES TIMEOUT 180 LABELS "ros;tools")
endif()
