# The scene <-> the state segment's static scene: the one place that knows both the scene library
# and the blackboard's layout, so that neither knows the other.
add_library(mkp_board_scene src/board_scene.cpp)
add_library(mkp::board_scene ALIAS mkp_board_scene)
target_include_directories(mkp_board_scene PUBLIC include)
target_link_libraries(mkp_board_scene
  PUBLIC mkp::blackboard mkp::scene mkp::mesh mkp::collision
  PRIVATE mkp::task fmt::fmt mkp::options)
