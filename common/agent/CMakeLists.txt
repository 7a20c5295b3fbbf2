# The agent contract (mkp/agent/agent.hpp): factory-built, const compute over the snapshot and an
# explicit memory, output = Δ contribution + proposals. No shared memory, no processes.
add_library(mkp_agent src/agent.cpp)
add_library(mkp::agent ALIAS mkp_agent)
target_include_directories(mkp_agent PUBLIC include)
target_link_libraries(mkp_agent PUBLIC mkp::state mkp::scene PRIVATE fmt::fmt mkp::options)
