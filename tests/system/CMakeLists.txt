# End-to-end: scripts/solve.sh with the real server and agent processes on the shipped scenes.
mkp_gtest(system_tests
  SOURCES solve_e2e_test.cpp
  LIBS mkp_test_support nlohmann_json::nlohmann_json)
# The e2e runs need the binaries they start.
add_dependencies(system_tests blackboard_server bbctl attraction repulsion head_orientation visibility mkp_topview)

# STEP mock-ups end to end (fixtures written by OCCT, tests/cad/step_fixtures.cpp).
mkp_gtest(step_system_tests
  SOURCES step_e2e_test.cpp
  LIBS mkp_test_support mkp_step_fixtures nlohmann_json::nlohmann_json)
add_dependencies(step_system_tests blackboard_server attraction repulsion head_orientation visibility mkp_topview)
