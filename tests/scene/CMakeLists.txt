mkp_gtest(scene_test
  SOURCES scene_test.cpp
  LIBS mkp::scene_file)
target_compile_definitions(scene_test PRIVATE
  MKP_SCENE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")

# Every shipped scene in scenes/ must load (path from MKP_SOURCE_DIR, set by ctest).
mkp_gtest(shipped_scenes_test
  SOURCES shipped_scenes_test.cpp
  LIBS mkp::scene_file)
target_compile_definitions(shipped_scenes_test PRIVATE
  MKP_SOURCE_DIR_FALLBACK="${PROJECT_SOURCE_DIR}")

# STEP obstacles (files written by OCCT in tests/cad/step_fixtures.cpp).
mkp_gtest(scene_step_test
  SOURCES scene_step_test.cpp
  LIBS mkp::scene_file mkp_step_fixtures)

# Solids, surfaces and hollows at scene load (meshes written by the tests).
mkp_gtest(scene_shells_test
  SOURCES scene_shells_test.cpp
  LIBS mkp::scene_file mkp_test_support)

# Targets on parts (target.part): the point, the radius, the notes and the errors.
mkp_gtest(scene_target_part_test
  SOURCES scene_target_part_test.cpp
  LIBS mkp::scene_file mkp_test_support)

# Mesh files with several bodies (OBJ and glTF written by tests/mesh/mesh_fixtures.cpp).
mkp_gtest(scene_mesh_parts_test
  SOURCES scene_mesh_parts_test.cpp
  LIBS mkp::scene_file mkp_mesh_fixtures)

# Reach tasks ("reach"): defaults, the approach, a reach alone or beside a target, on a part, the
# writer, and one line naming the file and the field for each bad value.
mkp_gtest(scene_reach_test
  SOURCES scene_reach_test.cpp
  LIBS mkp::scene_file mkp_test_support nlohmann_json::nlohmann_json)
