# The OS-free core, one folder per module:
#   math/      pi, finiteness, sqrt, angle wrapping, Cholesky (jaco/core_math.h)
#   model/     kinematics and dynamics, one source in double / float32 / fixed point
#   control/   control laws and trajectories
#   safety/    supervisor state machine and the final limit check
#   actuator/  bus master and actuator manager (talks to a bus seam, not to an OS)
#   teleop/    teleoperation: eq 6.1-6.2, the modes of Fig 6.4, the task reference
#   operator/  the operator bus: profile frames, enable / e-stop state machine
#   runtime/   one 2 ms cycle: read the actuators, compute, check limits, command them
foreach(d math model control teleop safety operator actuator runtime)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${d}/CMakeLists.txt)
    add_subdirectory(${d})
  endif()
endforeach()
