# End-to-end: scripts/solve.sh with the real server and agent processes on the shipped scenes.
mkp_gtest(system_tests
  SOURCES solve_e2e_test.cpp
  LIBS mkp_test_support nlohmann_json::nlohmann_json)
# The e2e runs need the binaries they start.
get_property(agent_targets GLOBAL PROPERTY MKP_AGENT_TARGETS)
add_dependencies(system_tests blackboard_server bbctl mkp_topview ${agent_targets})
