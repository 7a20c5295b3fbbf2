# STEP loading: deflections against triangles and time, cold against warm (cache). Its mock-up is
# written by the tests' STEP fixtures, so it is built with the tests.
if(TARGET mkp_step_fixtures)
  add_executable(bench_step bench_step.cpp)
  target_link_libraries(bench_step PRIVATE mkp::cad mkp_step_fixtures mkp::options)
  mkp_executable(bench_step)
  add_test(NAME bench_step_smoke COMMAND bench_step --smoke)
  set_tests_properties(bench_step_smoke PROPERTIES TIMEOUT 120)
endif()
