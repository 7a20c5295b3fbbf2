# Studies: every (target x manikin) job of a mock-up, on a local pool or under MPI.
find_package(MPI REQUIRED COMPONENTS CXX)

add_library(mkp_study_core STATIC src/study_file.cpp src/job.cpp src/journal.cpp src/results.cpp)
add_library(mkp::study ALIAS mkp_study_core)
target_include_directories(mkp_study_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(mkp_study_core
  PUBLIC nlohmann_json::nlohmann_json mkp::json_reader
  PRIVATE mkp::scene_file fmt::fmt mkp::options)

add_executable(mkp_study src/main.cpp src/runner.cpp src/mpi_runner.cpp src/pictures.cpp)
target_link_libraries(mkp_study PRIVATE mkp_study_core MPI::MPI_CXX CLI11::CLI11 fmt::fmt
  Threads::Threads mkp::process_main mkp::options)
target_compile_definitions(mkp_study PRIVATE
  MKP_DEFAULT_AGENT_SET="${MKP_BIN_DIR}/default_set.json"
  MKP_PICTURES_SCRIPT="${PROJECT_SOURCE_DIR}/scripts/pictures.sh")
mkp_executable(mkp_study)
# A study runs these; building mkp_study builds them.
get_property(agent_targets GLOBAL PROPERTY MKP_AGENT_TARGETS)
add_dependencies(mkp_study blackboard_server mkp_topview ${agent_targets})
