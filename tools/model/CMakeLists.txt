# jaco-model: the arm model as a JSON-lines filter (scriptable; see --help).
find_package(nlohmann_json 3 QUIET)
if(NOT nlohmann_json_FOUND)
  message(WARNING "nlohmann-json3-dev not found (scripts/deps.sh installs it): jaco-model not built")
  return()
endif()
add_executable(jaco-model jaco_model.cpp)
target_link_libraries(jaco-model PRIVATE jaco::model_double jaco::model_float jaco::model_fixed
  nlohmann_json::nlohmann_json)
jaco_warnings(jaco-model)
