# The paper's collision criterion: collision-line length and its gradient, over the environment's
# flat model (shareable between processes) and FCL trees of the members.
add_library(mkp_collision
  src/triangle_intersection.cpp
  src/floor_hull.cpp
  src/environment_model.cpp
  src/model_hash.cpp
  src/collision_geometry.cpp
  src/collision_line.cpp
  src/prism_stack.cpp
)
add_library(mkp::collision ALIAS mkp_collision)
target_include_directories(mkp_collision PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                         PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(mkp_collision
  PUBLIC mkp::mesh Eigen3::Eigen
  PRIVATE fcl ccd Threads::Threads mkp::options)
