# The glTF export read back with assimp (node names, triangle counts, member vertices, errors)
# and with three.js's GLTFLoader under node (skipped without viewer/node_modules).
mkp_gtest(gltf_export_test
  SOURCES gltf_export_test.cpp
  LIBS mkp::gltf_export mkp::task mkp::scene_file mkp::manikin mkp::mesh mkp_test_support
    assimp::assimp nlohmann_json::nlohmann_json)
