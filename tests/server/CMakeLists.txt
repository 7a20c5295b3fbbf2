# The server's command executor, a pure function: no segment, no processes.
mkp_gtest(server_tests SOURCES command_executor_test.cpp LIBS mkp_command_executor fmt::fmt)
# Resuming from a trajectory: what the master writes, the server reads back.
mkp_gtest(server_resume_test SOURCES resume_test.cpp LIBS mkp_server_core mkp::master)
