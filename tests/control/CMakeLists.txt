# The live reach command's text and its check (common/control/reach_command.hpp).
mkp_gtest(control_reach_test
  SOURCES reach_command_test.cpp
  LIBS mkp::control mkp::master mkp::scene_file)
