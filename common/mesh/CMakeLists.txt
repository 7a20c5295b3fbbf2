# Triangle meshes: primitives, operations and file loading (assimp stays private).
add_library(mkp_mesh
  src/primitives.cpp
  src/operations.cpp
  src/mesh_file.cpp
  src/shells.cpp
)
add_library(mkp::mesh ALIAS mkp_mesh)
target_include_directories(mkp_mesh PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(mkp_mesh
  PUBLIC Eigen3::Eigen
  PRIVATE assimp::assimp fmt::fmt mkp::options)
