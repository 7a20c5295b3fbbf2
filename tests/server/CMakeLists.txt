# The server's command executor, a pure function: no segment, no processes.
mkp_gtest(server_tests SOURCES command_executor_test.cpp LIBS mkp_command_executor fmt::fmt)
