# Fault campaign: jaco-fault-seed (one seeded fault run of jaco-fw against jaco-hostsim, checked
# from hostsim's record and truth) and jaco-fault-campaign (seeds in a process pool, the merged
# table). Python 3 standard library only; installed as build*/bin/jaco-fault-seed and
# build*/bin/jaco-fault-campaign beside the binaries they run (docs/campaign.md).
find_package(Python3 COMPONENTS Interpreter REQUIRED)
foreach(pair "jaco-fault-seed.py;jaco-fault-seed" "jaco-fault-campaign.py;jaco-fault-campaign")
  list(GET pair 0 src)
  list(GET pair 1 dst)
  file(READ ${CMAKE_CURRENT_SOURCE_DIR}/${src} _body)
  string(REGEX REPLACE "^#![^\n]*\n" "#!${Python3_EXECUTABLE}\n" _body "${_body}")
  string(REPLACE "@JACO_FW_HOSTSIM_INI@" "${CMAKE_SOURCE_DIR}/config/jaco-fw-hostsim.ini" _body "${_body}")
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/${dst} "${_body}")
  file(COPY ${CMAKE_CURRENT_BINARY_DIR}/${dst} DESTINATION ${CMAKE_BINARY_DIR}/bin
       FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${src})
endforeach()
