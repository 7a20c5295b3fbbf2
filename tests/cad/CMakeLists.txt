# STEP fixtures written by OCCT itself, and the tests of mkp::cad.
add_library(mkp_step_fixtures STATIC step_fixtures.cpp)
target_include_directories(mkp_step_fixtures PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mkp_step_fixtures PRIVATE mkp::occt mkp::options)

add_executable(write_step_fixture write_step_fixture.cpp)
target_link_libraries(write_step_fixture PRIVATE mkp_step_fixtures mkp::options)
mkp_executable(write_step_fixture)

mkp_gtest(cad_test
  SOURCES step_file_test.cpp
  LIBS mkp::cad mkp_step_fixtures mkp_test_support)
