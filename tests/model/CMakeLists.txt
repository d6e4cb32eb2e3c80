# Model tests: each scalar build against the Eigen reference and physics identities,
# the integer-only proof of the fixed build, and the jaco-model CLI.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

if(TARGET jaco_model_double)
  jaco_add_test(NAME model_double SOURCES test_model_double.cpp
    LIBS jaco::model_double Eigen3::Eigen LABELS model TIMEOUT 120)
endif()
if(TARGET jaco_model_float AND TARGET jaco_model_double)
  jaco_add_test(NAME model_float SOURCES test_model_float.cpp
    LIBS jaco::model_float jaco::model_double Eigen3::Eigen LABELS model TIMEOUT 120)
endif()
if(TARGET jaco_model_fixed AND TARGET jaco_model_double AND TARGET jaco_model_float)
  jaco_add_test(NAME model_fixed SOURCES test_model_fixed.cpp
    LIBS jaco::model_fixed jaco::model_double Eigen3::Eigen LABELS model TIMEOUT 120)
  # The fixed library holds no float instruction and references no float/libm symbol.
  jaco_add_test(NAME model_fixed_integer_only SOURCES test_model_disasm.cpp LABELS model TIMEOUT 60)
  target_compile_definitions(test_model_fixed_integer_only PRIVATE
    JCM_OBJDUMP="${CMAKE_OBJDUMP}" JCM_NM="${CMAKE_NM}" JCM_ARCH="x86"
    JCM_LIB="$<TARGET_FILE:jaco_model_fixed>" JCM_LIB_FLOAT="$<TARGET_FILE:jaco_model_float>")
endif()
# The generic jc_model_* names from C, each scalar chosen at run time.
if(TARGET jaco_model)
  jaco_add_test(NAME model_generic SOURCES test_model_generic.c
    LIBS jaco::model m LABELS model NO_GTEST TIMEOUT 30)
endif()

# The Eigen reference is the expensive part; optimise it even in the Debug/ASan tree so
# 10,000 states per check stay within a few seconds.
foreach(t model_double model_float model_fixed)
  if(TARGET test_${t})
    target_compile_options(test_${t} PRIVATE -O2)
  endif()
endforeach()

if(TARGET jaco-model)
  find_package(nlohmann_json 3 REQUIRED)
  jaco_add_test(NAME model_cli SOURCES test_model_cli.cpp LIBS nlohmann_json::nlohmann_json
    LABELS model tools TIMEOUT 60)
  target_compile_definitions(test_model_cli PRIVATE JCM_CLI="$<TARGET_FILE:jaco-model>")
endif()
