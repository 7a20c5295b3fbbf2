# Task-quality benchmark: the agents (in-process, the server's tick rules) against OMPL planners
# (RRT-Connect, RRT*) in the same configuration space (x, y, θ, α_b, θ_b) with the same FCL
# checks and a goal region defined by the same solve predicate, on every shipped scene and on a
# seeded generator of random rooms in families (random_rooms.hpp).
find_package(ompl REQUIRED)
# OMPL_LIBRARIES lists libompl first, then the Boost libraries it was built with (serialization,
# filesystem...), whose -dev packages Debian's libompl-dev does not pull in. We use none of them
# directly; libompl.so carries its own runtime dependencies.
list(GET OMPL_LIBRARIES 0 MKP_OMPL_LIBRARY)


# The OMPL baseline; OMPL stays out of its header.
add_library(mkp_ompl_baseline STATIC ompl_baseline.cpp)
add_library(mkp::ompl_baseline ALIAS mkp_ompl_baseline)
target_include_directories(mkp_ompl_baseline PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(mkp_ompl_baseline SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
target_link_libraries(mkp_ompl_baseline PUBLIC mkp::task PRIVATE mkp::reach ${MKP_OMPL_LIBRARY} mkp::options)

# Seeded random rooms in families (scene::Scene in memory, or written as a scene file); the
# solvability check uses the baseline's goal predicate.
add_library(mkp_random_rooms STATIC random_rooms.cpp)
add_library(mkp::random_rooms ALIAS mkp_random_rooms)
target_include_directories(mkp_random_rooms PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mkp_random_rooms PUBLIC mkp::task mkp::master mkp::scene_file mkp::mesh_file mkp::mesh
                                       PRIVATE mkp::ompl_baseline nlohmann_json::nlohmann_json fmt::fmt mkp::options)

add_executable(bench_tasks bench_tasks.cpp)
target_link_libraries(bench_tasks PRIVATE mkp::ompl_baseline mkp::random_rooms mkp::agents_in_process mkp::task
                                          mkp::scene_file nlohmann_json::nlohmann_json fmt::fmt CLI11::CLI11 mkp::options)
target_compile_definitions(bench_tasks PRIVATE MKP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
mkp_executable(bench_tasks)
if(MKP_BUILD_TESTS)
  # Every shipped scene once: under ASan on a loaded 2-core machine it took 174 s (the tight
  # hole's last-resort plan among them); the timeout is for a hang, not a speed target.
  add_test(NAME bench_tasks_smoke COMMAND bench_tasks --smoke)
  set_tests_properties(bench_tasks_smoke PROPERTIES TIMEOUT 600)
  # One room of each reach family (issue 25): the enlarged planning space, the body's RULA and the
  # reach targets' lines.
  add_test(NAME bench_tasks_reach_smoke COMMAND bench_tasks --smoke --no-shipped --family reach)
  set_tests_properties(bench_tasks_reach_smoke PROPERTIES TIMEOUT 300
                       PASS_REGULAR_EXPRESSION "overall \\(reach\\) +agents +[0-9]/5.*success overall \\(reach\\) >= 95 %")
  # A user's scene instead of the shipped ones (here a shipped one, given by path).
  add_test(NAME bench_tasks_user_scene_smoke
           COMMAND bench_tasks --smoke --scene ${PROJECT_SOURCE_DIR}/scenes/open_room.json)
  set_tests_properties(bench_tasks_user_scene_smoke PROPERTIES TIMEOUT 300
                       PASS_REGULAR_EXPRESSION "open_room +agents +1/1")
endif()
