# Studies: mkp_study end to end (real servers and agent processes), bad study files, the report
# page in headless Chromium, and the MPI coordinator under mpirun.
# 480 s: the MPI test runs a local study and an MPI study of 4 jobs, each allowed 240 s; under
# ASan, beside another test, the pair outlasted the default 120 s (2026-12-21).
mkp_gtest(study_tests
  TIMEOUT 480
  SOURCES study_test.cpp
  LIBS mkp::study mkp::scene_file mkp_test_support nlohmann_json::nlohmann_json assimp::assimp)
add_dependencies(study_tests mkp_study blackboard_server mkp_topview attraction repulsion
  head_orientation visibility)

# The results (summary in words, report page, CSV) from journal entries alone: no session runs.
mkp_gtest(study_results_tests
  SOURCES results_test.cpp
  LIBS mkp::study mkp_test_support nlohmann_json::nlohmann_json)
