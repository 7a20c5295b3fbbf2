#include "mkp/viewer/scene_codec.hpp"

#include <bit>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <unordered_map>

#include "mkp/blackboard/sync.hpp"

namespace mkp::viewer {

static_assert(std::endian::native == std::endian::little, "the scene format is little-endian");
static_assert(sizeof(float) == 4);

namespace {

using nlohmann::json;

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

void putU32(std::string& out, std::uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); }

struct Block {
  std::vector<float> positions;
  std::vector<std::uint32_t> indices;
};

Block blockOf(const mesh::TriMesh& m) {
  Block b;
  b.positions.reserve(m.vertices.size() * 3);
  for (const auto& v : m.vertices) {
    for (int k = 0; k < 3; ++k) b.positions.push_back(static_cast<float>(v[k]));
  }
  b.indices.reserve(m.triangles.size() * 3);
  for (const auto& t : m.triangles) b.indices.insert(b.indices.end(), t.begin(), t.end());
  return b;
}

std::uint32_t count32(std::size_t n, const char* what) {
  if (n > std::numeric_limits<std::uint32_t>::max()) {
    throw std::invalid_argument(std::string("scene too large for the viewer format: ") + what);
  }
  return static_cast<std::uint32_t>(n);
}

}  // namespace

std::string encodeScene(const bb::SceneView& scene, const collision::CollisionEnvironment* meshes,
                        const manikin::Manikin& manikin, const std::string& session,
                        std::uint64_t generation) {
  const auto& p = scene.params();
  const std::size_t vertex_count = meshes ? meshes->vertexCount() : 0;
  const std::size_t triangle_count = meshes ? meshes->triangleCount() : 0;

  // One block per obstacle, its vertices re-indexed locally (the segment shares one vertex array).
  std::vector<Block> blocks;
  json obstacles = json::array();
  double lo[3] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
                  std::numeric_limits<double>::infinity()};
  double hi[3] = {-lo[0], -lo[1], -lo[2]};
  for (const auto& ob : scene.obstacles()) {
    Block b;
    std::unordered_map<std::uint32_t, std::uint32_t> local;
    const std::uint64_t end =
        std::min<std::uint64_t>(ob.first_triangle + ob.triangle_count, triangle_count);
    for (std::uint64_t t = ob.first_triangle; t < end; ++t) {
      for (std::uint32_t g : meshes->triangle(t)) {
        if (g >= vertex_count)
          throw std::invalid_argument("scene triangle indexes a missing vertex");
        auto [it, fresh] = local.try_emplace(g, static_cast<std::uint32_t>(local.size()));
        if (fresh) {
          const Eigen::Vector3d q = meshes->vertex(g);
          for (int k = 0; k < 3; ++k) {
            b.positions.push_back(static_cast<float>(q[k]));
            lo[k] = std::min(lo[k], q[k]);
            hi[k] = std::max(hi[k], q[k]);
          }
        }
        b.indices.push_back(it->second);
      }
    }
    obstacles.push_back({{"name", std::string(bb::fixedString(ob.name))},
                         {"kind", std::string(bb::fixedString(ob.kind))},
                         {"vertices", count32(b.positions.size() / 3, "vertices")},
                         {"triangles", count32(b.indices.size() / 3, "triangles")}});
    blocks.push_back(std::move(b));
  }
  json members = json::array();
  for (const auto& m : manikin.members()) {
    Block b = blockOf(m.mesh_M);
    members.push_back({{"name", m.name},
                       {"carrier", m.carrier == manikin::Carrier::kHead ? "head" : "trunk"},
                       {"vertices", count32(m.mesh_M.vertices.size(), "vertices")},
                       {"triangles", count32(m.mesh_M.triangles.size(), "triangles")}});
    blocks.push_back(std::move(b));
  }
  if (!(lo[0] <= hi[0])) {  // nothing drawn: no obstacles, or none with its geometry
    for (int k = 0; k < 3; ++k) lo[k] = hi[k] = 0.0;
  }

  const json header = {
      {"format", kSceneFormatVersion},
      {"session", session},
      {"generation", generation},
      {"scene", std::string(bb::fixedString(p.name))},
      {"source", std::string(bb::fixedString(p.source))},
      {"target_part", std::string(bb::fixedString(p.target_part))},
      {"stature", p.stature},
      {"start", {p.start[0], p.start[1], p.start[2], p.start[3]}},
      {"head_limits_deg",
       {{"alpha", {p.head_limits[0] * kRadToDeg, p.head_limits[1] * kRadToDeg}},
        {"beta", {p.head_limits[2] * kRadToDeg, p.head_limits[3] * kRadToDeg}},
        {"theta_b", {p.head_limits[4] * kRadToDeg, p.head_limits[5] * kRadToDeg}}}},
      {"cone",
       {{"min_deg", p.cone_min * kRadToDeg},
        {"max_deg", p.cone_max * kRadToDeg},
        {"facets", p.cone_facets}}},
      {"standing_distance", p.standing_distance},
      {"bounds", {{"min", {lo[0], lo[1], lo[2]}}, {"max", {hi[0], hi[1], hi[2]}}}},
      {"obstacles", obstacles},
      {"members", members}};
  std::string js = header.dump();
  const std::uint32_t json_len = count32(js.size(), "header");
  js.append((4 - js.size() % 4) % 4, ' ');

  std::string out;
  std::size_t total = 16 + js.size();
  for (const auto& b : blocks) total += 4 * (b.positions.size() + b.indices.size());
  out.reserve(total);
  out.append(kSceneMagic, 4);
  putU32(out, kSceneFormatVersion);
  putU32(out, json_len);
  putU32(out, count32(blocks.size(), "meshes"));
  out += js;
  for (const auto& b : blocks) {
    out.append(reinterpret_cast<const char*>(b.positions.data()), 4 * b.positions.size());
    out.append(reinterpret_cast<const char*>(b.indices.data()), 4 * b.indices.size());
  }
  return out;
}

DecodedScene decodeScene(std::string_view bytes) {
  auto u32At = [&](std::size_t off) {
    std::uint32_t v = 0;
    std::memcpy(&v, bytes.data() + off, 4);
    return v;
  };
  if (bytes.size() < 16)
    throw std::invalid_argument("scene message shorter than its 16-byte header");
  if (std::memcmp(bytes.data(), kSceneMagic, 4) != 0)
    throw std::invalid_argument("scene message: bad magic");
  if (u32At(4) != kSceneFormatVersion) {
    throw std::invalid_argument("scene message: format version " + std::to_string(u32At(4)));
  }
  const std::size_t json_len = u32At(8);
  const std::size_t padded = (json_len + 3) / 4 * 4;
  if (16 + padded > bytes.size())
    throw std::invalid_argument("scene message: header longer than the message");
  DecodedScene out;
  out.json = std::string(bytes.substr(16, json_len));
  const auto header = json::parse(out.json);
  std::size_t off = 16 + padded;
  auto take = [&](const json& m, const char* kind) {
    DecodedMesh d;
    d.name = m.at("name").get<std::string>();
    d.kind = kind;
    d.vertices = m.at("vertices").get<std::uint32_t>();
    d.triangles = m.at("triangles").get<std::uint32_t>();
    d.positions_offset = off;
    off += 12ULL * d.vertices;
    d.indices_offset = off;
    off += 12ULL * d.triangles;
    if (off > bytes.size())
      throw std::invalid_argument("scene message: mesh '" + d.name + "' runs past the end");
    out.meshes.push_back(std::move(d));
  };
  for (const auto& m : header.at("obstacles")) take(m, "obstacle");
  for (const auto& m : header.at("members")) take(m, "member");
  if (out.meshes.size() != u32At(12))
    throw std::invalid_argument("scene message: block count mismatch");
  if (off != bytes.size()) throw std::invalid_argument("scene message: trailing bytes");
  return out;
}

}  // namespace mkp::viewer
