#include "mkp/task/envelope.hpp"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "mkp/task/task_model.hpp"

namespace mkp::task {

namespace {

constexpr double kLayer = 0.05;           // m, height of the envelope's layers
constexpr double kEnvelopeMargin = 0.02;  // m, beyond the members (head turning, round-off)
constexpr int kSides = 16;                // of the envelope's polygonal section

/// Vertex i of the section of inradius r: the polygon circumscribes the circle of radius r.
Eigen::Vector2d sectionVertex(int i, double r) {
  const double k = 1.0 / std::cos(M_PI / kSides);
  const double a = 2 * M_PI * i / kSides;
  return {k * r * std::cos(a), k * r * std::sin(a)};
}

using Runs = std::vector<std::pair<double, double>>;  // (z_top, inradius), from z_bottom up

/// Closed solid of revolution about z_T: layers [z_k, z_k+1] of radius r_k (runs of equal radius
/// merged, so that no face is degenerate), polygon circumscribing the circle.
mesh::TriMesh latheMesh(const Runs& runs, double z_bottom) {
  mesh::TriMesh m;
  auto ring = [&](double z, double r) {
    const auto first = static_cast<std::uint32_t>(m.vertices.size());
    for (int i = 0; i < kSides; ++i) {
      const Eigen::Vector2d v = sectionVertex(i, r);
      m.vertices.emplace_back(v.x(), v.y(), z);
    }
    return first;
  };
  auto tri = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c, const Eigen::Vector3d& out) {
    const Eigen::Vector3d n = (m.vertices[b] - m.vertices[a]).cross(m.vertices[c] - m.vertices[a]);
    if (n.dot(out) >= 0) {
      m.triangles.push_back({a, b, c});
    } else {
      m.triangles.push_back({a, c, b});
    }
  };
  auto at = [](std::uint32_t first, int i) {
    return first + static_cast<std::uint32_t>(i % kSides);
  };
  const auto bottom_centre = static_cast<std::uint32_t>(m.vertices.size());
  m.vertices.emplace_back(0, 0, z_bottom);
  double z = z_bottom;
  std::uint32_t below = 0;  // top ring of the previous run
  for (std::size_t j = 0; j < runs.size(); ++j) {
    const auto [z_top, r] = runs[j];
    const std::uint32_t b = ring(z, r), t = ring(z_top, r);
    for (int i = 0; i < kSides; ++i) {
      const Eigen::Vector3d radial(std::cos(2 * M_PI * (i + 0.5) / kSides),
                                   std::sin(2 * M_PI * (i + 0.5) / kSides), 0);
      tri(at(b, i), at(b, i + 1), at(t, i + 1), radial);
      tri(at(b, i), at(t, i + 1), at(t, i), radial);
      if (j == 0) {
        tri(bottom_centre, at(b, i), at(b, i + 1), -Eigen::Vector3d::UnitZ());
      } else {
        const Eigen::Vector3d out(0, 0, runs[j - 1].second > r ? 1.0 : -1.0);
        tri(at(below, i), at(below, i + 1), at(b, i + 1), out);
        tri(at(below, i), at(b, i + 1), at(b, i), out);
      }
    }
    below = t;
    z = z_top;
  }
  const auto top_centre = static_cast<std::uint32_t>(m.vertices.size());
  m.vertices.emplace_back(0, 0, z);
  for (int i = 0; i < kSides; ++i)
    tri(top_centre, at(below, i), at(below, i + 1), Eigen::Vector3d::UnitZ());
  return m;
}

}  // namespace

EnvelopeProfile envelopeProfile(const manikin::Manikin& man,
                                const std::vector<manikin::HeadAngles>& heads) {
  EnvelopeProfile e;
  e.z_bottom = kSupportTolerance;
  e.z_top = man.stature() + kEnvelopeMargin;
  const int layers = static_cast<int>(std::ceil((e.z_top - e.z_bottom) / kLayer));
  e.radius.assign(static_cast<std::size_t>(layers), 0.05);
  const manikin::TrunkPose at_origin{};
  for (std::size_t h = 0; h < std::max<std::size_t>(heads.size(), 1); ++h) {
    const manikin::HeadAngles head = heads.empty() ? manikin::HeadAngles{} : heads[h];
    for (std::size_t i = 0; i < man.members().size(); ++i) {
      const auto& mem = man.members()[i];
      if (h > 0 && mem.carrier != manikin::Carrier::kHead)
        continue;  // the head's turn moves it alone
      const Eigen::Isometry3d X = man.X_WM(i, at_origin, head);
      for (const auto& t : mem.mesh_M.triangles) {
        for (int k = 0; k < 3; ++k) {
          const Eigen::Vector3d a = X * mem.mesh_M.vertices[t[k]];
          const Eigen::Vector3d b = X * mem.mesh_M.vertices[t[(k + 1) % 3]];
          const int steps = 1 + static_cast<int>((b - a).norm() / 0.01);
          for (int j = 0; j <= steps; ++j) {
            const Eigen::Vector3d p = a + (b - a) * (static_cast<double>(j) / steps);
            const int layer =
                std::clamp(static_cast<int>((p.z() - e.z_bottom) / kLayer), 0, layers - 1);
            auto& rl = e.radius[static_cast<std::size_t>(layer)];
            rl = std::max(rl, std::hypot(p.x(), p.y()));
          }
        }
      }
    }
  }
  return e;
}

std::vector<double> envelopeRadii(const EnvelopeProfile& e, double margin) {
  std::vector<double> radii;
  radii.reserve(e.radius.size());
  // Whole centimetres, so that neighbouring layers of nearly equal radius merge.
  for (const double r : e.radius)
    radii.push_back(std::ceil((r + kEnvelopeMargin + margin) * 100.0) / 100.0);
  return radii;
}

namespace {
/// The profile's layers widened by `margin` (top raised by `rise`), runs of equal radius merged.
Runs envelopeRuns(const EnvelopeProfile& e, double margin, double rise) {
  const double top = e.z_top + rise;
  Runs runs;
  const auto layers = e.radius.size();
  const std::vector<double> radii = envelopeRadii(e, margin);
  for (std::size_t l = 0; l < layers; ++l) {
    const double rl = radii[l];
    const double z_top = l + 1 == layers ? top : e.z_bottom + static_cast<double>(l + 1) * kLayer;
    if (!runs.empty() && runs.back().second == rl) {
      runs.back().first = z_top;
    } else {
      runs.emplace_back(z_top, rl);
    }
  }
  return runs;
}
}  // namespace

mesh::TriMesh envelopeMesh(const EnvelopeProfile& e, double margin, double rise) {
  return latheMesh(envelopeRuns(e, margin, rise), e.z_bottom);
}

collision::PrismStack envelopePrisms(const EnvelopeProfile& e, double margin, double rise) {
  std::vector<collision::PrismStack::Layer> layers;
  double z = e.z_bottom;
  for (const auto& [z_top, r] : envelopeRuns(e, margin, rise)) {
    collision::PrismStack::Layer l;
    l.z_bottom = z;
    l.z_top = z_top;
    for (int i = 0; i < kSides; ++i) l.section.push_back(sectionVertex(i, r));
    layers.push_back(std::move(l));
    z = z_top;
  }
  return collision::PrismStack(std::move(layers));
}

mesh::TriMesh rotationEnvelope(const manikin::Manikin& man, double margin) {
  return envelopeMesh(envelopeProfile(man), margin, 0.0);
}

}  // namespace mkp::task
