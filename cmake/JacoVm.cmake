# Tests that run a shell script inside a small qemu VM with Debian's generic
# kernel (CAN modules loaded, vcan0/vcan1 and the vxcan pair up), through
# tests/vm/jaco-vm-run. scripts/vm-kernel.sh fetches the kernel; a missing
# qemu, busybox or kernel makes the test FAIL with the reason (exit 3).
#
#   jaco_vm_test(NAME name SCRIPT file [EXES target-or-path...] [FILES path...]
#                [TREES dir...] [ENV K=V...] [TIMEOUT s])
# registers the ctest vm_<name>. EXES are copied with their libraries and are
# on the VM's PATH by base name; FILES and TREES appear at the same absolute
# path. TIMEOUT (default 300) is ctest's limit; the VM gets 20 s less, so a
# hang is reported by jaco-vm-run (exit 4) rather than killed by ctest.
# Default as scripts/vm-kernel.sh's: $JACO_VM_KERNEL_DIR, else the repo's cache.
if(DEFINED ENV{JACO_VM_KERNEL_DIR} AND NOT "$ENV{JACO_VM_KERNEL_DIR}" STREQUAL "")
  set(_jaco_vm_kdir "$ENV{JACO_VM_KERNEL_DIR}")
else()
  set(_jaco_vm_kdir "${CMAKE_SOURCE_DIR}/.cache/vm-kernel")
endif()
set(JACO_VM_KERNEL_DIR "${_jaco_vm_kdir}" CACHE PATH
  "Kernel and CAN modules of the test VM (scripts/vm-kernel.sh DIR)")
set(JACO_VM_RUN "${CMAKE_SOURCE_DIR}/tests/vm/jaco-vm-run")

function(jaco_vm_test)
  cmake_parse_arguments(V "" "NAME;SCRIPT;TIMEOUT" "EXES;FILES;TREES;ENV" ${ARGN})
  if(NOT V_NAME OR NOT V_SCRIPT)
    message(FATAL_ERROR "jaco_vm_test: NAME and SCRIPT are required")
  endif()
  if(NOT V_TIMEOUT)
    set(V_TIMEOUT 300)
  endif()
  math(EXPR _vm_timeout "${V_TIMEOUT} - 20")
  get_filename_component(_script "${V_SCRIPT}" ABSOLUTE)
  set(_args --kernel-dir "${JACO_VM_KERNEL_DIR}" --out "${CMAKE_BINARY_DIR}/vm/${V_NAME}"
    --timeout ${_vm_timeout})
  foreach(e IN LISTS V_EXES)
    if(TARGET ${e})
      list(APPEND _args --exe "$<TARGET_FILE:${e}>")
    else()
      list(APPEND _args --exe "${e}")
    endif()
  endforeach()
  foreach(f IN LISTS V_FILES)
    list(APPEND _args --file "${f}")
  endforeach()
  foreach(t IN LISTS V_TREES)
    list(APPEND _args --tree "${t}")
  endforeach()
  foreach(kv IN LISTS V_ENV)
    list(APPEND _args --env "${kv}")
  endforeach()
  add_test(NAME vm_${V_NAME} COMMAND ${JACO_VM_RUN} ${_args} "${_script}")
  set_tests_properties(vm_${V_NAME} PROPERTIES TIMEOUT ${V_TIMEOUT} LABELS vm)
endfunction()
