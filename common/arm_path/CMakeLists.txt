# An arm's path in joint space between two clear arms (OMPL's RRT-Connect, seeded per query and
# bounded by a count of validity checks, so that every agent that asks finds the same path).
find_package(ompl REQUIRED)
# OMPL_LIBRARIES lists libompl first, then Boost libraries whose -dev packages Debian's
# libompl-dev does not pull in; libompl.so carries its own runtime dependencies.
list(GET OMPL_LIBRARIES 0 MKP_ARM_PATH_OMPL_LIBRARY)
add_library(mkp_arm_path
  src/arm_path.cpp
)
add_library(mkp::arm_path ALIAS mkp_arm_path)
target_include_directories(mkp_arm_path PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_include_directories(mkp_arm_path SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
target_link_libraries(mkp_arm_path
  PUBLIC mkp::manikin
  PRIVATE ${MKP_ARM_PATH_OMPL_LIBRARY} mkp::options)
