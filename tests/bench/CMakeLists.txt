# The task benchmark's pieces: the random-room generator and the OMPL baseline's goal predicate.
# The targets live in bench/tasks, built only with MKP_BUILD_BENCH.
if(MKP_BUILD_BENCH)
  mkp_gtest(bench_tasks_tests
    SOURCES random_rooms_test.cpp ompl_baseline_test.cpp
    LIBS mkp::random_rooms mkp::ompl_baseline mkp::navigator_core mkp::task mkp::scene_file
         mkp_test_support)
  # The fuselage test writes its scene with `bench_tasks --write-scene`.
  add_dependencies(bench_tasks_tests bench_tasks)
endif()
