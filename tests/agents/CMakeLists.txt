mkp_gtest(agents_tests
  SOURCES task_model_test.cpp attraction_test.cpp repulsion_test.cpp head_orientation_test.cpp
          visibility_test.cpp in_process_test.cpp navigator_test.cpp comfort_agent_test.cpp
          clearance_test.cpp small_target_test.cpp why_not_test.cpp reach_agent_test.cpp
          reach_spots_test.cpp
  LIBS mkp::agents_in_process mkp::navigator_core mkp::comfort_core mkp::reach_core
       mkp::posture_core mkp::task mkp::scene_file
       mkp::master mkp::scene_file mkp_test_support mkp_step_fixtures)
add_subdirectory(sample_agent)
mkp_gtest(sample_agent_tests SOURCES sample_agent_test.cpp LIBS mkp::route_scout_core)
