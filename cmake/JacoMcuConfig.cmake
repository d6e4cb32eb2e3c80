# The configuration compiled into an MCU image (it has no file system).
#
#   jaco_mcu_config(<name> OUT_VAR <var> ARGS <jaco-fw options...> DEPENDS <ini files...>)
#
# adds the build step that runs jaco-fw-config-gen --output
# ${CMAKE_CURRENT_BINARY_DIR}/fw_config_<name>.c <ARGS> and sets <var> to that
# file: it defines fw_config_builtin, fw_config_builtin_ini and
# fw_config_builtin_source (firmware/app/src/fw_config_builtin.h). Where the
# tree has jaco::fw_options_core, it also adds the static library
# jaco_fw_config_<name> of that file for an image to link. The step reruns when an INI file in DEPENDS or the
# generator changes, and a bad setting fails the build with jaco-fw's message.
# ARGS and DEPENDS are relative to the current source directory.
#
# The generator is a host program: JACO_FW_CONFIG_GEN if set (a host tree's
# bin/jaco-fw-config-gen, so that several cross trees share one), else this
# tree's target jaco-fw-config-gen, else (a cross tree) one built for the host
# from this source tree in ${CMAKE_BINARY_DIR}/host-tools, with only what it
# needs (the host's compiler, inih and LCM as for any host tree).

# The main job's scenario on hostsim (scripts/main-job.sh) as generator
# arguments: the cross trees' jaco_fw_config_hostsim and the host's tests of
# it are built from the same.
set(JACO_MCU_CONFIG_HOSTSIM_INI ${CMAKE_CURRENT_LIST_DIR}/../config/jaco-fw-hostsim.ini)
cmake_path(NORMAL_PATH JACO_MCU_CONFIG_HOSTSIM_INI)
set(JACO_MCU_CONFIG_HOSTSIM_ARGS --config ${JACO_MCU_CONFIG_HOSTSIM_INI}
  --controller ct_joint_pd --trajectory sinusoid --duration 16 --clock lockstep)

# The rest once: functions are global, the variables above are per directory.
include_guard(GLOBAL)

set(JACO_FW_CONFIG_GEN "" CACHE FILEPATH
  "jaco-fw-config-gen to run (empty: this tree's, or one built for the host in host-tools/)")

function(_jaco_fw_config_gen exe_var deps_var)
  if(JACO_FW_CONFIG_GEN)
    set(${exe_var} ${JACO_FW_CONFIG_GEN} PARENT_SCOPE)
    set(${deps_var} ${JACO_FW_CONFIG_GEN} PARENT_SCOPE)
  elseif(TARGET jaco-fw-config-gen)
    set(${exe_var} $<TARGET_FILE:jaco-fw-config-gen> PARENT_SCOPE)
    set(${deps_var} jaco-fw-config-gen PARENT_SCOPE)
  elseif(CMAKE_CROSSCOMPILING)
    set(_dir ${CMAKE_BINARY_DIR}/host-tools)
    set(_exe ${_dir}/bin/jaco-fw-config-gen)
    if(NOT TARGET jaco_host_tools)
      include(ExternalProject)
      # The source tree is this one: BUILD_ALWAYS lets the host tree's own
      # dependency check decide what a change rebuilds.
      ExternalProject_Add(jaco_host_tools
        SOURCE_DIR ${PROJECT_SOURCE_DIR}
        BINARY_DIR ${_dir}
        CMAKE_ARGS -DCMAKE_BUILD_TYPE=Release -DJACO_WERROR=${JACO_WERROR}
          -DJACO_BUILD_TESTS=OFF -DJACO_BUILD_HOSTSIM=OFF -DJACO_BUILD_TOOLS=OFF -DJACO_BUILD_BENCH=OFF
        BUILD_COMMAND ${CMAKE_COMMAND} --build ${_dir} --target jaco-fw-config-gen
        INSTALL_COMMAND ""
        BUILD_ALWAYS ON
        BUILD_BYPRODUCTS ${_exe}
        USES_TERMINAL_BUILD ON)
    endif()
    set(${exe_var} ${_exe} PARENT_SCOPE)
    set(${deps_var} jaco_host_tools ${_exe} PARENT_SCOPE)
  else()
    message(FATAL_ERROR "jaco_mcu_config: no jaco-fw-config-gen (set JACO_FW_CONFIG_GEN)")
  endif()
endfunction()

function(jaco_mcu_config name)
  cmake_parse_arguments(C "" "OUT_VAR" "ARGS;DEPENDS" ${ARGN})
  if(NOT C_OUT_VAR)
    message(FATAL_ERROR "jaco_mcu_config(${name}): OUT_VAR is required")
  endif()
  if(C_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "jaco_mcu_config(${name}): unknown arguments ${C_UNPARSED_ARGUMENTS}")
  endif()
  _jaco_fw_config_gen(_exe _deps)
  set(_out ${CMAKE_CURRENT_BINARY_DIR}/fw_config_${name}.c)
  add_custom_command(OUTPUT ${_out}
    COMMAND ${_exe} --output ${_out} ${C_ARGS}
    DEPENDS ${_deps} ${C_DEPENDS}
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
    COMMENT "jaco-fw-config-gen: MCU configuration ${name}"
    VERBATIM)
  if(TARGET jaco_fw_options_core)
    add_library(jaco_fw_config_${name} STATIC ${_out})
    target_link_libraries(jaco_fw_config_${name} PUBLIC jaco_fw_options_core)
    jaco_warnings(jaco_fw_config_${name})
  endif()
  set(${C_OUT_VAR} ${_out} PARENT_SCOPE)
endfunction()
