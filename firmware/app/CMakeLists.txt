# jaco-fw: the controller executable (Linux port + the OS-free core), and the
# part of its options every target builds (the MCU's configuration).
if(NOT TARGET jaco::core_runtime)
  message(STATUS "jaco-fw: core runtime missing, skipped")
  return()
endif()

# The settings, their defaults and the conversion into jc_config: no file, no
# OS (fw_options.h). fw_options_to_core is each target's: the MCU's here,
# Linux's with the reading of the options (jaco_fw_options below).
add_library(jaco_fw_options_core STATIC src/fw_options_core.c)
target_include_directories(jaco_fw_options_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(jaco_fw_options_core PUBLIC jaco::core_runtime PRIVATE jaco::core_math m)
jaco_warnings(jaco_fw_options_core)
add_library(jaco::fw_options_core ALIAS jaco_fw_options_core)

if(CMAKE_CROSSCOMPILING)
  target_sources(jaco_fw_options_core PRIVATE src/fw_options_mcu.c)
  # An MCU image's configuration, generated at build time from the main job's
  # scenario on hostsim (cmake/JacoMcuConfig.cmake, which also gives the
  # firmware its jaco_mcu_config): libjaco_fw_config_hostsim.a.
  include(JacoMcuConfig)
  jaco_mcu_config(hostsim OUT_VAR _hostsim_c ARGS ${JACO_MCU_CONFIG_HOSTSIM_ARGS}
    DEPENDS ${JACO_MCU_CONFIG_HOSTSIM_INI})
  # bin/jaco-config-selftest.elf: that configuration converted and validated on
  # the MCU, printed for tests/cross to compare with the host's.
  # Linked as the port's self-tests are (start-up code, linker script,
  # semihosting): by jaco_cortex_m_elf where the port publishes its board
  # (JACO_CORTEX_M_STARTUP), else with the mps2 board's files.
  set(_mps2 ${PROJECT_SOURCE_DIR}/firmware/port/cortex_m/mps2)
  get_property(_board_startup GLOBAL PROPERTY JACO_CORTEX_M_STARTUP)
  if(TARGET jaco::port_cortex_m AND (_board_startup OR EXISTS ${_mps2}/mps2.ld))
    add_executable(jaco-config-selftest selftest/fw_config_dump.c selftest/fw_config_selftest_main.c)
    target_include_directories(jaco-config-selftest PRIVATE selftest)
    target_link_libraries(jaco-config-selftest PRIVATE jaco_fw_config_hostsim jaco::port_cortex_m)
    if(_board_startup)
      jaco_cortex_m_elf(jaco-config-selftest)
    else()
      target_sources(jaco-config-selftest PRIVATE ${_mps2}/startup.c)
      set_target_properties(jaco-config-selftest PROPERTIES SUFFIX ".elf" LINK_DEPENDS ${_mps2}/mps2.ld)
      target_link_options(jaco-config-selftest PRIVATE -nostartfiles --specs=rdimon.specs -T${_mps2}/mps2.ld)
      jaco_warnings(jaco-config-selftest)
    endif()
  endif()
  return()
endif()

if(NOT TARGET jaco_port_posix)
  message(STATUS "jaco-fw: Linux port missing, skipped")
  return()
endif()

# Reading the options on Linux: INI file and command line (fw_options_cli.h,
# which fw_options.h includes for whoever links this).
add_library(jaco_fw_options STATIC src/fw_options_cli.c)
target_link_libraries(jaco_fw_options PUBLIC jaco_fw_options_core jaco::port_posix)
target_compile_definitions(jaco_fw_options PUBLIC JACO_FW_OPTIONS_CLI PRIVATE JACO_FW_VERSION="${PROJECT_VERSION}")
jaco_warnings(jaco_fw_options)

# The MCU's configuration as C, checked as jaco-fw checks it (needs no LCM).
add_executable(jaco-fw-config-gen src/fw_config_gen.c src/fw_config_emit.c)
target_link_libraries(jaco-fw-config-gen PRIVATE jaco_fw_options)
jaco_warnings(jaco-fw-config-gen)

# lcmtypes/ is added after firmware/ (top-level order), so its target is
# referenced by name and resolved at generate time; our jaco_fw_*.lcm files
# guarantee it exists.
# Everything but main() in a library, so tests can check option handling.
add_library(jaco_fw_app STATIC src/fw_stats.c src/fw_run.c src/fw_telem_encode.c src/fw_telemetry.c
  src/fw_monitor.c src/fw_operator.c src/fw_teleop.c src/fw_teleop_session.c)
target_include_directories(jaco_fw_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(jaco_fw_app PUBLIC jaco_fw_options jaco::core_runtime jaco::core_operator jaco::core_math
  jaco::port_posix jaco::port_opbus jaco::port_spnav jaco_lcmtypes m)
jaco_warnings(jaco_fw_app)

add_executable(jaco-fw src/fw_main.c)
target_link_libraries(jaco-fw PRIVATE jaco_fw_app)
jaco_warnings(jaco-fw)
