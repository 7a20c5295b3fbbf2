# The viewer: its pure parts, the real mkp_viewer against a real session, and the page in
# headless Chromium (playwright-core from viewer/node_modules).
add_library(mkp_viewer_test_support STATIC viewer_support.cpp)
target_include_directories(mkp_viewer_test_support PUBLIC .)
target_link_libraries(mkp_viewer_test_support PUBLIC mkp_test_support nlohmann_json::nlohmann_json Boost::headers
  Threads::Threads PRIVATE mkp::options)

mkp_gtest(viewer_core_tests
  SOURCES viewer_core_test.cpp
  LIBS mkp::viewer_core mkp::viewer_server mkp::master mkp::scene_file mkp_test_support)

mkp_gtest(viewer_server_tests
  SOURCES viewer_server_test.cpp ${PROJECT_SOURCE_DIR}/tests/runtime/session.cpp
  LIBS mkp::viewer_core mkp::blackboard mkp::board_scene mkp::report mkp_viewer_test_support)
target_include_directories(viewer_server_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/runtime)
add_dependencies(viewer_server_tests mkp_viewer probe_agent blackboard_server bbctl)

mkp_gtest(viewer_browser_tests
  SOURCES viewer_browser_test.cpp ${PROJECT_SOURCE_DIR}/tests/runtime/session.cpp
  LIBS mkp::blackboard mkp::report mkp_viewer_test_support)
target_include_directories(viewer_browser_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/runtime)
target_compile_definitions(viewer_browser_tests PRIVATE MKP_VIEWER_ARTIFACTS="${CMAKE_BINARY_DIR}/viewer-artifacts")
add_dependencies(viewer_browser_tests mkp_viewer probe_agent blackboard_server bbctl)
