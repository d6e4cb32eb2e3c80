# jaco-plot: reference vs measured per joint from a jaco-fw LCM log (PNG), or hostsim's
# truth against the measured angles (--truth); jaco-plot-task: the task-space plots and
# metrics (jaco_plot_task.py). Installed as build*/bin/<name>, run with the project's venv
# python (scripts/deps.sh: Debian matplotlib + PyPI lcm), types from build*/lcmgen/python.
set(JACO_LCMGEN_PYTHON ${CMAKE_BINARY_DIR}/lcmgen/python)
foreach(pair "jaco-plot.py;jaco-plot" "jaco_plot_task.py;jaco-plot-task")
  list(GET pair 0 src)
  list(GET pair 1 dst)
  configure_file(${src} ${CMAKE_CURRENT_BINARY_DIR}/${dst}.body @ONLY)
  file(READ ${CMAKE_CURRENT_BINARY_DIR}/${dst}.body _body)
  string(REGEX REPLACE "^#![^\n]*\n" "#!${JACO_PYTHON}\n" _body "${_body}")
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/${dst}.tmp "${_body}")
  file(COPY ${CMAKE_CURRENT_BINARY_DIR}/${dst}.tmp DESTINATION ${CMAKE_BINARY_DIR}/bin
       FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
  file(RENAME ${CMAKE_BINARY_DIR}/bin/${dst}.tmp ${CMAKE_BINARY_DIR}/bin/${dst})
endforeach()
