# LCM message types shared by jaco-fw, jaco-hostsim and the tools.
# Every *.lcm here is generated to C (jaco::lcmtypes) and to Java (a jar for lcm-spy)
# and Python (for the plotting tools).
find_program(LCM_GEN lcm-gen REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)

file(GLOB JACO_LCM_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm)
set(_gen ${CMAKE_BINARY_DIR}/lcmgen)
set(_c_sources)
set(_py_outputs)
foreach(f ${JACO_LCM_FILES})
  get_filename_component(_name ${f} NAME_WE)
  # lcm-gen names C files <package>_<struct>; our files are named the same way.
  list(APPEND _c_sources ${_gen}/c/${_name}.c)
  add_custom_command(
    OUTPUT ${_gen}/c/${_name}.c ${_gen}/c/${_name}.h
    COMMAND ${CMAKE_COMMAND} -E make_directory ${_gen}/c ${_gen}/python ${_gen}/java
    COMMAND ${LCM_GEN} -c --c-cpath ${_gen}/c --c-hpath ${_gen}/c --c-no-pubsub ${f}
    COMMAND ${LCM_GEN} -p --ppath ${_gen}/python ${f}
    COMMAND ${LCM_GEN} -j --jpath ${_gen}/java ${f}
    DEPENDS ${f}
    COMMENT "lcm-gen ${_name}.lcm")
endforeach()

if(_c_sources)
  add_library(jaco_lcmtypes STATIC ${_c_sources})
  target_include_directories(jaco_lcmtypes PUBLIC ${_gen}/c)
  target_link_libraries(jaco_lcmtypes PUBLIC PkgConfig::LCM)
  set_target_properties(jaco_lcmtypes PROPERTIES POSITION_INDEPENDENT_CODE ON)
  add_library(jaco::lcmtypes ALIAS jaco_lcmtypes)

  # Types jar for lcm-spy (build/lib/jaco_lcmtypes.jar).
  find_package(Java COMPONENTS Development)
  if(Java_FOUND AND EXISTS /usr/share/java/lcm.jar)
    add_custom_target(jaco_lcmtypes_jar ALL
      COMMAND ${CMAKE_COMMAND} -E make_directory ${_gen}/java_classes
      COMMAND sh -c "${Java_JAVAC_EXECUTABLE} -nowarn -cp /usr/share/java/lcm.jar -d ${_gen}/java_classes $(find ${_gen}/java -name '*.java')"
      COMMAND ${Java_JAR_EXECUTABLE} cf ${CMAKE_BINARY_DIR}/lib/jaco_lcmtypes.jar -C ${_gen}/java_classes .
      DEPENDS ${_c_sources}
      COMMENT "jaco_lcmtypes.jar for lcm-spy"
      VERBATIM)
  endif()
endif()
