#pragma once
// Meshes shaped like CAD exports, for the tests of solids, surfaces and hollows: an open tube (a
// fuselage skin), a duct, a mesh turned inside out (a lining), and an OBJ writer for scenes.

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <stdexcept>
#include <string>

#include "mkp/mesh/tri_mesh.hpp"

namespace mkp::test {

/// A cylindrical skin along x, radius r, from x = 0 to `length`, open at both ends: `around`
/// segments round, `along` rings along; normals outward.
inline mesh::TriMesh openTube(double r, double length, int around, int along) {
  mesh::TriMesh m;
  for (int i = 0; i <= along; ++i) {
    for (int j = 0; j < around; ++j) {
      const double a = 2.0 * std::numbers::pi * j / around;
      m.vertices.emplace_back(length * i / along, r * std::cos(a), r * std::sin(a));
    }
  }
  auto at = [&](int i, int j) { return static_cast<std::uint32_t>(i * around + (j % around)); };
  for (int i = 0; i < along; ++i) {
    for (int j = 0; j < around; ++j) {
      m.triangles.push_back({at(i, j), at(i, j + 1), at(i + 1, j + 1)});
      m.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i + 1, j)});
    }
  }
  return m;
}

/// A rectangular duct along x (width along y, height along z), open at both ends.
inline mesh::TriMesh duct(double width, double height, double length) {
  mesh::TriMesh m;
  const double w = width / 2, h = height / 2;
  const Eigen::Vector2d ring[4] = {{-w, -h}, {w, -h}, {w, h}, {-w, h}};
  for (double x : {0.0, length})
    for (const auto& p : ring) m.vertices.emplace_back(x, p.x(), p.y());
  for (std::uint32_t j = 0; j < 4; ++j) {
    const std::uint32_t k = (j + 1) % 4;
    m.triangles.push_back({j, k, 4 + k});
    m.triangles.push_back({j, 4 + k, 4 + j});
  }
  return m;
}

/// Every triangle turned over: normals inward.
inline mesh::TriMesh flipped(mesh::TriMesh m) {
  for (auto& t : m.triangles) std::swap(t[1], t[2]);
  return m;
}

/// Writes `m` as an OBJ file (one object).
inline void writeObj(const std::filesystem::path& path, const mesh::TriMesh& m) {
  std::ofstream out(path);
  out.precision(17);
  for (const auto& v : m.vertices) out << "v " << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
  for (const auto& t : m.triangles)
    out << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

}  // namespace mkp::test
