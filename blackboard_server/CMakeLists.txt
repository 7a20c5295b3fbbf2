# The server by concern (each file's header says why it is separate): server.cpp wires the tick
# loop; slots (shared records), attach, supervision, collector, run_output; command_executor is
# pure (no shared memory) and has its own library so its tests need no segment.
add_library(mkp_command_executor STATIC command_executor.cpp)
target_include_directories(mkp_command_executor PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mkp_command_executor
  PUBLIC mkp::blackboard mkp::master
  PRIVATE mkp::control fmt::fmt mkp::options)

add_library(mkp_server_core STATIC server.cpp slots.cpp attach.cpp supervision.cpp collector.cpp
  run_output.cpp agent_set.cpp solve_factory.cpp task_solve_check.cpp resume.cpp session_model.cpp)
target_include_directories(mkp_server_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mkp_server_core
  PUBLIC mkp::blackboard mkp::board_scene mkp::master mkp::scene mkp::task mkp::json_reader nlohmann_json::nlohmann_json
  PRIVATE mkp_command_executor mkp::state_json mkp::model_cache mkp::gltf_export mkp::reach fmt::fmt
          mkp::options)

add_executable(blackboard_server main.cpp)
target_link_libraries(blackboard_server PRIVATE mkp_server_core mkp::scene_file mkp::model_cache mkp::gltf_export
  mkp::process_main CLI11::CLI11 fmt::fmt mkp::options)
mkp_executable(blackboard_server)

# bbctl's command-line parser on its own (the fuzz target drives it too).
add_library(mkp_bbctl_cli STATIC bbctl_cli.cpp)
target_include_directories(mkp_bbctl_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mkp_bbctl_cli PUBLIC mkp::blackboard PRIVATE mkp::control CLI11::CLI11 fmt::fmt
  mkp::options)

add_executable(bbctl bbctl.cpp)
target_link_libraries(bbctl PRIVATE mkp_bbctl_cli mkp::control mkp::state_json fmt::fmt
  nlohmann_json::nlohmann_json mkp::process_main mkp::options)
mkp_executable(bbctl)
