# The pictures (eye_view.png, side_view.png): scripts/pictures.sh in headless Chromium on real
# sessions' glTF, through mkp_study and scripts/solve.sh --pictures; and the one-line skip
# without Chromium. 300 s: a two-job study plus two solves, on a loaded machine.
mkp_gtest(render_tests
  TIMEOUT 300
  SOURCES render_test.cpp
  LIBS mkp_test_support nlohmann_json::nlohmann_json)
add_dependencies(render_tests mkp_study blackboard_server mkp_topview attraction repulsion
  head_orientation visibility navigator comfort)
