# What a scene is (obstacles, target, manikin and agent parameters, classification): the agents'
# side, which reads the scene from the blackboard.
add_library(mkp_scene
  src/scene.cpp
  src/part_target.cpp
)
add_library(mkp::scene ALIAS mkp_scene)
target_include_directories(mkp_scene PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(mkp_scene
  PUBLIC mkp::mesh mkp::json_reader
  PRIVATE nlohmann_json::nlohmann_json fmt::fmt mkp::options)

# Scene files: JSON -> obstacles in world coordinates, with the mesh and STEP readers.
add_library(mkp_scene_file src/scene_file.cpp)
add_library(mkp::scene_file ALIAS mkp_scene_file)
target_link_libraries(mkp_scene_file
  PUBLIC mkp::scene
  PRIVATE mkp::cad mkp::mesh_file mkp::mesh_cache nlohmann_json::nlohmann_json fmt::fmt
          mkp::options)
