# The SVG top view (common/report): the trajectory's body read back, the final manikin drawn with
# its arms and bend, the reach point marked.
mkp_gtest(topview_test
  SOURCES topview_test.cpp
  LIBS mkp::report mkp::scene_file mkp::manikin mkp_test_support)
