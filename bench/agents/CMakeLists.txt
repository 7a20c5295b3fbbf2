# The navigator's cost: time to its first proposal (the plan from the start pose) on the shipped
# scenes and on halls of growing size.
add_executable(bench_navigator bench_navigator.cpp)
target_link_libraries(bench_navigator PRIVATE mkp::navigator_core mkp::master mkp::scene_file mkp::mesh
                                              fmt::fmt mkp::options)
target_compile_definitions(bench_navigator PRIVATE MKP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
mkp_executable(bench_navigator)
if(MKP_BUILD_TESTS)
  add_test(NAME bench_navigator_smoke COMMAND bench_navigator --smoke)
  set_tests_properties(bench_navigator_smoke PROPERTIES TIMEOUT 180)
endif()
