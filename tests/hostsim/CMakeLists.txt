# jaco-hostsim tests: physics against the reference model, protocol over the pty, faults,
# lockstep determinism, the command line. Whole set well under 3 minutes on 2 cores.
if(TARGET jaco::hostsim_lib)
  jaco_add_test(NAME hostsim_protocol SOURCES test_hostsim_protocol.cpp
    LIBS jaco::hostsim_lib jaco::rs485_proto LABELS hostsim TIMEOUT 120)
  target_include_directories(test_hostsim_protocol PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endif()
if(TARGET jaco::hostsim_lib AND TARGET jaco::model_double)
  jaco_add_test(NAME hostsim_arm SOURCES test_hostsim_arm.cpp
    LIBS jaco::hostsim_lib jaco::model_double LABELS hostsim TIMEOUT 120)
endif()
if(TARGET jaco::hostsim_lib)
  jaco_add_test(NAME hostsim_faults SOURCES test_hostsim_faults.cpp
    LIBS jaco::hostsim_lib jaco::rs485_proto LABELS hostsim TIMEOUT 120)
  target_include_directories(test_hostsim_faults PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endif()
if(TARGET jaco::hostsim_lib AND TARGET jaco-hostsim)
  jaco_add_test(NAME hostsim_cli SOURCES test_hostsim_cli.cpp
    LIBS jaco::hostsim_lib jaco::rs485_proto jaco::lcmtypes LABELS hostsim TIMEOUT 120)
  target_include_directories(test_hostsim_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_hostsim_cli PRIVATE JACO_HOSTSIM_EXE="$<TARGET_FILE:jaco-hostsim>")
  add_dependencies(test_hostsim_cli jaco-hostsim)
endif()
if(TARGET jaco::hostsim_lib)
  jaco_add_test(NAME hostsim_actuator SOURCES test_hostsim_actuator.cpp
    LIBS jaco::hostsim_lib LABELS hostsim TIMEOUT 60)
endif()
if(TARGET jaco::hostsim_lib AND TARGET jaco::model_double)
  jaco_add_test(NAME hostsim_arm_constants SOURCES test_hostsim_arm_constants.cpp
    LIBS jaco::hostsim_lib jaco::model_double LABELS hostsim TIMEOUT 60)
endif()
if(TARGET jaco::hostsim_lib AND TARGET jaco-hostsim)
  jaco_add_test(NAME hostsim_timing SOURCES test_hostsim_timing.cpp
    LIBS jaco::hostsim_lib jaco::rs485_proto LABELS hostsim TIMEOUT 60)
  target_include_directories(test_hostsim_timing PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(test_hostsim_timing PRIVATE JACO_HOSTSIM_EXE="$<TARGET_FILE:jaco-hostsim>")
  add_dependencies(test_hostsim_timing jaco-hostsim)
endif()
