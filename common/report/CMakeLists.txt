# Run reports: an SVG top view of a run (obstacle footprints, target, path, final manikin, cone).
add_library(mkp_report src/topview.cpp src/jsonl.cpp)
add_library(mkp::report ALIAS mkp_report)
target_include_directories(mkp_report PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(mkp_report
  PUBLIC mkp::scene mkp::manikin mkp::mesh Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json fmt::fmt mkp::options)

add_executable(mkp_topview src/mkp_topview.cpp)
target_link_libraries(mkp_topview PRIVATE mkp_report mkp::scene_file mkp::process_main CLI11::CLI11 fmt::fmt
  mkp::options)
mkp_executable(mkp_topview)
