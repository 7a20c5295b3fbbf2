# Studies: mkp_study end to end (real servers and agent processes), bad study files, the report
# page in headless Chromium, and the MPI coordinator under mpirun.
mkp_gtest(study_tests
  SOURCES study_test.cpp
  LIBS mkp::study mkp_test_support nlohmann_json::nlohmann_json)
add_dependencies(study_tests mkp_study blackboard_server mkp_topview attraction repulsion
  head_orientation visibility)
