add_executable(probe_agent probe_agent.cpp)
target_link_libraries(probe_agent PRIVATE mkp::agent_runtime mkp::collision fmt::fmt mkp::options)
mkp_executable(probe_agent)

mkp_gtest(runtime_tests
  SOURCES runtime_test.cpp bad_input_test.cpp scripts_test.cpp faults_test.cpp model_segment_test.cpp
          early_start_test.cpp
          session.cpp
  LIBS mkp::blackboard mkp::board_scene mkp::report mkp_test_support nlohmann_json::nlohmann_json)
get_property(agent_targets GLOBAL PROPERTY MKP_AGENT_TARGETS)
add_dependencies(runtime_tests probe_agent blackboard_server bbctl ${agent_targets})
