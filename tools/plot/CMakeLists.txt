# jaco-plot: reference vs measured per joint from a jaco-fw LCM log (PNG).
# Installed as build*/bin/jaco-plot, run with the project's venv python
# (scripts/deps.sh: Debian matplotlib + PyPI lcm), types from build*/lcmgen/python.
set(JACO_LCMGEN_PYTHON ${CMAKE_BINARY_DIR}/lcmgen/python)
configure_file(jaco-plot.py ${CMAKE_CURRENT_BINARY_DIR}/jaco-plot.body @ONLY)
file(READ ${CMAKE_CURRENT_BINARY_DIR}/jaco-plot.body _body)
string(REGEX REPLACE "^#![^\n]*\n" "#!${JACO_PYTHON}\n" _body "${_body}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/jaco-plot.tmp "${_body}")
file(COPY ${CMAKE_CURRENT_BINARY_DIR}/jaco-plot.tmp DESTINATION ${CMAKE_BINARY_DIR}/bin
     FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
file(RENAME ${CMAKE_BINARY_DIR}/bin/jaco-plot.tmp ${CMAKE_BINARY_DIR}/bin/jaco-plot)
