mkp_gtest(reach_test SOURCES reach_test.cpp LIBS mkp::reach mkp::manikin)
mkp_gtest(arm_path_test SOURCES arm_path_test.cpp LIBS mkp::arm_path mkp::manikin)
