cmake_minimum_required(VERSION 3.25)
project(manikin_positioner VERSION 0.1.0 LANGUAGES CXX)

# A compiler cache keeps rebuilds short (CI rebuilds from scratch; a developer's clones share hits).
# CCACHE_BASEDIR makes paths relative to the source tree, so two clones of the project share entries.
option(MKP_CCACHE "Compile through ccache when it is installed" ON)
find_program(MKP_CCACHE_PROGRAM ccache)
if(MKP_CCACHE AND MKP_CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${CMAKE_SOURCE_DIR}
      ${MKP_CCACHE_PROGRAM})
endif()

option(MKP_BUILD_TESTS "Build the GoogleTest suite" ON)
option(MKP_BUILD_BENCH "Build the benchmarks" ON)
option(MKP_WERROR "Treat warnings as errors on our code" ON)
set(MKP_SANITIZE "" CACHE STRING "Sanitizers for our targets, e.g. address,undefined")
# libFuzzer targets (fuzz/; preset fuzz: clang, MKP_SANITIZE=fuzzer-no-link,address,undefined).
option(MKP_FUZZ "Build the libFuzzer targets in fuzz/ (needs clang)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(cmake/MkpOptions.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fcl REQUIRED)
find_package(ccd REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(assimp REQUIRED)
find_package(OpenCASCADE REQUIRED)
find_package(Threads REQUIRED)

add_subdirectory(common)
add_subdirectory(blackboard_server)
add_subdirectory(agents)
add_subdirectory(operator_input)
add_subdirectory(viewer)
add_subdirectory(study)

if(MKP_FUZZ)
  add_subdirectory(fuzz)
endif()
if(MKP_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(MKP_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
