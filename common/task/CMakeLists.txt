# The shared geometric model of the task: environment, manikin members, vision cone and the
# evaluation of the solve conditions. Used by every agent core and by the server's solve check.
add_library(mkp_task
  src/task_model.cpp
  src/envelope.cpp
  src/clearance.cpp
  src/viewing_spots.cpp
  src/why_not.cpp
  src/reach_task.cpp
  src/body_comfort.cpp
  src/reach_spots.cpp
  src/reach_ways.cpp
  src/walk_in.cpp
)
add_library(mkp::task ALIAS mkp_task)
target_include_directories(mkp_task PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(mkp_task
  PUBLIC mkp::state mkp::collision mkp::manikin mkp::comfort mkp::scene mkp::mesh Eigen3::Eigen
  PRIVATE mkp::options mkp::reach mkp::arm_path fmt::fmt)
