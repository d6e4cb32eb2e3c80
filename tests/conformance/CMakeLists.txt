# Conformance: the bus as the public notes describe it (docs/protocol.md),
# checked from outside by scripted peers that share no code with hostsim or
# jaco-fw: the 2019 client against jaco-hostsim, a scripted arm against jaco-fw.
find_package(Python3 COMPONENTS Interpreter REQUIRED)

if(TARGET jaco-hostsim)
  # Realtime hostsim (wall clock): run alone so the measured reply share is
  # not that of a machine busy with parallel tests.
  add_test(NAME conform_hostsim_client_2019
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_hostsim_client_2019.py
      --hostsim $<TARGET_FILE:jaco-hostsim>)
  set_tests_properties(conform_hostsim_client_2019 PROPERTIES TIMEOUT 120 LABELS "conform;hostsim"
    RUN_SERIAL TRUE)
endif()

if(TARGET jaco-fw)
  add_test(NAME conform_fw_scripted_arm
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_fw_scripted_arm.py
      --fw $<TARGET_FILE:jaco-fw>)
  set_tests_properties(conform_fw_scripted_arm PROPERTIES TIMEOUT 120 LABELS "conform;fw")
endif()
