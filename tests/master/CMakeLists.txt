# The master's tick (validation, normalization, step, proposals), without shared memory.
mkp_gtest(master_tests SOURCES master_test.cpp LIBS mkp::master)
