# Core tests: math, safety, control, actuator, operator, teleop, runtime (in-process fake arm).
foreach(t jaco::core_safety jaco::core_control jaco::core_actuator jaco::core_operator jaco::core_teleop jaco::core_runtime)
  if(NOT TARGET ${t})
    message(STATUS "tests/core: ${t} missing, tests skipped")
    return()
  endif()
endforeach()

add_library(jaco_core_fake_arm STATIC fake_arm.cpp)
target_link_libraries(jaco_core_fake_arm PUBLIC jaco::core_runtime)
target_include_directories(jaco_core_fake_arm PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
jaco_warnings(jaco_core_fake_arm)

jaco_add_test(NAME core_runtime SOURCES test_core_runtime.cpp LIBS jaco_core_fake_arm LABELS core)
jaco_add_test(NAME core_stop SOURCES test_core_stop.cpp LIBS jaco_core_fake_arm LABELS core)
jaco_add_test(NAME core_monitor SOURCES test_core_monitor.cpp LIBS jaco_core_fake_arm LABELS core)
jaco_add_test(NAME core_runtime_startup SOURCES test_core_runtime_startup.cpp LIBS jaco_core_fake_arm LABELS core)
jaco_add_test(NAME core_fingers SOURCES test_core_fingers.cpp LIBS jaco_core_fake_arm LABELS core)
jaco_add_test(NAME core_trust SOURCES test_core_trust.cpp LIBS jaco_core_fake_arm LABELS core)
jaco_add_test(NAME core_scalar SOURCES test_core_scalar.cpp LIBS jaco_core_fake_arm LABELS core TIMEOUT 300)
jaco_add_test(NAME core_safety SOURCES test_core_safety.cpp LIBS jaco::core_safety jaco::model
  LABELS core)
jaco_add_test(NAME core_control SOURCES test_core_control.cpp LIBS jaco::core_control LABELS core)
jaco_add_test(NAME core_actuator SOURCES test_core_actuator.cpp LIBS jaco::core_actuator LABELS core)
jaco_add_test(NAME core_math SOURCES test_core_math.cpp LIBS jaco::core_math LABELS core)
jaco_add_test(NAME core_operator SOURCES test_core_operator.cpp LIBS jaco::core_operator LABELS core operator)
jaco_add_test(NAME core_teleop SOURCES test_core_teleop.cpp LIBS jaco_core_fake_arm jaco::core_teleop jaco::model
  LABELS core teleop)
target_include_directories(test_core_teleop PRIVATE ${CMAKE_SOURCE_DIR}/firmware/core/teleop/src)

# The core allocates nothing and reaches no OS: none of its libraries may refer
# to malloc & co, stdio, time or threads (the libraries' undefined symbols).
find_program(JACO_NM nm)
if(JACO_NM)
  add_test(NAME core_no_alloc_no_os
    COMMAND sh -c "! ${JACO_NM} -u $<TARGET_FILE:jaco_core_math> $<TARGET_FILE:jaco_model> $<TARGET_FILE:jaco_core_safety> $<TARGET_FILE:jaco_core_control> $<TARGET_FILE:jaco_core_actuator> $<TARGET_FILE:jaco_core_operator> $<TARGET_FILE:jaco_core_teleop> $<TARGET_FILE:jaco_core_runtime> | grep -E ' (malloc|calloc|realloc|free|printf|fprintf|puts|clock_gettime|nanosleep|usleep|read|write|poll|pthread_[a-z_]*|abort|exit|sin|cos|sqrt)$'")
  set_tests_properties(core_no_alloc_no_os PROPERTIES LABELS core)
endif()

# ---- task-space controllers, trajectories and gain design ----
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
foreach(t task experiments props)
  jaco_add_test(NAME control_${t} SOURCES test_control_${t}.cpp
    LIBS jaco::core_control jaco::model Eigen3::Eigen LABELS core control TIMEOUT 300)
endforeach()

# ---- the operator bus's DBC against the C encoders (docs/can-profile.md): frames built
# with the encoders, in candump's log format, decoded with cantools and checked signal by
# signal, CRC recomputed in Python.
add_executable(operator-frames-log operator_frames_log.c)
set_target_properties(operator-frames-log PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
target_link_libraries(operator-frames-log PRIVATE jaco::core_operator)
jaco_warnings(operator-frames-log)
# cantools comes from the venv (JACO_PYTHON); without it the test fails, it is not skipped.
add_test(NAME core_operator_dbc
  COMMAND ${JACO_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_operator_dbc.py
    --bin $<TARGET_FILE:operator-frames-log> --dbc ${CMAKE_SOURCE_DIR}/tools/operator/jaco_operator.dbc)
set_tests_properties(core_operator_dbc PROPERTIES TIMEOUT 120 LABELS "core;operator")
