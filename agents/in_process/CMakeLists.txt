# In-process replica of the server's tick (mkp::master::tick over the agents' outputs) driving the
# registered agents and the task predicate without processes: for tests and benchmarks. Its agent
# table is generated from the mkp_agent() registrations (agents/CMakeLists.txt).
get_property(cores GLOBAL PROPERTY MKP_DEFAULT_AGENT_CORES)
add_library(mkp_agents_in_process STATIC in_process_run.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/agent_table.cpp)
add_library(mkp::agents_in_process ALIAS mkp_agents_in_process)
target_include_directories(mkp_agents_in_process PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mkp_agents_in_process
  PUBLIC ${cores} mkp::agent mkp::master mkp::task
  PRIVATE fmt::fmt mkp::options)
