# Tests of the Linux port and jaco-fw. Port unit tests need only the port
# library; the HIL tests close the loop over a pty against jaco-hostsim.
if(TARGET jaco_port_posix)
  jaco_add_test(NAME fw_port_serial SOURCES test_port_serial.cpp LIBS jaco::port_posix LABELS fw TIMEOUT 60)
  jaco_add_test(NAME fw_port_config SOURCES test_port_config.cpp LIBS jaco::port_posix LABELS fw TIMEOUT 60)
  jaco_add_test(NAME fw_port_telem SOURCES test_port_telem.cpp LIBS jaco::port_posix LABELS fw TIMEOUT 60)
  jaco_add_test(NAME fw_port_contract SOURCES test_port_contract.cpp LIBS jaco::port_posix LABELS fw TIMEOUT 60)
endif()

# The telemetry frame needs only its own library (both ends of the MCU's link use it).
if(TARGET jaco_telem_frame)
  jaco_add_test(NAME fw_port_telem_frame SOURCES test_port_telem_frame.cpp LIBS jaco::telem_frame LABELS fw TIMEOUT 60)
endif()

# HIL: jaco-fw against jaco-hostsim over a pty (lockstep), and the real-time rule.
if(TARGET jaco-fw AND TARGET jaco-hostsim)
  add_library(fw_hil_util STATIC hil_util.cpp)
  target_link_libraries(fw_hil_util PUBLIC jaco_lcmtypes)
  target_compile_definitions(fw_hil_util PUBLIC
    JACO_FW_EXE="$<TARGET_FILE:jaco-fw>" JACO_HOSTSIM_EXE="$<TARGET_FILE:jaco-hostsim>")
  jaco_warnings(fw_hil_util)
  jaco_add_test(NAME fw_hil SOURCES test_fw_hil.cpp LIBS fw_hil_util LABELS fw hil TIMEOUT 600)
  target_compile_definitions(test_fw_hil PRIVATE PAYLOAD_RMS_BOUND_DEG=1.2 HOLD_MAX_BOUND_DEG=0.5
    JACO_HOSTSIM_INI="${CMAKE_SOURCE_DIR}/config/jaco-fw-hostsim.ini")
  add_dependencies(test_fw_hil jaco-fw jaco-hostsim)
  # Lockstep replies are awaited against wall-clock deadlines: run alone, so a
  # parallel CPU-heavy test cannot starve the simulator into false misses.
  set_tests_properties(fw_hil PROPERTIES RUN_SERIAL TRUE)
  jaco_add_test(NAME fw_hil_stop SOURCES test_fw_hil_stop.cpp LIBS fw_hil_util LABELS fw hil TIMEOUT 300)
  target_compile_definitions(test_fw_hil_stop PRIVATE JACO_HOSTSIM_INI="${CMAKE_SOURCE_DIR}/config/jaco-fw-hostsim.ini")
  add_dependencies(test_fw_hil_stop jaco-fw jaco-hostsim)
  set_tests_properties(fw_hil_stop PROPERTIES RUN_SERIAL TRUE)
  # The main job on {0x14, 0x200} x {abr2019, validate}.
  jaco_add_test(NAME fw_hil_matrix SOURCES test_fw_hil_matrix.cpp LIBS fw_hil_util LABELS fw hil TIMEOUT 300)
  target_compile_definitions(test_fw_hil_matrix PRIVATE JACO_HOSTSIM_INI="${CMAKE_SOURCE_DIR}/config/jaco-fw-hostsim.ini")
  add_dependencies(test_fw_hil_matrix jaco-fw jaco-hostsim)
  set_tests_properties(fw_hil_matrix PROPERTIES RUN_SERIAL TRUE)
  # The main job with the model in float and in fixed point ([model] scalar).
  jaco_add_test(NAME fw_hil_scalar SOURCES test_fw_hil_scalar.cpp LIBS fw_hil_util LABELS fw hil TIMEOUT 300)
  target_compile_definitions(test_fw_hil_scalar PRIVATE JACO_HOSTSIM_INI="${CMAKE_SOURCE_DIR}/config/jaco-fw-hostsim.ini")
  add_dependencies(test_fw_hil_scalar jaco-fw jaco-hostsim)
  set_tests_properties(fw_hil_scalar PROPERTIES RUN_SERIAL TRUE)
  # Teleoperation, source replay: a push on the space mouse's x moves the flange along +x base.
  jaco_add_test(NAME fw_teleop_hil SOURCES test_fw_teleop_hil.cpp LIBS fw_hil_util jaco::model LABELS fw hil TIMEOUT 300)
  target_compile_definitions(test_fw_teleop_hil PRIVATE JACO_HOSTSIM_INI="${CMAKE_SOURCE_DIR}/config/jaco-fw-hostsim.ini"
    JACO_SUMMARY_EXE="${CMAKE_BINARY_DIR}/bin/jaco-fw-summary")
  add_dependencies(test_fw_teleop_hil jaco-fw jaco-hostsim)
  set_tests_properties(fw_teleop_hil PROPERTIES RUN_SERIAL TRUE)
endif()

# Teleoperation (docs/teleop.md): a space-mouse session replayed by the fake spacenavd drives
# jaco-fw against hostsim in realtime (the session is paced by wall time: run alone);
# check_teleop_hil.py checks it and writes the PNG into build/tests/fw/teleop_session_hil/.
if(TARGET fw_hil_util AND TARGET jaco-model)
  jaco_add_test(NAME fw_teleop_session_hil SOURCES test_fw_teleop_session_hil.cpp LIBS fw_hil_util LABELS fw hil teleop
    TIMEOUT 300)
  target_compile_definitions(test_fw_teleop_session_hil PRIVATE
    JACO_HOSTSIM_INI="${CMAKE_SOURCE_DIR}/config/jaco-fw-hostsim-teleop.ini"
    JACO_PYTHON="${JACO_PYTHON}"
    JACO_MODEL_EXE="$<TARGET_FILE:jaco-model>"
    JACO_LCMTYPES_PY="${CMAKE_BINARY_DIR}/lcmgen/python"
    FAKE_SPACENAVD="${CMAKE_SOURCE_DIR}/tests/tools/fake_spacenavd.py"
    TELEOP_SESSION_GEN="${CMAKE_CURRENT_SOURCE_DIR}/teleop_square_session.py"
    TELEOP_HIL_CHECK="${CMAKE_CURRENT_SOURCE_DIR}/check_teleop_hil.py"
    TELEOP_HIL_OUT="${CMAKE_CURRENT_BINARY_DIR}/teleop_session_hil")
  add_dependencies(test_fw_teleop_session_hil jaco-fw jaco-hostsim jaco-model)
  set_tests_properties(fw_teleop_session_hil PROPERTIES RUN_SERIAL TRUE)
endif()
# The checks themselves on made-up runs (each fault fails its check), their CLI and the
# session generator's; numpy and matplotlib come from the venv (JACO_PYTHON): without them
# the test fails, it is not skipped.
add_test(NAME fw_teleop_check
  COMMAND ${JACO_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_check_teleop_hil.py)
set_tests_properties(fw_teleop_check PROPERTIES TIMEOUT 180 LABELS "fw;teleop")

if(TARGET fw_hil_util)
  jaco_add_test(NAME fw_monitor SOURCES test_fw_monitor.cpp LIBS fw_hil_util LABELS fw hil TIMEOUT 300)
  add_dependencies(test_fw_monitor jaco-fw jaco-hostsim)
  # Lockstep replies are awaited against wall-clock deadlines (as fw_hil).
  set_tests_properties(fw_monitor PROPERTIES RUN_SERIAL TRUE)
endif()

if(TARGET jaco-fw AND TARGET jaco-hostsim)
  add_library(fw_rt_probe MODULE rt_probe_shim.c)
  # The ring's magic and futex word offsets (simring.h): its futex calls are the bus's.
  target_include_directories(fw_rt_probe PRIVATE ${CMAKE_SOURCE_DIR}/firmware/port/posix/include)
  target_link_libraries(fw_rt_probe PRIVATE ${CMAKE_DL_LIBS})
  set_target_properties(fw_rt_probe PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  jaco_warnings(fw_rt_probe)
  jaco_add_test(NAME fw_rt_rule SOURCES test_fw_rt_rule.cpp LIBS fw_hil_util LABELS fw hil TIMEOUT 300)
  find_package(Python3 COMPONENTS Interpreter REQUIRED)
  target_compile_definitions(test_fw_rt_rule PRIVATE JACO_RT_PROBE="$<TARGET_FILE:fw_rt_probe>"
    JACO_PYTHON="${Python3_EXECUTABLE}" JACO_FAKE_SPACENAVD_DIR="${CMAKE_SOURCE_DIR}/tests/tools"
    JACO_HOSTSIM_INI="${CMAKE_SOURCE_DIR}/config/jaco-fw-hostsim.ini")
  add_dependencies(test_fw_rt_rule fw_rt_probe jaco-fw jaco-hostsim)
endif()

if(TARGET jaco_fw_app)
  jaco_add_test(NAME fw_options SOURCES test_fw_options.cpp LIBS jaco_fw_app LABELS fw TIMEOUT 60)
  target_compile_definitions(test_fw_options PRIVATE JACO_EXAMPLE_INI="${CMAKE_SOURCE_DIR}/config/jaco-fw.ini")
endif()

# The MCU's compiled-in configuration: generated at build time (as a cross
# tree does, cmake/JacoMcuConfig.cmake) and compared with jaco-fw's own.
if(TARGET jaco-fw-config-gen AND TARGET jaco-fw)
  include(JacoMcuConfig)
  set(_gen_args ${JACO_MCU_CONFIG_HOSTSIM_ARGS})
  jaco_mcu_config(hostsim_test OUT_VAR _gen_c ARGS ${_gen_args} DEPENDS ${JACO_MCU_CONFIG_HOSTSIM_INI})
  jaco_add_test(NAME fw_config_gen SOURCES test_fw_config_gen.cpp
    LIBS jaco_fw_config_hostsim_test jaco_fw_options LABELS fw TIMEOUT 60)
  string(JOIN "|" _gen_args_def ${_gen_args})
  target_compile_definitions(test_fw_config_gen PRIVATE JACO_GEN_ARGS="${_gen_args_def}"
    JACO_FW_EXE="$<TARGET_FILE:jaco-fw>")
  add_dependencies(test_fw_config_gen jaco-fw)
  # Bad INI files and options, unwritable outputs, and a build that runs it.
  find_package(Python3 COMPONENTS Interpreter REQUIRED)
  add_test(NAME fw_config_gen_cli
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_fw_config_gen_cli.py
      --gen $<TARGET_FILE:jaco-fw-config-gen> --fw $<TARGET_FILE:jaco-fw> --source ${CMAKE_SOURCE_DIR}
      --cmake ${CMAKE_COMMAND} --generator ${CMAKE_GENERATOR})
  set_tests_properties(fw_config_gen_cli PROPERTIES TIMEOUT 180 LABELS fw)
endif()

if(TARGET fw_hil_util)
  jaco_add_test(NAME fw_tools SOURCES test_fw_tools.cpp LIBS fw_hil_util LABELS fw hil TIMEOUT 300)
  target_compile_definitions(test_fw_tools PRIVATE JACO_PLOT_EXE="${CMAKE_BINARY_DIR}/bin/jaco-plot"
    JACO_SUMMARY_EXE="${CMAKE_BINARY_DIR}/bin/jaco-fw-summary"
    JACO_PLOT_TASK_EXE="${CMAKE_BINARY_DIR}/bin/jaco-plot-task" JACO_RETIME_EXE="${CMAKE_BINARY_DIR}/bin/jaco-log-retime"
    JACO_PYTHON="${JACO_PYTHON}" JACO_LCMTYPES_PY="${CMAKE_BINARY_DIR}/lcmgen/python"
    JACO_LCMLOG_EDIT="${CMAKE_CURRENT_SOURCE_DIR}/lcmlog_edit.py")
  add_dependencies(test_fw_tools jaco-fw jaco-hostsim jaco-model)
endif()
if(TARGET fw_hil_util AND TARGET jaco_fw_app)
  # Telemetry: the clocks of utime / wall_utime, the start-up steps with their phase.
  jaco_add_test(NAME fw_telemetry SOURCES test_fw_telemetry.cpp LIBS fw_hil_util jaco_fw_app LABELS fw hil TIMEOUT 300)
  add_dependencies(test_fw_telemetry jaco-fw jaco-hostsim)
endif()
if(TARGET jaco_fw_app)
  # Teleoperation: the session file, the replay and pendant sources, the cross-key checks;
  # the libspnav reader against an in-process spacenavd.
  jaco_add_test(NAME fw_teleop SOURCES test_fw_teleop.cpp LIBS jaco_fw_app LABELS fw TIMEOUT 60)
  jaco_add_test(NAME fw_port_spnav SOURCES test_port_spnav.cpp LIBS jaco_fw_app jaco::port_spnav LABELS fw TIMEOUT 120)
endif()
if(TARGET jaco_fw_app)
  jaco_add_test(NAME fw_stats SOURCES test_fw_stats.cpp LIBS jaco_fw_app LABELS fw TIMEOUT 60)
endif()

# jaco-fw's command line as an executable: help, --version, /dev/full, boolean forms, files.
if(TARGET jaco-fw)
  find_package(Python3 COMPONENTS Interpreter REQUIRED)
  add_test(NAME fw_cli COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_fw_cli.py $<TARGET_FILE:jaco-fw>)
  set_tests_properties(fw_cli PROPERTIES LABELS fw TIMEOUT 60)
endif()

# docs/bringup.md's troubleshooting table covers every reason name.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME fw_bringup_doc
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_bringup_doc.py
    ${CMAKE_SOURCE_DIR}/firmware/core/safety/src/safety_names.c ${CMAKE_SOURCE_DIR}/docs/bringup.md)
set_tests_properties(fw_bringup_doc PROPERTIES TIMEOUT 30 LABELS "fw;docs")

# scripts/scalar-table.sh: its bad-input paths exit 2 and run nothing.
add_test(NAME scalar_table_cli
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_scalar_table_cli.sh ${CMAKE_SOURCE_DIR}/scripts/scalar-table.sh)
set_tests_properties(scalar_table_cli PROPERTIES LABELS fw TIMEOUT 60)

# jaco-lcm-spy: --help, bad URLs and no display refused before Java starts (a stand-in java,
# a fake X listener on loopback).
if(JACO_BUILD_TOOLS)
  add_test(NAME lcm_spy_cli
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_lcm_spy_cli.sh ${CMAKE_BINARY_DIR}/bin/jaco-lcm-spy
      ${CMAKE_SOURCE_DIR}/tools/fw/jaco-lcm-spy.sh ${Python3_EXECUTABLE})
  set_tests_properties(lcm_spy_cli PROPERTIES LABELS "fw;tools" TIMEOUT 120)
endif()

# scripts/main-job.sh --live: bad inputs exit 2; over tcpq://127.0.0.1:PORT (Debian's LCM TCP
# server) every logged JOINTS cycle arrives live while the log stays complete.
if(TARGET jaco-fw AND TARGET jaco-hostsim AND JACO_BUILD_TOOLS)
  add_test(NAME main_job_live
    COMMAND ${JACO_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_main_job_live.py
      --main-job ${CMAKE_SOURCE_DIR}/scripts/main-job.sh --build ${CMAKE_BINARY_DIR}
      --lcmtypes ${CMAKE_BINARY_DIR}/lcmgen/python)
  # The main job's lockstep awaits replies against wall-clock deadlines (as fw_hil): run alone.
  set_tests_properties(main_job_live PROPERTIES LABELS "fw;hil" TIMEOUT 300 RUN_SERIAL TRUE)
endif()
