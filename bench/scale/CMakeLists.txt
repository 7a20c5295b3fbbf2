# The whole session at the size of a digital mock-up (0.1 to 10 M triangles): server ready cold
# and warm, agents ready, memory of every process, ticks/s in contact, a whole solve. It runs the
# real server and agents; --smoke (0.1 M only) runs for ctest.
add_executable(bench_scale bench_scale.cpp scale_scene.cpp session_probe.cpp)
target_link_libraries(bench_scale PRIVATE mkp::mesh_file mkp::bench_process nlohmann_json::nlohmann_json
                                          fmt::fmt CLI11::CLI11 mkp::options)
mkp_executable(bench_scale)
get_property(agent_targets GLOBAL PROPERTY MKP_AGENT_TARGETS)
add_dependencies(bench_scale blackboard_server ${agent_targets})
if(MKP_BUILD_TESTS)
  add_test(NAME bench_scale_smoke COMMAND bench_scale --smoke)
  set_tests_properties(bench_scale_smoke PROPERTIES TIMEOUT 120)
endif()
