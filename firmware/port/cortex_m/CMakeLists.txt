# Cortex-M port (cross builds only): start-up code, linker script for the QEMU MPS2 boards and
# the model self-test ELF (bin/jaco-model-selftest.elf), run by tests/cross under qemu.
if(TARGET jaco_model_fixed AND TARGET jaco_model_float AND TARGET jaco_model_double)
  add_executable(jaco-model-selftest startup.c model_golden.c selftest_main.c)
  set_target_properties(jaco-model-selftest PROPERTIES SUFFIX ".elf")
  target_link_libraries(jaco-model-selftest PRIVATE jaco::model_fixed jaco::model_float jaco::model_double)
  target_link_options(jaco-model-selftest PRIVATE -nostartfiles --specs=rdimon.specs
    -T${CMAKE_CURRENT_SOURCE_DIR}/mps2.ld -Wl,-Map=$<TARGET_FILE:jaco-model-selftest>.map)
  set_target_properties(jaco-model-selftest PROPERTIES LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mps2.ld)
  jaco_warnings(jaco-model-selftest)
endif()
