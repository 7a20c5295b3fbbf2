mkp_gtest(collision_tests
  SOURCES triangle_intersection_test.cpp collision_geometry_test.cpp collision_line_test.cpp
          prism_stack_test.cpp collision_shells_test.cpp environment_model_test.cpp
  LIBS mkp::collision mkp::mesh mkp_test_support fcl ccd)
