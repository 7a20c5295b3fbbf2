add_library(mkp_server_core STATIC server.cpp agent_set.cpp solve_factory.cpp task_solve_check.cpp
  resume.cpp)
target_include_directories(mkp_server_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mkp_server_core
  PUBLIC mkp::blackboard mkp::master mkp::scene mkp::task nlohmann_json::nlohmann_json
  PRIVATE fmt::fmt mkp::options)

add_executable(blackboard_server main.cpp)
target_link_libraries(blackboard_server PRIVATE mkp_server_core CLI11::CLI11 fmt::fmt mkp::options)
mkp_executable(blackboard_server)

# bbctl's command-line parser on its own (the fuzz target drives it too).
add_library(mkp_bbctl_cli STATIC bbctl_cli.cpp)
target_include_directories(mkp_bbctl_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mkp_bbctl_cli PUBLIC mkp::blackboard PRIVATE mkp::control CLI11::CLI11 fmt::fmt
  mkp::options)

add_executable(bbctl bbctl.cpp)
target_link_libraries(bbctl PRIVATE mkp_bbctl_cli mkp::control fmt::fmt nlohmann_json::nlohmann_json
  mkp::options)
mkp_executable(bbctl)
