# jaco-fw-mcu: the controller as bare-metal Cortex-M firmware (cross trees
# only). One image per configuration: jaco_mcu_image(NAME ARGS ...) compiles
# the INI and options given (jaco-fw-config-gen, cmake/JacoMcuConfig.cmake)
# into bin/jaco-fw-mcu-NAME.elf, with its .bin, .hex, map and a size report
# per module printed by the build.
if(NOT CMAKE_CROSSCOMPILING OR NOT TARGET jaco::core_runtime OR NOT TARGET jaco::port_cortex_m
   OR NOT COMMAND jaco_mcu_config OR NOT TARGET jaco::fw_options_core)
  message(STATUS "jaco-fw-mcu: the Cortex-M port or the configuration generator is missing, skipped")
  return()
endif()

# LCM types, encoded with lcm-gen's C encoders as on Linux; lcm_coretypes.h
# (header only) is copied from the host's LCM into the build tree, so the
# cross compiler sees that one header and nothing else of /usr/include.
find_program(JACO_LCM_GEN lcm-gen REQUIRED)
find_file(JACO_LCM_CORETYPES lcm_coretypes.h PATHS /usr/include/lcm NO_DEFAULT_PATH NO_CMAKE_FIND_ROOT_PATH REQUIRED)
set(_lcm_inc ${CMAKE_BINARY_DIR}/lcm-include)
configure_file(${JACO_LCM_CORETYPES} ${_lcm_inc}/lcm/lcm_coretypes.h COPYONLY)
set(_gen ${CMAKE_BINARY_DIR}/lcmgen/c)
set(_lcm_c)
foreach(t jaco_fw_joint_state_t jaco_fw_status_t jaco_fw_event_t jaco_fw_teleop_t)
  set(_f ${PROJECT_SOURCE_DIR}/lcmtypes/${t}.lcm)
  list(APPEND _lcm_c ${_gen}/${t}.c)
  add_custom_command(OUTPUT ${_gen}/${t}.c ${_gen}/${t}.h
    COMMAND ${CMAKE_COMMAND} -E make_directory ${_gen}
    COMMAND ${JACO_LCM_GEN} -c --c-cpath ${_gen} --c-hpath ${_gen} --c-no-pubsub ${_f}
    DEPENDS ${_f} COMMENT "lcm-gen ${t}.lcm (C, for the MCU)")
endforeach()
add_library(jaco_lcmtypes_mcu STATIC ${_lcm_c})
target_include_directories(jaco_lcmtypes_mcu SYSTEM PUBLIC ${_gen} ${_lcm_inc})

# RAM per board: the M7 boards (an STM32F7 has 512 KiB, an H7 1 MiB) keep
# jaco-fw's layout; the STM32F405 (128 KiB SRAM + 64 KiB CCM) keeps no copy
# of the recorder, coarser histograms and fewer telemetry records.
if(JACO_CORTEX_M_BOARD STREQUAL "netduinoplus2")
  set(_snap OFF)
  set(_fine 1000)
  set(_coarse 20)
  set(_ring 16)
else()
  set(_snap ON)
  set(_fine 5000)
  set(_coarse 100)
  set(_ring 64)
endif()

# The run shared with jaco-fw (firmware/app/src), compiled for the MCU.
set(_app ${PROJECT_SOURCE_DIR}/firmware/app/src)
add_library(jaco_fw_run_mcu STATIC ${_app}/fw_run.c ${_app}/fw_stats.c ${_app}/fw_telem_encode.c)
target_include_directories(jaco_fw_run_mcu PUBLIC ${_app})
target_link_libraries(jaco_fw_run_mcu PUBLIC jaco::fw_options_core jaco::core_runtime jaco::core_math jaco::port_cortex_m
  jaco_lcmtypes_mcu m)
jaco_warnings(jaco_fw_run_mcu)
# The summary's histograms: 1 us bins up to FINE us, then 1 ms bins (4 per
# histogram, 4 bytes a bin: 80 KiB at the defaults against jaco-fw's 328 KiB).
set(JACO_MCU_HIST_FINE_BINS ${_fine} CACHE STRING "summary histograms: 1 us bins")
set(JACO_MCU_HIST_COARSE_BINS ${_coarse} CACHE STRING "summary histograms: 1 ms bins after the fine ones")
target_compile_definitions(jaco_fw_run_mcu PUBLIC FW_HIST_FINE_BINS=${JACO_MCU_HIST_FINE_BINS}u
  FW_HIST_COARSE_BINS=${JACO_MCU_HIST_COARSE_BINS}u)

# The flight recorder's copy at the fault (one more recorder in RAM).
option(JACO_MCU_FAULT_SNAPSHOT "keep the flight recorder as it was when a fault latched" ${_snap})
# UART rates: the MPS2's CMSDK UART divides its 25 MHz clock by at least 16,
# so 1.5625 Mbit/s is its fastest; the STM32F405's USARTs reach 3 Mbit/s.
# The bus rate goes into every image's configuration ([link] baud).
if(JACO_CORTEX_M_BOARD STREQUAL "mps2")
  set(_fastest 1562500)
else()
  set(_fastest 3000000)
endif()
set(JACO_MCU_BUS_BAUD ${_fastest} CACHE STRING "RS-485 bus UART rate of the images, bit/s")
set(JACO_MCU_TELEM_BAUD ${_fastest} CACHE STRING "telemetry UART rate, bit/s")
set(JACO_MCU_TELEM_RING_LEN ${_ring} CACHE STRING "telemetry records waiting for the line (a power of two)")
if(JACO_MCU_FAULT_SNAPSHOT)
  set(MCU_FAULT_SNAPSHOT 1)
else()
  set(MCU_FAULT_SNAPSHOT 0)
endif()
configure_file(src/mcu_build.h.in ${CMAKE_CURRENT_BINARY_DIR}/include/mcu_build.h @ONLY)

find_package(Python3 COMPONENTS Interpreter REQUIRED)
set(_size_report ${PROJECT_SOURCE_DIR}/cmake/mcu_size_report.py)

# jaco_mcu_image(NAME [ARGS generator args...] [DEPENDS files...])
function(jaco_mcu_image name)
  cmake_parse_arguments(I "" "" "ARGS;DEPENDS" ${ARGN})
  set(_t jaco-fw-mcu-${name})
  jaco_mcu_config(${name} OUT_VAR _cfg_src ARGS --baud ${JACO_MCU_BUS_BAUD} ${I_ARGS} DEPENDS ${I_DEPENDS})
  add_executable(${_t} ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/src/mcu_main.c ${_cfg_src})
  target_include_directories(${_t} PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/include)
  target_link_libraries(${_t} PRIVATE jaco_fw_run_mcu jaco_fw_config_${name})
  jaco_cortex_m_elf(${_t})
  # Every heap call is counted (mcu_main.c): none may come once the cycles run.
  target_link_options(${_t} PRIVATE -Wl,--wrap=_malloc_r -Wl,--wrap=_realloc_r)
  add_custom_command(TARGET ${_t} POST_BUILD
    COMMAND ${CMAKE_OBJCOPY} -O binary $<TARGET_FILE:${_t}> $<TARGET_FILE_DIR:${_t}>/${_t}.bin
    COMMAND ${CMAKE_OBJCOPY} -O ihex $<TARGET_FILE:${_t}> $<TARGET_FILE_DIR:${_t}>/${_t}.hex
    COMMAND ${CMAKE_SIZE} $<TARGET_FILE:${_t}>
    COMMAND ${Python3_EXECUTABLE} ${_size_report} $<TARGET_FILE:${_t}>.map --title ${_t}
    COMMENT "${_t}: .bin, .hex and size report" VERBATIM)
endfunction()

# Which images this tree builds: the Cortex-M7 tree all of them (tests/mcu,
# bench/mcu); the netduinoplus2 tree (M4F, single-precision FPU) the main job
# with the model in double (soft-float) and in float, and their cost images;
# other trees none.
if(JACO_ARM_CPU STREQUAL "m7")
  set(_default_images all)
elseif(JACO_CORTEX_M_BOARD STREQUAL "netduinoplus2")
  set(_default_images "mainjob;mainjob_float;cost_ct_joint_pd;cost_ct_joint_pd_float")
else()
  set(_default_images "")
endif()
set(JACO_MCU_IMAGES "${_default_images}" CACHE STRING "MCU images to build: all, or a list of names")
function(jaco_mcu_image_if name)
  if(JACO_MCU_IMAGES STREQUAL "all" OR name IN_LIST JACO_MCU_IMAGES)
    jaco_mcu_image(${name} ${ARGN})
  endif()
endfunction()

# The main job's scenario (scripts/main-job.sh): ct_joint_pd on the eq 5.3
# sinusoid for 16 s, lockstep, hostsim's friction as feed-forward; also with
# the model evaluated in float and in fixed point ([model] scalar).
set(_hostsim_ini ${PROJECT_SOURCE_DIR}/config/jaco-fw-hostsim.ini)
set(_mainjob --config ${_hostsim_ini} --controller ct_joint_pd --trajectory sinusoid --duration 16 --clock lockstep)
jaco_mcu_image_if(mainjob ARGS ${_mainjob} DEPENDS ${_hostsim_ini})
jaco_mcu_image_if(mainjob_float ARGS ${_mainjob} --model-scalar float DEPENDS ${_hostsim_ini})
jaco_mcu_image_if(mainjob_fixed ARGS ${_mainjob} --model-scalar fixed DEPENDS ${_hostsim_ini})

# The fault cases of tests/mcu (the Linux HIL suite's options, on hostsim's
# modelled arm): the silent actuator's short miss streak and watchdog; a
# 4 s sinusoid with the defaults (NaN), the same with framed bus bytes
# (corruption); an endless sinusoid the bridge's stop request ends.
jaco_mcu_image_if(faults ARGS --trajectory sinusoid --duration 4 --clock lockstep
  --limits-max-consecutive-misses 4 --link-reply-timeout-ms 50 --startup-torque-inactivity-ms 150)
jaco_mcu_image_if(sinus4 ARGS --trajectory sinusoid --duration 4 --clock lockstep)
jaco_mcu_image_if(sinus4_framed ARGS --trajectory sinusoid --duration 4 --clock lockstep --framing framed)
jaco_mcu_image_if(endless ARGS --trajectory sinusoid --duration 0 --clock lockstep)

# bench/mcu/mcu-cost.sh: one image per controller, lockstep; ct_joint_pd on
# the eq 5.3 sinusoid for 16 s on hostsim's arm exactly as modelled, with the
# model in each scalar (docs/firmware.md's "modelled" rows); the task
# controllers on task_quintic for 4 s on hostsim's full arm.
set(_cost --controller ct_joint_pd --trajectory sinusoid --duration 16 --clock lockstep)
jaco_mcu_image_if(cost_ct_joint_pd ARGS ${_cost})
jaco_mcu_image_if(cost_ct_joint_pd_float ARGS ${_cost} --model-scalar float)
jaco_mcu_image_if(cost_ct_joint_pd_fixed ARGS ${_cost} --model-scalar fixed)
foreach(c jt_pid nullspace_pinv nullspace_dyn posture_ref)
  jaco_mcu_image_if(cost_${c} ARGS --controller ${c} --trajectory task_quintic --duration 4 --clock lockstep)
endforeach()
