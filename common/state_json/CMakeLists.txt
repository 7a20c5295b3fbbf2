# The one JSON form of the dynamic state and the registry (server report, bbctl, viewer frames).
add_library(mkp_state_json src/state_json.cpp)
add_library(mkp::state_json ALIAS mkp_state_json)
target_include_directories(mkp_state_json PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(mkp_state_json
  PUBLIC mkp::blackboard nlohmann_json::nlohmann_json
  PRIVATE mkp::options)
