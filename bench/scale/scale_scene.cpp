#include "scale_scene.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <vector>

namespace mkp::bench::scale {

namespace {

// The index buffer is written straight from the triangles' storage.
static_assert(sizeof(std::array<std::uint32_t, 3>) == 12);

class Out {
 public:
  explicit Out(const std::filesystem::path& file) : file_(file), out_(file, std::ios::binary) {
    if (!out_) throw std::runtime_error("cannot write " + file.string());
  }
  void write(const void* data, std::size_t n) {
    out_.write(static_cast<const char*>(data), static_cast<std::streamsize>(n));
  }
  void close() {
    out_.close();
    if (!out_) throw std::runtime_error("cannot write " + file_.string() + " (disk full?)");
  }

 private:
  std::filesystem::path file_;
  std::ofstream out_;
};

std::vector<float> floatVertices(const mesh::TriMesh& m) {
  std::vector<float> xyz;
  xyz.reserve(3 * m.vertices.size());
  for (const auto& v : m.vertices) {
    for (int k = 0; k < 3; ++k) xyz.push_back(static_cast<float>(v[k]));
  }
  return xyz;
}

void writeGlb(const std::filesystem::path& file, const mesh::TriMesh& m) {
  const std::vector<float> xyz = floatVertices(m);
  std::array<float, 3> lo{}, hi{};
  lo.fill(std::numeric_limits<float>::max());
  hi.fill(std::numeric_limits<float>::lowest());
  for (std::size_t i = 0; i < xyz.size(); ++i) {
    lo[i % 3] = std::min(lo[i % 3], xyz[i]);
    hi[i % 3] = std::max(hi[i % 3], xyz[i]);
  }
  const std::uint64_t vbytes = 4 * xyz.size(), ibytes = 12 * m.triangles.size();
  const nlohmann::json doc = {
      {"asset", {{"version", "2.0"}, {"generator", "bench_scale"}}},
      {"scene", 0},
      {"scenes", {{{"nodes", {0}}}}},
      {"nodes", {{{"mesh", 0}, {"name", "tank"}}}},
      {"meshes",
       {{{"name", "tank"},
         {"primitives", {{{"attributes", {{"POSITION", 0}}}, {"indices", 1}, {"mode", 4}}}}}}},
      {"accessors",
       {{{"bufferView", 0},
         {"componentType", 5126},  // float
         {"count", m.vertices.size()},
         {"type", "VEC3"},
         {"min", lo},
         {"max", hi}},
        {{"bufferView", 1},
         {"componentType", 5125},  // unsigned int
         {"count", 3 * m.triangles.size()},
         {"type", "SCALAR"}}}},
      {"bufferViews",
       {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", vbytes}, {"target", 34962}},
        {{"buffer", 0}, {"byteOffset", vbytes}, {"byteLength", ibytes}, {"target", 34963}}}},
      {"buffers", {{{"byteLength", vbytes + ibytes}}}}};
  std::string json = doc.dump();
  json.resize((json.size() + 3) / 4 * 4, ' ');  // chunks are 4-byte aligned, JSON padded by spaces
  const std::uint64_t bin = vbytes + ibytes;    // both multiples of 4 already
  const std::uint64_t total = 12 + 8 + json.size() + 8 + bin;
  if (total > std::numeric_limits<std::uint32_t>::max()) {
    throw std::runtime_error(
        fmt::format("{}: {} bytes do not fit one glb file (4 GiB at most)", file.string(), total));
  }
  const auto u32 = [](std::uint64_t v) { return static_cast<std::uint32_t>(v); };
  const std::uint32_t header[3] = {0x46546C67u, 2u, u32(total)};        // "glTF", version 2
  const std::uint32_t json_chunk[2] = {u32(json.size()), 0x4E4F534Au};  // "JSON"
  const std::uint32_t bin_chunk[2] = {u32(bin), 0x004E4942u};           // "BIN\0"
  Out out(file);
  out.write(header, sizeof(header));
  out.write(json_chunk, sizeof(json_chunk));
  out.write(json.data(), json.size());
  out.write(bin_chunk, sizeof(bin_chunk));
  out.write(xyz.data(), vbytes);
  out.write(m.triangles.data(), ibytes);
  out.close();
}

void writeObj(const std::filesystem::path& file, const mesh::TriMesh& m) {
  Out out(file);
  fmt::memory_buffer buf;
  // Flushed in blocks: a 10 M-triangle OBJ is about 400 MB of text.
  const auto flush = [&](bool force) {
    if (force || buf.size() > (8u << 20)) {
      out.write(buf.data(), buf.size());
      buf.clear();
    }
  };
  for (const auto& v : m.vertices) {
    fmt::format_to(std::back_inserter(buf), "v {:.9g} {:.9g} {:.9g}\n", v.x(), v.y(), v.z());
    flush(false);
  }
  for (const auto& t : m.triangles) {
    fmt::format_to(std::back_inserter(buf), "f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
    flush(false);
  }
  flush(true);
  out.close();
}

void writeStl(const std::filesystem::path& file, const mesh::TriMesh& m) {
  Out out(file);
  char header[80] = {};
  std::snprintf(header, sizeof(header), "bench_scale tank");
  out.write(header, sizeof(header));
  const auto n = static_cast<std::uint32_t>(m.triangles.size());
  out.write(&n, 4);
  std::vector<char> buf;
  buf.reserve(50 * 65536);
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d& a = m.vertices[t[0]];
    const Eigen::Vector3d& b = m.vertices[t[1]];
    const Eigen::Vector3d& c = m.vertices[t[2]];
    const Eigen::Vector3d nrm = (b - a).cross(c - a).normalized();
    float rec[12];
    for (int k = 0; k < 3; ++k) {
      rec[k] = static_cast<float>(nrm[k]);
      rec[3 + k] = static_cast<float>(a[k]);
      rec[6 + k] = static_cast<float>(b[k]);
      rec[9 + k] = static_cast<float>(c[k]);
    }
    const char* p = reinterpret_cast<const char*>(rec);
    buf.insert(buf.end(), p, p + sizeof(rec));
    buf.push_back(0);  // attribute byte count
    buf.push_back(0);
    if (buf.size() >= 50 * 65536) {
      out.write(buf.data(), buf.size());
      buf.clear();
    }
  }
  out.write(buf.data(), buf.size());
  out.close();
}

}  // namespace

const char* formatName(MeshFormat f) {
  switch (f) {
    case MeshFormat::kGlb:
      return "glb";
    case MeshFormat::kObj:
      return "obj";
    case MeshFormat::kStl:
      return "stl";
  }
  return "?";
}

MeshFormat parseFormat(const std::string& name) {
  for (const auto f : {MeshFormat::kGlb, MeshFormat::kObj, MeshFormat::kStl}) {
    if (name == formatName(f)) return f;
  }
  throw std::invalid_argument("unknown mesh format '" + name + "' (glb, obj or stl)");
}

mesh::TriMesh makeTank(std::size_t want_triangles) {
  const Eigen::Vector3d lo(-kTankX / 2, -kTankY / 2, 0.0), hi(kTankX / 2, kTankY / 2, kTankZ);
  const Eigen::Vector3d size = hi - lo;
  // 2 triangles per cell, cells of edge h on the six faces: 4 (xy + yz + zx) / h^2 triangles.
  const double area = size.x() * size.y() + size.y() * size.z() + size.z() * size.x();
  const double h =
      std::sqrt(4.0 * area / static_cast<double>(std::max<std::size_t>(want_triangles, 12)));
  std::array<int, 3> n{};
  for (int k = 0; k < 3; ++k) n[k] = std::max(1, static_cast<int>(std::lround(size[k] / h)));
  const auto coord = [&](int axis, int i) {
    return i == n[axis] ? hi[axis] : lo[axis] + size[axis] * i / n[axis];
  };
  mesh::TriMesh m;
  std::size_t nv = 0, nt = 0;
  for (int a = 0; a < 3; ++a) {
    const int u = (a + 1) % 3, v = (a + 2) % 3;
    nv += 2 * std::size_t(n[u] + 1) * std::size_t(n[v] + 1);
    nt += 4 * std::size_t(n[u]) * std::size_t(n[v]);
  }
  if (nv > std::numeric_limits<std::uint32_t>::max()) {
    throw std::runtime_error(fmt::format("{} triangles: too many vertices", want_triangles));
  }
  m.vertices.reserve(nv);
  m.triangles.reserve(nt);
  for (int a = 0; a < 3; ++a) {
    // (u, v, a) is a right-handed cycle, so counter-clockwise in (u, v) faces +a.
    const int u = (a + 1) % 3, v = (a + 2) % 3;
    for (int side = 0; side < 2; ++side) {
      const auto base = static_cast<std::uint32_t>(m.vertices.size());
      for (int j = 0; j <= n[v]; ++j) {
        for (int i = 0; i <= n[u]; ++i) {
          Eigen::Vector3d p;
          p[a] = side == 1 ? hi[a] : lo[a];
          p[u] = coord(u, i);
          p[v] = coord(v, j);
          m.vertices.push_back(p);
        }
      }
      const auto at = [&](int i, int j) {
        return base + static_cast<std::uint32_t>(j * (n[u] + 1) + i);
      };
      for (int j = 0; j < n[v]; ++j) {
        for (int i = 0; i < n[u]; ++i) {
          const std::uint32_t p00 = at(i, j), p10 = at(i + 1, j), p11 = at(i + 1, j + 1),
                              p01 = at(i, j + 1);
          if (side == 1) {
            m.triangles.push_back({p00, p10, p11});
            m.triangles.push_back({p00, p11, p01});
          } else {  // the face at lo[a] looks towards -a
            m.triangles.push_back({p00, p11, p10});
            m.triangles.push_back({p00, p01, p11});
          }
        }
      }
    }
  }
  return m;
}

void writeMesh(const std::filesystem::path& file, const mesh::TriMesh& m, MeshFormat format) {
  switch (format) {
    case MeshFormat::kGlb:
      return writeGlb(file, m);
    case MeshFormat::kObj:
      return writeObj(file, m);
    case MeshFormat::kStl:
      return writeStl(file, m);
  }
}

void writeScene(const std::filesystem::path& file, const std::string& name,
                const std::string& mesh_file, SceneUse use) {
  using nlohmann::json;
  const auto box = [](const char* n, double sx, double sy, double sz, double x, double y) {
    return json{{"name", n}, {"box", {sx, sy, sz}}, {"pose", {{"xyz", {x, y, sz / 2}}}}};
  };
  json scene = {
      {"name", name},
      {"description",
       "bench_scale: an 8 x 8 m room, a closed 1.6 x 1.0 x 1.1 m tank (one refined mesh) in its "
       "middle; the target 0.06 m off the tank's far wall at 0.9 m."},
      {"obstacles",
       {box("wall_north", 8.2, 0.1, 2.5, 0.0, 4.05),
        box("wall_south", 8.2, 0.1, 2.5, 0.0, -4.05),
        box("wall_east", 0.1, 8.0, 2.5, 4.05, 0.0),
        box("wall_west", 0.1, 8.0, 2.5, -4.05, 0.0),
        {{"name", "tank"}, {"mesh", mesh_file}}}},
      {"target", {{"xyz", {0.3, kTankY / 2 + 0.06, 0.9}}, {"radius", 0.03}}},
      {"cone", {{"min_deg", 1.0}, {"max_deg", 8.0}, {"facets", 8}}},
      {"task", {{"standing_distance", 0.5}}},
      {"waypoints", json::array()}};
  if (use == SceneUse::kSolve) {
    // 0.3 m in front of the tank's near wall, facing it: the target is out of sight behind it.
    scene["manikin"] = {
        {"stature", 1.75},
        {"start", {{"x", 0.0}, {"y", -kTankY / 2 - 0.3}, {"theta_deg", 90}, {"z", 0}}}};
    scene["deltas"] = {{"pos", 0.01}, {"or_deg", 0.5}};
  } else {
    // The trunk 0.12 m from the near wall, facing it: feet and hands go through it. Deltas of
    // 1e-9 m and 1e-7 deg hold the pose (as bench_system's lockstep rows) while every agent
    // computes its whole contribution each tick.
    scene["manikin"] = {
        {"stature", 1.75},
        {"start", {{"x", 0.0}, {"y", -kTankY / 2 - 0.12}, {"theta_deg", 90}, {"z", 0}}}};
    scene["deltas"] = {{"pos", 1e-9}, {"or_deg", 1e-7}};
  }
  std::ofstream out(file);
  out << scene.dump(1) << "\n";
  if (!out) throw std::runtime_error("cannot write " + file.string());
}

}  // namespace mkp::bench::scale
