# Core math (jaco/core_math.h): sqrt, Cholesky, finiteness, angles, pi; double only,
# freestanding, no libm. Used by the model's double build and every other core module.
add_library(jaco_core_math STATIC
  src/math_scalar.c
  src/math_chol.c)
add_library(jaco::core_math ALIAS jaco_core_math)
target_include_directories(jaco_core_math PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_compile_options(jaco_core_math PRIVATE -ffreestanding $<$<NOT:$<CONFIG:Debug>>:-O3>)
set_target_properties(jaco_core_math PROPERTIES POSITION_INDEPENDENT_CODE ON)
jaco_strict_warnings(jaco_core_math)
