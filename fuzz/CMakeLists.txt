# libFuzzer targets over the project's own parsers (preset fuzz; scripts/fuzz.sh runs them).
# The libraries are built with -fsanitize=fuzzer-no-link,address,undefined (MKP_SANITIZE), the
# targets link libFuzzer's main. Only `mkp_fuzzers` and what it links are built by the preset.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "MKP_FUZZ needs clang (libFuzzer): configure with the fuzz preset")
endif()

add_custom_target(mkp_fuzzers)
function(mkp_fuzzer name)
  add_executable(fuzz_${name} fuzz_${name}.cpp ${ARGN})
  target_include_directories(fuzz_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  add_dependencies(mkp_fuzzers fuzz_${name})
endfunction()

mkp_fuzzer(scene)
target_link_libraries(fuzz_scene PRIVATE mkp::scene_file mkp::options)

mkp_fuzzer(mesh)
target_link_libraries(fuzz_mesh PRIVATE mkp::mesh_file mkp::cad mkp::options)

# The server's reader as the server compiles it (mkp_server_core would drag in the whole server).
mkp_fuzzer(agent_set ${PROJECT_SOURCE_DIR}/blackboard_server/agent_set.cpp)
target_include_directories(fuzz_agent_set PRIVATE ${PROJECT_SOURCE_DIR}/blackboard_server)
target_link_libraries(fuzz_agent_set PRIVATE mkp::json_reader mkp::blackboard nlohmann_json::nlohmann_json fmt::fmt
  mkp::options)

mkp_fuzzer(operator_config)
target_link_libraries(fuzz_operator_config PRIVATE mkp::operator_core mkp::options)

mkp_fuzzer(operator_replay)
target_link_libraries(fuzz_operator_replay PRIVATE mkp::operator_core mkp::options)

mkp_fuzzer(control)
target_link_libraries(fuzz_control PRIVATE mkp_bbctl_cli mkp::viewer_server
  nlohmann_json::nlohmann_json mkp::options)

foreach(t viewer_http viewer_ws)
  mkp_fuzzer(${t})
  target_compile_definitions(fuzz_${t} PRIVATE
    MKP_VIEWER_WEB_DIR="${PROJECT_SOURCE_DIR}/viewer/web"
    MKP_VIEWER_NODE_MODULES="${PROJECT_SOURCE_DIR}/viewer/node_modules")
  target_link_libraries(fuzz_${t} PRIVATE mkp::viewer_server mkp::options)
endforeach()
