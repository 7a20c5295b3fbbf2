# The guard around a program's main: what escapes it is one line on stderr and exit 2.
add_library(mkp_process_main src/process_main.cpp)
add_library(mkp::process_main ALIAS mkp_process_main)
target_include_directories(mkp_process_main PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(mkp_process_main PRIVATE mkp::options)
