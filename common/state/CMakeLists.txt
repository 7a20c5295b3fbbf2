# The blackboard's values (mkp/state/state.hpp): dynamic state, contribution, proposals, the
# degrees of freedom. Header-only, no shared memory: what the task and agent layers build on.
add_library(mkp_state INTERFACE)
add_library(mkp::state ALIAS mkp_state)
target_include_directories(mkp_state INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
