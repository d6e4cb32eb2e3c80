# Tests in a real Linux kernel: a qemu VM (cmake/JacoVm.cmake, tests/vm/jaco-vm-run)
# with vcan, for the SocketCAN code this machine's kernel cannot run.
include(JacoVm)

# The runner itself: bad input on the host, and a VM whose script fails or hangs.
add_test(NAME jaco_vm_run_usage COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_jaco_vm_run.sh usage ${JACO_VM_RUN})
add_test(NAME vm_runner_fail COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_jaco_vm_run.sh fail ${JACO_VM_RUN}
  ${JACO_VM_KERNEL_DIR} ${CMAKE_BINARY_DIR}/vm/runner_fail)
add_test(NAME vm_runner_hang COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_jaco_vm_run.sh hang ${JACO_VM_RUN}
  ${JACO_VM_KERNEL_DIR} ${CMAKE_BINARY_DIR}/vm/runner_hang)
add_test(NAME jaco_vm_kernel_usage COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_jaco_vm_run.sh kernel-usage
  ${CMAKE_SOURCE_DIR}/scripts/vm-kernel.sh)
set_tests_properties(jaco_vm_run_usage jaco_vm_kernel_usage PROPERTIES TIMEOUT 60)
set_tests_properties(vm_runner_fail vm_runner_hang PROPERTIES TIMEOUT 240 LABELS vm)

# The SocketCAN operator bus: linked statically (the VM has no C library).
if(TARGET jaco_port_opbus)
  add_executable(test_port_opbus test_port_opbus.c)
  set_target_properties(test_port_opbus PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  target_link_libraries(test_port_opbus PRIVATE jaco::port_opbus)
  target_link_options(test_port_opbus PRIVATE -static)
  jaco_warnings(test_port_opbus)
  jaco_vm_test(NAME port_opbus SCRIPT port_opbus.sh EXES test_port_opbus /usr/bin/candump TIMEOUT 300)
  # On a kernel without AF_CAN (this kind of build machine), the message a user sees.
  add_test(NAME port_opbus_no_af_can COMMAND test_port_opbus host-kernel)
  set_tests_properties(port_opbus_no_af_can PROPERTIES TIMEOUT 60)
endif()

# jaco-fw and hostsim obeying a scripted pendant on vcan0 (tests/vm/operator_hil.sh),
# then the bus of every run decoded with the profile's DBC on the host.
if(TARGET jaco-fw AND TARGET jaco-hostsim AND TARGET jaco-pendant AND TARGET fw_rt_probe)
  jaco_vm_test(NAME operator_hil SCRIPT operator_hil.sh
    EXES jaco-fw jaco-hostsim jaco-pendant /usr/bin/candump /usr/bin/cansend
    FILES ${PROJECT_SOURCE_DIR}/config/jaco-fw-hostsim.ini $<TARGET_FILE:fw_rt_probe>
    TREES ${PROJECT_SOURCE_DIR}/hostsim/models
    ENV HOSTSIM_INI=${PROJECT_SOURCE_DIR}/config/jaco-fw-hostsim.ini RT_PROBE=$<TARGET_FILE:fw_rt_probe>
    TIMEOUT 900)
  # Alone: its runs are timed by the VM's clock (the pendant script's pushes and waits, the
  # teleop run's reference speed), and the VM is emulated, so other tests' load starves it.
  set_tests_properties(vm_operator_hil PROPERTIES FIXTURES_SETUP operator_hil RUN_SERIAL TRUE)
endif()
if(TARGET jaco-fw AND TARGET jaco-hostsim AND TARGET jaco-pendant)
  # cantools and lcm come from the venv (JACO_PYTHON); without them the check fails.
  add_test(NAME operator_hil_bus
    COMMAND ${JACO_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_operator_hil.py
      --dbc ${PROJECT_SOURCE_DIR}/tools/operator/jaco_operator.dbc --dir ${CMAKE_BINARY_DIR}/vm/operator_hil
      --lcmtypes ${CMAKE_BINARY_DIR}/lcmgen/python)
  set_tests_properties(operator_hil_bus PROPERTIES FIXTURES_REQUIRED operator_hil TIMEOUT 120 LABELS "vm;operator")
endif()
