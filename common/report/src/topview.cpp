#include "mkp/report/topview.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <ostream>
#include <stdexcept>

#include "mkp/manikin/manikin.hpp"
#include "mkp/mesh/tri_mesh.hpp"
#include "mkp/report/jsonl.hpp"

namespace mkp::report {

namespace {

using P2 = Eigen::Vector2d;

// Andrew's monotone chain.
std::vector<P2> hull(std::vector<P2> p) {
  std::sort(p.begin(), p.end(), [](const P2& a, const P2& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  p.erase(std::unique(p.begin(), p.end(),
                      [](const P2& a, const P2& b) { return (a - b).norm() < 1e-9; }),
          p.end());
  if (p.size() < 3) return p;
  auto cross = [](const P2& o, const P2& a, const P2& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<P2> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

std::vector<P2> floorHull(const std::vector<Eigen::Vector3d>& v) {
  std::vector<P2> p;
  p.reserve(v.size());
  for (const auto& q : v) p.emplace_back(q.x(), q.y());
  return hull(std::move(p));
}

struct View {
  double minx, maxy, scale;
  [[nodiscard]] double X(double x) const { return (x - minx) * scale; }
  [[nodiscard]] double Y(double y) const { return (maxy - y) * scale; }
  [[nodiscard]] std::string points(const std::vector<P2>& p) const {
    std::string s;
    for (const auto& q : p) s += fmt::format("{:.1f},{:.1f} ", X(q.x()), Y(q.y()));
    return s;
  }
};

}  // namespace

std::vector<PoseSample> readTrajectory(const std::filesystem::path& file) {
  if (!std::ifstream(file))
    throw std::runtime_error(fmt::format("{}: cannot read the trajectory", file.string()));
  std::vector<PoseSample> out;
  int n = 0;
  for (const std::string& line : readCompleteLines(file)) {  // a crash's torn tail is dropped
    ++n;
    if (line.empty()) continue;
    try {
      const auto j = nlohmann::json::parse(line);
      PoseSample p;
      p.x = j.at("x");
      p.y = j.at("y");
      p.theta = j.at("theta");
      p.z = j.value("z", 0.0);
      p.alpha = j.value("alpha", 0.0);
      p.beta = j.value("beta", 0.0);
      p.theta_b = j.value("theta_b", 0.0);
      p.eps = j.value("eps", 0.0);
      if (const auto b = j.find("body"); b != j.end()) {
        // Posture classes beyond kneel read as stand, as task::bodyPose reads the blackboard.
        const auto posture = b->at("posture").get<std::uint32_t>();
        p.body.posture = posture <= static_cast<std::uint32_t>(manikin::Posture::kKneel)
                             ? static_cast<manikin::Posture>(posture)
                             : manikin::Posture::kStand;
        p.body.trunk_flexion = b->at("trunk_flexion").get<double>();
        p.body.pelvis_drop = b->at("pelvis_drop").get<double>();
        for (const auto side : {manikin::Side::kLeft, manikin::Side::kRight}) {
          const auto& a = b->at(side == manikin::Side::kLeft ? "arm_l" : "arm_r");
          if (!a.is_array() || a.size() != manikin::kArmJoints)
            throw std::runtime_error(
                fmt::format("body: {} arm joints, not {}", a.size(), manikin::kArmJoints));
          for (std::size_t k = 0; k < manikin::kArmJoints; ++k)
            p.body.armOf(side).setValue(k, a.at(k).get<double>());
        }
      }
      out.push_back(p);
    } catch (const std::exception& e) {
      throw std::runtime_error(fmt::format("{}: line {}: {}", file.string(), n, e.what()));
    }
  }
  return out;
}

void writeTopView(std::ostream& out, const scene::Scene& sc, const std::vector<PoseSample>& traj) {
  PoseSample fin;
  fin.x = sc.manikin.start_x;
  fin.y = sc.manikin.start_y;
  fin.theta = sc.manikin.start_theta;
  fin.eps = sc.cone.min_rad;
  if (!traj.empty()) fin = traj.back();
  // Bounds: obstacles, target, path.
  double minx = 1e300, miny = 1e300, maxx = -1e300, maxy = -1e300;
  auto grow = [&](double x, double y) {
    minx = std::min(minx, x);
    maxx = std::max(maxx, x);
    miny = std::min(miny, y);
    maxy = std::max(maxy, y);
  };
  for (const auto& o : sc.obstacles) {
    const auto [lo, hi] = mesh::bounds(o.mesh_W);
    grow(lo.x(), lo.y());
    grow(hi.x(), hi.y());
  }
  grow(sc.target_W.x(), sc.target_W.y());
  if (sc.reach) grow(sc.reach->xyz_W.x(), sc.reach->xyz_W.y());
  grow(sc.manikin.start_x, sc.manikin.start_y);
  for (const auto& p : traj) grow(p.x, p.y);
  const double margin = 0.3;
  minx -= margin;
  miny -= margin;
  maxx += margin;
  maxy += margin;
  const double w_m = maxx - minx, h_m = maxy - miny;
  const double scale = 900.0 / std::max(w_m, h_m);
  const View v{minx, maxy, scale};
  const double W = w_m * scale, H = h_m * scale + 40;
  out << fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{:.0f}\" height=\"{:.0f}\" viewBox=\"0 0 "
      "{:.0f} {:.0f}\">\n",
      W, H, W, H);
  out << fmt::format(
      "<title>{} top view</title>\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n",
      sc.name);
  // Obstacles: low ones first, overhead ones dashed on top.
  for (int pass = 0; pass < 2; ++pass) {
    for (const auto& o : sc.obstacles) {
      const auto [lo, hi] = mesh::bounds(o.mesh_W);
      const bool overhead = lo.z() > 1.2;
      if (overhead != (pass == 1)) continue;
      const auto h = floorHull(o.mesh_W.vertices);
      out << fmt::format(
          "<polygon points=\"{}\" fill=\"{}\" fill-opacity=\"{}\" stroke=\"#444\" "
          "stroke-width=\"1\"{}><title>{} "
          "(z {:.2f}..{:.2f} m)</title></polygon>\n",
          v.points(h), overhead ? "#9ab" : "#888", overhead ? 0.15 : 0.5,
          overhead ? " stroke-dasharray=\"6,4\"" : "", o.name, lo.z(), hi.z());
    }
  }
  // Path.
  if (!traj.empty()) {
    std::string pts;
    const std::size_t stride = std::max<std::size_t>(1, traj.size() / 2000);
    for (std::size_t i = 0; i < traj.size(); i += stride)
      pts += fmt::format("{:.1f},{:.1f} ", v.X(traj[i].x), v.Y(traj[i].y));
    pts += fmt::format("{:.1f},{:.1f}", v.X(fin.x), v.Y(fin.y));
    out << fmt::format(
        "<polyline points=\"{}\" fill=\"none\" stroke=\"#1f77b4\" stroke-width=\"2\"/>\n", pts);
  }
  out << fmt::format(
      "<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"4\" "
      "fill=\"#1f77b4\"><title>start</title></circle>\n",
      v.X(sc.manikin.start_x), v.Y(sc.manikin.start_y));
  for (const auto& w : sc.waypoints) {
    out << fmt::format(
        "<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"8\" height=\"8\" fill=\"#2ca02c\"><title>waypoint "
        "({:.2f}, {:.2f})</title></rect>\n",
        v.X(w.x()) - 4, v.Y(w.y()) - 4, w.x(), w.y());
  }
  // Final manikin and cone.
  const manikin::Manikin man(sc.manikin.stature);
  const manikin::TrunkPose pose{fin.x, fin.y, fin.theta, fin.z};
  const manikin::HeadAngles head{fin.alpha, fin.beta, fin.theta_b};
  for (std::size_t i = 0; i < man.members().size(); ++i) {
    const auto m = mesh::transformed(man.members()[i].mesh_M, man.X_WM(i, pose, head, fin.body));
    out << fmt::format(
        "<polygon points=\"{}\" fill=\"#ff7f0e\" fill-opacity=\"0.35\" stroke=\"#c55a00\" "
        "stroke-width=\"0.7\"/>\n",
        v.points(floorHull(m.vertices)));
  }
  const Eigen::Vector3d p_WE = man.p_WE(pose, head, fin.body);
  const Eigen::Vector3d d = sc.target_W - p_WE;
  const double s = std::max(sc.target_radius, 0.02);
  if (sc.see_target && d.norm() > s + 1e-6 && fin.eps > 0) {  // a reach alone: no view, no cone
    const auto cone = mesh::makeFacetedCone(p_WE, p_WE + (d.norm() - s) * d.normalized(),
                                            std::min(fin.eps, 1.5), std::max(sc.cone.facets, 3));
    out << fmt::format(
        "<polygon points=\"{}\" fill=\"#d62728\" fill-opacity=\"0.2\" stroke=\"#d62728\" "
        "stroke-width=\"1\"><title>vision cone, half-angle {:.1f} deg</title></polygon>\n",
        v.points(floorHull(cone.vertices)), fin.eps * 180 / M_PI);
  }
  const P2 fwd(-std::sin(fin.theta), std::cos(fin.theta));
  const P2 a(fin.x, fin.y), b = a + 0.45 * fwd;
  out << fmt::format(
      "<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"black\" "
      "stroke-width=\"2.5\"/>\n",
      v.X(a.x()), v.Y(a.y()), v.X(b.x()), v.Y(b.y()));
  const P2 l = b - 0.1 * fwd + 0.05 * P2(-fwd.y(), fwd.x()),
           r = b - 0.1 * fwd - 0.05 * P2(-fwd.y(), fwd.x());
  out << fmt::format("<polygon points=\"{}\" fill=\"black\"/>\n", v.points({b, l, r}));
  if (sc.see_target) {
    out << fmt::format(
        "<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"{:.1f}\" fill=\"#d62728\"><title>target "
        "({:.2f}, {:.2f}, {:.2f})</title></circle>\n",
        v.X(sc.target_W.x()), v.Y(sc.target_W.y()), std::max(4.0, sc.target_radius * scale),
        sc.target_W.x(), sc.target_W.y(), sc.target_W.z());
  }
  if (sc.reach) {
    // Magenta as in the viewer; the circle is the tolerance, at least 5 px so that it shows.
    const Eigen::Vector3d& r = sc.reach->xyz_W;
    const double cx = v.X(r.x()), cy = v.Y(r.y()), k = 6;
    out << fmt::format(
        "<g id=\"reach\" stroke=\"#b000c8\" stroke-width=\"2\"><title>reach point ({:.2f}, {:.2f}, "
        "{:.2f}), {} hand, tolerance {:.3f} m</title><circle cx=\"{:.1f}\" cy=\"{:.1f}\" "
        "r=\"{:.1f}\" fill=\"none\"/><line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" "
        "y2=\"{:.1f}\"/><line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\"/></g>\n",
        r.x(), r.y(), r.z(), scene::toString(sc.reach->hand), sc.reach->tolerance, cx, cy,
        std::max(5.0, sc.reach->tolerance * scale), cx - k, cy - k, cx + k, cy + k, cx - k, cy + k,
        cx + k, cy - k);
  }
  // Scale bar and caption.
  const double y0 = H - 15;
  out << fmt::format(
      "<line x1=\"20\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"black\" "
      "stroke-width=\"3\"/>\n",
      y0, 20 + scale, y0);
  out << fmt::format(
      "<text x=\"{:.1f}\" y=\"{:.1f}\" font-family=\"sans-serif\" font-size=\"13\">1 m</text>\n",
      26 + scale, y0 + 5);
  out << fmt::format(
      "<text x=\"{:.1f}\" y=\"{:.1f}\" font-family=\"sans-serif\" font-size=\"13\">{}: final (x "
      "{:.2f}, y {:.2f}, "
      "theta {:.1f} deg, {}), {} samples; dashed = overhead</text>\n",
      90 + scale, y0 + 5, sc.name, fin.x, fin.y, fin.theta * 180 / M_PI,
      manikin::toString(fin.body.posture), traj.size());
  out << "</svg>\n";
}

}  // namespace mkp::report
