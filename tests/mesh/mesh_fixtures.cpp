// Mesh files for the tests (see mesh_fixtures.hpp).

#include "mesh_fixtures.hpp"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

namespace mkp::testing {
namespace {

using json = nlohmann::json;

constexpr int kFloat = 5126;        // accessor componentType
constexpr int kUnsignedInt = 5125;  // accessor componentType

std::string base64(const std::string& bytes) {
  static const char* const kAlphabet =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    std::uint32_t v = static_cast<unsigned char>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    if (i + 2 < bytes.size()) v |= static_cast<unsigned char>(bytes[i + 2]);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[v & 63] : '=';
  }
  return out;
}

void appendRaw(std::string& to, const void* data, std::size_t n) {
  to.append(static_cast<const char*>(data), n);
}

void appendU32(std::string& to, std::uint32_t v) { appendRaw(to, &v, sizeof v); }  // little endian

}  // namespace

std::string objCube(const std::string& head, double x, int first, const std::string& midway) {
  std::ostringstream s;
  s << head << "\n";
  const int corner[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                            {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  for (const auto& c : corner) s << "v " << x + c[0] << " " << c[1] << " " << c[2] << "\n";
  const int quad[6][4] = {{1, 4, 3, 2}, {5, 6, 7, 8}, {1, 2, 6, 5},
                          {3, 4, 8, 7}, {1, 5, 8, 4}, {2, 3, 7, 6}};
  for (int q = 0; q < 6; ++q) {
    if (q == 3 && !midway.empty()) s << midway << "\n";
    s << "f";
    for (int i : quad[q]) s << " " << first - 1 + i;
    s << "\n";
  }
  return s.str();
}

GltfPrimitive gltfBox(const std::array<float, 3>& lo, const std::array<float, 3>& hi) {
  GltfPrimitive p;
  for (int i = 0; i < 8; ++i) {
    p.positions.push_back(
        {(i & 1) ? hi[0] : lo[0], (i & 2) ? hi[1] : lo[1], (i & 4) ? hi[2] : lo[2]});
  }
  // Two triangles per face, outward (vertex i has bit 0 = x, bit 1 = y, bit 2 = z).
  p.indices = {0, 2, 3, 0, 3, 1, 4, 5, 7, 4, 7, 6, 0, 1, 5, 0, 5, 4,
               2, 6, 7, 2, 7, 3, 0, 4, 6, 0, 6, 2, 1, 3, 7, 1, 7, 5};
  return p;
}

void writeGltf(const GltfFile& f, const std::filesystem::path& file) {
  std::string bin;
  json meshes = json::array(), views = json::array(), accessors = json::array();
  for (const GltfMesh& m : f.meshes) {
    json prims = json::array();
    for (const GltfPrimitive& p : m.primitives) {
      std::array<float, 3> lo, hi;
      lo.fill(std::numeric_limits<float>::max());
      hi.fill(std::numeric_limits<float>::lowest());
      for (const auto& v : p.positions) {
        for (int i = 0; i < 3; ++i) {
          lo[i] = std::min(lo[i], v[i]);
          hi[i] = std::max(hi[i], v[i]);
        }
      }
      const std::size_t at_pos = bin.size();
      appendRaw(bin, p.positions.data(), p.positions.size() * sizeof p.positions[0]);
      const std::size_t at_idx = bin.size();
      appendRaw(bin, p.indices.data(), p.indices.size() * sizeof p.indices[0]);
      views.push_back({{"buffer", 0}, {"byteOffset", at_pos}, {"byteLength", at_idx - at_pos}});
      views.push_back({{"buffer", 0}, {"byteOffset", at_idx}, {"byteLength", bin.size() - at_idx}});
      accessors.push_back({{"bufferView", views.size() - 2},
                           {"componentType", kFloat},
                           {"count", p.positions.size()},
                           {"type", "VEC3"},
                           {"min", lo},
                           {"max", hi}});
      accessors.push_back({{"bufferView", views.size() - 1},
                           {"componentType", kUnsignedInt},
                           {"count", p.indices.size()},
                           {"type", "SCALAR"}});
      prims.push_back({{"attributes", {{"POSITION", accessors.size() - 2}}},
                       {"indices", accessors.size() - 1}});
    }
    meshes.push_back({{"primitives", prims}});
  }
  json nodes = json::array();
  for (const GltfNode& n : f.nodes) {
    json j = {{"translation", n.translation}, {"rotation", n.rotation}, {"scale", n.scale}};
    if (!n.name.empty()) j["name"] = n.name;
    if (n.mesh >= 0) j["mesh"] = n.mesh;
    if (!n.children.empty()) j["children"] = n.children;
    nodes.push_back(j);
  }
  const bool glb = file.extension() == ".glb";
  json buffer = {{"byteLength", bin.size()}};
  if (!glb) buffer["uri"] = "data:application/octet-stream;base64," + base64(bin);
  const json doc = {{"asset", {{"version", "2.0"}, {"generator", "mkp tests"}}},
                    {"scene", 0},
                    {"scenes", json::array({{{"nodes", f.scene_nodes}}})},
                    {"nodes", nodes},
                    {"meshes", meshes},
                    {"buffers", json::array({buffer})},
                    {"bufferViews", views},
                    {"accessors", accessors}};
  std::ofstream out(file, std::ios::binary);
  if (!glb) {
    out << doc.dump();
  } else {
    // Chunks padded to 4 bytes: the JSON with spaces, the buffer with zeros.
    std::string text = doc.dump();
    text.append((4 - text.size() % 4) % 4, ' ');
    bin.append((4 - bin.size() % 4) % 4, '\0');
    std::string all;
    appendU32(all, 0x46546C67);  // "glTF"
    appendU32(all, 2);
    appendU32(all, static_cast<std::uint32_t>(12 + 8 + text.size() + 8 + bin.size()));
    appendU32(all, static_cast<std::uint32_t>(text.size()));
    appendU32(all, 0x4E4F534A);  // "JSON"
    all += text;
    appendU32(all, static_cast<std::uint32_t>(bin.size()));
    appendU32(all, 0x004E4942);  // "BIN\0"
    all += bin;
    out << all;
  }
  if (!out) throw std::runtime_error("cannot write " + file.string());
}

}  // namespace mkp::testing
