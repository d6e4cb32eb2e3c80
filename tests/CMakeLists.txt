# Tests mirror modules: one folder per module, registered with jaco_add_test().
foreach(d rs485_proto model core hostsim fw tools ros cross mcu conformance vm)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${d}/CMakeLists.txt)
    add_subdirectory(${d})
  endif()
endforeach()

# The sanitizer tree (scripts/test.sh builds it) runs as one test of this tree,
# so the whole suite closes with one summary.
set(JACO_ASAN_BUILD_DIR "" CACHE PATH "Build tree configured with JACO_SANITIZE=ON")
if(JACO_ASAN_BUILD_DIR)
  add_test(NAME asan_ubsan_suite
    COMMAND ${CMAKE_CTEST_COMMAND} --test-dir ${JACO_ASAN_BUILD_DIR} --output-on-failure)
  set_tests_properties(asan_ubsan_suite PROPERTIES TIMEOUT 1200)
endif()
