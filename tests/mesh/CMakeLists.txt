mkp_gtest(mesh_test
  SOURCES tri_mesh_test.cpp mesh_file_test.cpp shells_test.cpp
  LIBS mkp::mesh mkp_test_support)
