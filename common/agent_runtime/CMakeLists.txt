add_library(mkp_agent_runtime src/agent_shell.cpp src/pause_watchdog.cpp)
add_library(mkp::agent_runtime ALIAS mkp_agent_runtime)
target_include_directories(mkp_agent_runtime PUBLIC include)
target_link_libraries(mkp_agent_runtime PUBLIC mkp::agent mkp::blackboard PRIVATE mkp::board_scene mkp::collision CLI11::CLI11 fmt::fmt mkp::options)
