# Benchmarks: programs and scripts that print measured numbers side by side with
# their peers, as ratios. Not part of the test suite.
foreach(d rs485 model hostsim fw)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${d}/CMakeLists.txt)
    add_subdirectory(${d})
  endif()
endforeach()
