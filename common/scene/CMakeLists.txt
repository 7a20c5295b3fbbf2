# Scene files: JSON -> obstacles in world coordinates, target, manikin and agent parameters.
add_library(mkp_scene
  src/scene.cpp
  src/part_target.cpp
)
add_library(mkp::scene ALIAS mkp_scene)
target_include_directories(mkp_scene PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(mkp_scene
  PUBLIC mkp::mesh mkp::json_reader
  PRIVATE mkp::cad mkp::mesh_cache nlohmann_json::nlohmann_json fmt::fmt mkp::options)
