# Triangle meshes: primitives, operations and shell classification, in memory.
add_library(mkp_mesh
  src/primitives.cpp
  src/operations.cpp
  src/shells.cpp
)
add_library(mkp::mesh ALIAS mkp_mesh)
target_include_directories(mkp_mesh PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(mkp_mesh
  PUBLIC Eigen3::Eigen
  PRIVATE fmt::fmt mkp::options)

# Mesh files (assimp stays private): apart, so that processes that never read a file do not load
# assimp and its dependencies at start.
add_library(mkp_mesh_file src/mesh_file.cpp)
add_library(mkp::mesh_file ALIAS mkp_mesh_file)
target_link_libraries(mkp_mesh_file
  PUBLIC mkp::mesh
  PRIVATE assimp::assimp fmt::fmt mkp::options)
