# Arm model: one source, three scalar builds (see include/jaco/model.h), and the generic
# names that choose one at run time (jaco::model, at the end).
#   jaco::model_double  JCM_SCALAR=1  (Linux real-time PC)
#   jaco::model_float   JCM_SCALAR=2  (MCUs with a single-precision FPU)
#   jaco::model_fixed   JCM_SCALAR=3  (integer only; tests/model checks the disassembly)
set(JACO_MODEL_SOURCES
  src/model_math.c
  src/model_params.c
  src/model_kin.c
  src/model_dyn.c
  src/model_api.c)

include(CheckCCompilerFlag)
check_c_compiler_flag(-mgeneral-regs-only JACO_MODEL_GENERAL_REGS_ONLY)

foreach(kind double float fixed)
  if(kind STREQUAL "double")
    set(_id 1)
  elseif(kind STREQUAL "float")
    set(_id 2)
  else()
    set(_id 3)
  endif()
  add_library(jaco_model_${kind} STATIC ${JACO_MODEL_SOURCES})
  add_library(jaco::model_${kind} ALIAS jaco_model_${kind})
  target_include_directories(jaco_model_${kind} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(jaco_model_${kind} PUBLIC jaco::arm PRIVATE jaco::core_math)
  target_compile_definitions(jaco_model_${kind} PRIVATE JCM_SCALAR=${_id})
  # Freestanding core: no libm, no OS. -ffp-contract=off is global (bit-exact float).
  target_compile_options(jaco_model_${kind} PRIVATE -ffreestanding
    $<$<NOT:$<CONFIG:Debug>>:-O3>)
  if(kind STREQUAL "fixed" AND JACO_MODEL_GENERAL_REGS_ONLY)
    # Integer only: the compiler may not use any FPU/SIMD register (a float operation left
    # in the source fails to compile); tests/model also checks the disassembly.
    target_compile_options(jaco_model_${kind} PRIVATE -mgeneral-regs-only)
  endif()
  set_target_properties(jaco_model_${kind} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  jaco_strict_warnings(jaco_model_${kind})
endforeach()

# jaco::model: the generic jc_model_* names (src/model_generic.c), the build chosen at run
# time. What the control laws and the runtime link; it brings all three builds along.
add_library(jaco_model STATIC src/model_generic.c)
add_library(jaco::model ALIAS jaco_model)
target_include_directories(jaco_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(jaco_model PUBLIC jaco::model_double jaco::model_float jaco::model_fixed
  PRIVATE jaco::core_math)
target_compile_options(jaco_model PRIVATE -ffreestanding $<$<NOT:$<CONFIG:Debug>>:-O3>)
set_target_properties(jaco_model PROPERTIES POSITION_INDEPENDENT_CODE ON)
jaco_strict_warnings(jaco_model)
