# Controllers and trajectories (freestanding; dynamics from the model's double layer).
if(NOT TARGET jaco::model)
  message(STATUS "core_control: jaco::model not available, skipped")
  return()
endif()
add_library(jaco_core_control STATIC
  src/control_math.c
  src/control_registry.c
  src/control_ct_joint_pd.c
  src/control_trajectory.c
  # task-space controllers, trajectories and gain design
  src/control_task_common.c
  src/control_orient.c
  src/control_jt_pid.c
  src/control_nullspace.c
  src/control_posture_ref.c
  src/control_task_traj.c
  src/control_gain_design.c)
add_library(jaco::core_control ALIAS jaco_core_control)
target_include_directories(jaco_core_control PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(jaco_core_control PUBLIC jaco::model PRIVATE jaco::core_math)
jaco_strict_warnings(jaco_core_control)
if(CMAKE_CROSSCOMPILING)
  target_compile_options(jaco_core_control PRIVATE -ffreestanding)
endif()
