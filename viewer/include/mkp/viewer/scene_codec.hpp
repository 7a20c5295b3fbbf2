#pragma once
// The static scene as one compact binary WebSocket message, sent once per connection (and again
// when the session's server is replaced). Little-endian throughout:
//
//   offset  size  field
//   0       4     magic "MKPS"
//   4       4     u32 format version (kSceneFormatVersion)
//   8       4     u32 J: length of the JSON header in bytes
//   12      4     u32 number of mesh blocks that follow
//   16      J'    JSON header (UTF-8), padded with spaces to J' = J rounded up to 4
//   16+J'   ...   mesh blocks, in the order of the header's "obstacles" then "members":
//                   f32 positions[3 * vertices]   (x, y, z, metres)
//                   u32 indices[3 * triangles]    (counter-clockwise seen from outside)
//
// Every block starts 4-byte aligned, so the page reads it as Float32Array / Uint32Array views
// without copying. Obstacles are in the world frame W (z up); each manikin member is in its own
// member frame M: the state frames carry X_WM per member. The JSON header holds the scene's
// parameters (name, stature, start pose, head limits, cone range and facets, bounds) and, per
// mesh, name, kind and counts.

#include <cstdint>
#include <string>
#include <string_view>

#include "mkp/blackboard/blackboard.hpp"
#include "mkp/collision/collision_geometry.hpp"
#include "mkp/manikin/manikin.hpp"

namespace mkp::viewer {

inline constexpr std::uint32_t kSceneFormatVersion = 1;
inline constexpr char kSceneMagic[4] = {'M', 'K', 'P', 'S'};

/// Encodes the scene of a session and the manikin's members. The obstacles' triangles are the
/// session's model's (`meshes`; null: every obstacle is sent without its geometry).
/// `generation` numbers the servers the viewer has attached to (the page rebuilds its scene when
/// it changes).
[[nodiscard]] std::string encodeScene(const bb::SceneView& scene,
                                      const collision::CollisionEnvironment* meshes,
                                      const manikin::Manikin& manikin, const std::string& session,
                                      std::uint64_t generation);

/// The decoded header and byte offsets of each block (for tests and tools).
struct DecodedMesh {
  std::string name, kind;
  std::uint32_t vertices = 0, triangles = 0;
  std::size_t positions_offset = 0, indices_offset = 0;
};
struct DecodedScene {
  std::string json;  // the header, unparsed
  std::vector<DecodedMesh> meshes;
};
/// Checks magic, version, sizes and alignment; throws std::invalid_argument naming the problem.
[[nodiscard]] DecodedScene decodeScene(std::string_view bytes);

}  // namespace mkp::viewer
