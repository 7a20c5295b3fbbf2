# glTF 2.0 export of a run's scene and final posture (assimp's exporters stay private).
add_library(mkp_gltf_export src/gltf_export.cpp)
add_library(mkp::gltf_export ALIAS mkp_gltf_export)
target_include_directories(mkp_gltf_export PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(mkp_gltf_export
  PUBLIC mkp::scene mkp::manikin mkp::mesh Eigen3::Eigen
  PRIVATE mkp::task assimp::assimp fmt::fmt mkp::options)
