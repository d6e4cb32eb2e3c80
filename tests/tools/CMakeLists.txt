# Tools: the fault campaign's bad-input paths and table (fast), and a bounded campaign sample
# against this tree's jaco-fw and jaco-hostsim that fails on any violation (docs/campaign.md).
find_package(Python3 COMPONENTS Interpreter REQUIRED)
if(TARGET jaco-hostsim AND TARGET jaco-fw)
  add_test(NAME campaign_cli
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_campaign_cli.py --bin ${CMAKE_BINARY_DIR}/bin)
  set_tests_properties(campaign_cli PROPERTIES TIMEOUT 120 LABELS "tools;campaign")
  # JACO_CAMPAIGN_CI_SEEDS seeds in 2 worker processes: measured at most 3 minutes on the 2-core
  # development VM under load (docs/campaign.md). The result files stay in
  # build*/tests/campaign-ci for jaco-fault-campaign --merge and the replay lines.
  set(JACO_CAMPAIGN_CI_SEEDS "1-40" CACHE STRING "seeds of the campaign_ci test")
  add_test(NAME campaign_ci
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tools/campaign/jaco-fault-campaign.py
      --seeds ${JACO_CAMPAIGN_CI_SEEDS} -j 2 --quiet --bin ${CMAKE_BINARY_DIR}/bin
      --out ${CMAKE_BINARY_DIR}/tests/campaign-ci)
  set_tests_properties(campaign_ci PROPERTIES TIMEOUT 300 LABELS "tools;campaign" RUN_SERIAL TRUE)
endif()

# One bus baud range (rs485_proto's RS_BAUD_MIN/MAX): both ends and one beyond them for
# jaco-fw, jaco-hostsim, rs485-budget, rs485-sniff and the capture file's baud line.
if(TARGET jaco-fw AND TARGET jaco-hostsim AND TARGET rs485-budget AND TARGET rs485-sniff AND TARGET rs485-decode)
  add_test(NAME baud_range
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_baud_range.py --bin ${CMAKE_BINARY_DIR}/bin
      --header ${CMAKE_SOURCE_DIR}/rs485_proto/include/rs485/rs_link.h)
  set_tests_properties(baud_range PROPERTIES TIMEOUT 60 LABELS "tools;rs485")
endif()

# jaco-uart-bridge against a fake MCU on a Unix socket and a pty (docs/mcu-telemetry.md).
if(TARGET jaco-uart-bridge)
  add_test(NAME uart_bridge
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_uart_bridge.py --bin ${CMAKE_BINARY_DIR}/bin)
  set_tests_properties(uart_bridge PROPERTIES TIMEOUT 120 LABELS "tools;mcu")
endif()
if(TARGET jaco_uart_bridge)
  jaco_add_test(NAME uart_bridge_frames SOURCES test_uart_bridge_frames.cpp LIBS jaco_uart_bridge
    LABELS tools mcu TIMEOUT 60)
endif()

# jaco-pendant: the script parser, the period's frames and the candump lines on the host; the
# CLI's bad-input paths, the dry-run frames checked by pendant_check (the core's CRC-8) and the
# space mouse through libspnav against a fake spacenavd (docs/can-profile.md).
if(TARGET jaco_pendant)
  jaco_add_test(NAME pendant_parts SOURCES test_pendant_parts.cpp LIBS jaco_pendant LABELS tools operator
    TIMEOUT 60)
  add_executable(pendant_check pendant_check.c)
  target_link_libraries(pendant_check PRIVATE jaco::core_operator)
  set_target_properties(pendant_check PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  jaco_warnings(pendant_check)
endif()
if(TARGET jaco-pendant AND TARGET pendant_check)
  add_test(NAME pendant_cli
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_pendant_cli.py --bin ${CMAKE_BINARY_DIR}/bin)
  set_tests_properties(pendant_cli PROPERTIES TIMEOUT 120 LABELS "tools;operator")
endif()
# The fake spacenavd replaying a teleoperation session (docs/teleop.md) to libspnav itself
# (ctypes on Debian's libspnav 1.0, no X11, no device); its bad-input paths.
add_test(NAME fake_spacenavd
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_fake_spacenavd.py)
set_tests_properties(fake_spacenavd PROPERTIES TIMEOUT 120 LABELS "tools;teleop")
# jaco-pendant in the VM (tests/vm/pendant_vm.sh): on vcan0 beside candump, with cansend playing
# the controller (cmake/JacoVm.cmake; a missing qemu, kernel or can-utils fails the test).
include(JacoVm OPTIONAL RESULT_VARIABLE JACO_VM_MODULE)
if(JACO_VM_MODULE AND TARGET jaco-pendant AND TARGET pendant_check)
  jaco_vm_test(NAME pendant SCRIPT ${CMAKE_SOURCE_DIR}/tests/vm/pendant_vm.sh
    EXES jaco-pendant pendant_check /usr/bin/candump /usr/bin/cansend TIMEOUT 240)
endif()
# jaco-plot's -o: every bad output path exits 2 before the log is read (the venv's lcm and
# matplotlib: without them the test fails).
if(JACO_BUILD_TOOLS AND TARGET jaco_lcmtypes)
  add_test(NAME plot_cli
    COMMAND ${JACO_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_plot_cli.py --plot ${CMAKE_BINARY_DIR}/bin/jaco-plot
      --lcmtypes ${CMAKE_BINARY_DIR}/lcmgen/python)
  set_tests_properties(plot_cli PROPERTIES TIMEOUT 180 LABELS "tools;plot")
endif()
