# jaco-fw companions: jaco-fw-summary (the run summary from a log), jaco-log-retime (a
# log re-stamped on utime for lcm-logplayer) and
# jaco-lcm-spy (lcm-spy with the project's types jar).
set(JACO_LCMGEN_PYTHON ${CMAKE_BINARY_DIR}/lcmgen/python)
set(JACO_TYPES_JAR ${CMAKE_BINARY_DIR}/lib/jaco_lcmtypes.jar)
foreach(pair "jaco-fw-summary.py;jaco-fw-summary" "jaco-log-retime.py;jaco-log-retime" "jaco-lcm-spy.sh;jaco-lcm-spy")
  list(GET pair 0 src)
  list(GET pair 1 dst)
  configure_file(${src} ${CMAKE_CURRENT_BINARY_DIR}/${dst}.body @ONLY)
  file(READ ${CMAKE_CURRENT_BINARY_DIR}/${dst}.body _body)
  if(src MATCHES "\\.py$")
    string(REGEX REPLACE "^#![^\n]*\n" "#!${JACO_PYTHON}\n" _body "${_body}")
  endif()
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/${dst} "${_body}")
  file(COPY ${CMAKE_CURRENT_BINARY_DIR}/${dst} DESTINATION ${CMAKE_BINARY_DIR}/bin
       FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
endforeach()
