# Per-tick cost of each agent core and of the whole agent set in-process (the aircraft trap with
# its environment refined to ~100k triangles). A plain program printing a table; --smoke runs a
# few iterations for ctest.
add_executable(bench_system bench_system.cpp)
target_link_libraries(bench_system PRIVATE mkp::agents_in_process mkp::bench_process mkp::task mkp::scene_file fmt::fmt mkp::options)
target_compile_definitions(bench_system PRIVATE MKP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
mkp_executable(bench_system)
# The lockstep rows run the real server and agent processes.
get_property(agent_targets GLOBAL PROPERTY MKP_AGENT_TARGETS)
add_dependencies(bench_system blackboard_server ${agent_targets})
if(MKP_BUILD_TESTS)
  add_test(NAME bench_system_smoke COMMAND bench_system --smoke)
  set_tests_properties(bench_system_smoke PROPERTIES TIMEOUT 120)
endif()
