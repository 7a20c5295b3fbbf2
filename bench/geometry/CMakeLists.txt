# Collision-line benchmark: length + gradient against 1k..1M triangle environments, our flat model
# and FCL's OBBRSS tree side by side.
add_executable(bench_geometry bench_geometry.cpp)
target_link_libraries(bench_geometry PRIVATE mkp::collision mkp::mesh benchmark::benchmark fcl ccd
                                             mkp::options)
mkp_executable(bench_geometry)
if(MKP_BUILD_TESTS)
  add_test(NAME bench_geometry_smoke COMMAND bench_geometry --smoke)
  set_tests_properties(bench_geometry_smoke PROPERTIES TIMEOUT 120)
endif()
