# OBJ and glTF 2.0 files written at run time (the mesh and scene tests).
add_library(mkp_mesh_fixtures STATIC mesh_fixtures.cpp)
target_include_directories(mkp_mesh_fixtures PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mkp_mesh_fixtures PRIVATE nlohmann_json::nlohmann_json mkp::options)

mkp_gtest(mesh_test
  SOURCES tri_mesh_test.cpp mesh_file_test.cpp shells_test.cpp
  LIBS mkp::mesh_file mkp_test_support mkp_mesh_fixtures)
