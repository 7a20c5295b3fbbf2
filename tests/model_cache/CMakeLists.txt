mkp_gtest(model_cache_tests
  SOURCES model_cache_test.cpp mesh_cache_test.cpp
  LIBS mkp::model_cache mkp::mesh_cache mkp::collision mkp::mesh mkp_test_support)
