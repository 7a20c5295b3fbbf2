add_library(mkp_blackboard
  src/blackboard.cpp
  src/segment.cpp
  src/sync.cpp)
add_library(mkp::blackboard ALIAS mkp_blackboard)
target_include_directories(mkp_blackboard PUBLIC include)
target_link_libraries(mkp_blackboard
  PUBLIC mkp::state Boost::headers Threads::Threads
  PRIVATE fmt::fmt mkp::options)
# Boost.Interprocess needs librt for shm_open on older glibc; harmless otherwise.
target_link_libraries(mkp_blackboard PUBLIC rt)
