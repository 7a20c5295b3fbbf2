mkp_gtest(process_main_test
  SOURCES process_main_test.cpp
  LIBS mkp::process_main)
