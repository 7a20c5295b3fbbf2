# The one strict JSON reader of the file formats (scene, agent set, operator config, study).
add_library(mkp_json_reader src/json_reader.cpp)
add_library(mkp::json_reader ALIAS mkp_json_reader)
target_include_directories(mkp_json_reader PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(mkp_json_reader
  PUBLIC nlohmann_json::nlohmann_json
  PRIVATE fmt::fmt mkp::options)
