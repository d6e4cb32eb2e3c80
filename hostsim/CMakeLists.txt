# jaco-hostsim: ODE model of the JACO2, emulated actuators on a pty, faults, LCM truth,
# OSMesa pictures. C++17 host code; every byte on the link goes through jaco::rs485_proto.
find_package(PkgConfig REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(GLU REQUIRED IMPORTED_TARGET glu)
pkg_check_modules(PNG REQUIRED IMPORTED_TARGET libpng)
pkg_check_modules(LCM REQUIRED IMPORTED_TARGET lcm)

set(JACO_HOSTSIM_MODEL_DIR ${CMAKE_CURRENT_SOURCE_DIR}/models)
# The shipped model next to the binaries: build/share/jaco-hostsim/jaco2.urdf.
configure_file(${JACO_HOSTSIM_MODEL_DIR}/jaco2.urdf
  ${CMAKE_BINARY_DIR}/share/jaco-hostsim/jaco2.urdf COPYONLY)

add_library(hostsim_lib STATIC
  src/arm.cpp
  src/actuator.cpp
  src/dispatch.cpp
  src/faults.cpp
  src/record.cpp
  src/sim.cpp
  src/render.cpp)
add_library(jaco::hostsim_lib ALIAS hostsim_lib)
# The simulation link's shared-memory rings, the same code as jaco-fw's port.
include(${CMAKE_SOURCE_DIR}/firmware/port/posix/simring.cmake)
# The output and input paths' checks before the link opens, the same code as jaco-fw's.
include(${CMAKE_SOURCE_DIR}/firmware/port/posix/path.cmake)
target_include_directories(hostsim_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# -lOSMesa must come before -lGL (docs/ode-osmesa.md): OSMesa is listed first, GLU pulls GL.
target_link_libraries(hostsim_lib
  PUBLIC Eigen3::Eigen jaco::arm
  PRIVATE jaco::rs485_proto jaco::simring jaco::lcmtypes PkgConfig::ODE PkgConfig::URDFDOM
          PkgConfig::OSMESA PkgConfig::GLU PkgConfig::PNG PkgConfig::LCM util)
target_compile_definitions(hostsim_lib PUBLIC
  JACO_HOSTSIM_SOURCE_MODEL="${JACO_HOSTSIM_MODEL_DIR}/jaco2.urdf")
jaco_warnings(hostsim_lib)

add_executable(jaco-hostsim src/main.cpp)
target_link_libraries(jaco-hostsim PRIVATE jaco::hostsim_lib jaco::port_path jaco::rs485_proto jaco::arm)
jaco_warnings(jaco-hostsim)
