mkp_gtest(blackboard_tests
  SOURCES segment_test.cpp snapshot_test.cpp
  LIBS mkp::blackboard mkp::board_scene mkp::control mkp_test_support)
