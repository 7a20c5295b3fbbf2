# Mesh files as loaded (bodies welded, shells classified) cached on disk, keyed by the file's
# content: the second load of a big mock-up skips the importer and the classification.
add_library(mkp_mesh_cache src/mesh_cache.cpp)
add_library(mkp::mesh_cache ALIAS mkp_mesh_cache)
target_include_directories(mkp_mesh_cache PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(mkp_mesh_cache PUBLIC mkp::mesh_file PRIVATE mkp::model_cache fmt::fmt mkp::options)
