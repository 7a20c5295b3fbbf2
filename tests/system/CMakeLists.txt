# End-to-end: scripts/solve.sh with the real server and agent processes on the shipped scenes.
mkp_gtest(system_tests
  SOURCES solve_e2e_test.cpp gltf_e2e_test.cpp
  LIBS mkp_test_support mkp::mesh mkp::scene_file nlohmann_json::nlohmann_json assimp::assimp)
# The e2e runs need the binaries they start.
get_property(agent_targets GLOBAL PROPERTY MKP_AGENT_TARGETS)
add_dependencies(system_tests blackboard_server bbctl mkp_topview ${agent_targets})

# The server and the in-process replica share one master tick: byte-identical trajectories.
mkp_gtest(replica_identity_tests
  SOURCES replica_identity_test.cpp
  LIBS mkp::agents_in_process mkp::scene_file mkp_test_support)
add_dependencies(replica_identity_tests blackboard_server ${agent_targets})

# STEP mock-ups end to end (fixtures written by OCCT, tests/cad/step_fixtures.cpp).
mkp_gtest(step_system_tests
  SOURCES step_e2e_test.cpp
  LIBS mkp_test_support mkp_step_fixtures nlohmann_json::nlohmann_json)
add_dependencies(step_system_tests blackboard_server mkp_topview ${agent_targets})
