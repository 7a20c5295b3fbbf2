#include "mkp/task/clearance.hpp"

#include <array>
#include <optional>
#include <stdexcept>
#include <vector>

#include "mkp/collision/collision_line.hpp"
#include "mkp/task/envelope.hpp"

namespace mkp::task {

namespace {
std::vector<manikin::HeadAngles> headCorners(const scene::HeadLimits& l) {
  std::vector<manikin::HeadAngles> out;
  for (const double a : {l.alpha_min, 0.0, l.alpha_max})
    for (const double b : {l.beta_min, 0.0, l.beta_max})
      for (const double t : {l.theta_min, 0.0, l.theta_max}) out.push_back({a, b, t});
  return out;
}
}  // namespace

struct Clearance::Impl {
  std::shared_ptr<const TaskModel> model;
  std::vector<collision::CollisionBody> levels;  // the envelope widened by kLevels[i]
  std::vector<double> top_z;                     // per obstacle, its highest vertex
  // The environment without the supports at `built_for_z` (see the header); unset when there is
  // no support there (the model's own environment serves) or nothing but supports.
  double built_for_z = std::numeric_limits<double>::quiet_NaN();
  bool has_supports = false;
  std::optional<collision::CollisionEnvironment> without_supports;

  explicit Impl(std::shared_ptr<const TaskModel> m) : model(std::move(m)) {
    const EnvelopeProfile profile =
        envelopeProfile(model->manikin(), headCorners(model->params().head_limits));
    for (const double w : kClearanceLevels) levels.emplace_back(envelopeMesh(profile, w, w));
    const auto& mesh = model->environmentMesh();
    top_z.assign(model->obstacleCount(), -std::numeric_limits<double>::infinity());
    for (std::size_t o = 0; o < top_z.size(); ++o) {
      for (const std::uint32_t t : model->obstacleTriangles(o)) {
        for (const std::uint32_t v : mesh.triangles[t])
          top_z[o] = std::max(top_z[o], mesh.vertices[v].z());
      }
    }
  }

  void prepare(double z) {
    if (z == built_for_z) return;
    built_for_z = z;
    const double bottom = z + kSupportTolerance;
    std::vector<bool> support(top_z.size());
    has_supports = false;
    for (std::size_t o = 0; o < top_z.size(); ++o) {
      support[o] = top_z[o] <= bottom;
      has_supports = has_supports || support[o];
    }
    without_supports.reset();
    if (!has_supports) return;
    const auto& env = model->environmentMesh();
    mesh::TriMesh kept;
    std::vector<std::uint32_t> obstacle_of;
    for (std::size_t o = 0; o < top_z.size(); ++o) {
      if (support[o]) continue;
      for (const std::uint32_t t : model->obstacleTriangles(o)) {
        const auto first = static_cast<std::uint32_t>(kept.vertices.size());
        for (const std::uint32_t v : env.triangles[t]) kept.vertices.push_back(env.vertices[v]);
        kept.triangles.push_back({first, first + 1, first + 2});
        obstacle_of.push_back(static_cast<std::uint32_t>(o));
      }
    }
    if (!kept.triangles.empty()) without_supports.emplace(kept, std::move(obstacle_of));
  }
};

Clearance::Clearance(std::shared_ptr<const TaskModel> model) {
  if (!model) throw std::invalid_argument("Clearance needs a task model");
  impl_ = std::make_unique<Impl>(std::move(model));
}
Clearance::~Clearance() = default;
Clearance::Clearance(Clearance&&) noexcept = default;
Clearance& Clearance::operator=(Clearance&&) noexcept = default;

double Clearance::at(const bb::DynamicState& s) {
  Impl& im = *impl_;
  constexpr double kBeyond = std::numeric_limits<double>::infinity();
  if (im.top_z.empty()) return kBeyond;
  im.prepare(s.z);
  const collision::CollisionEnvironment* env = &im.model->environment();
  if (im.has_supports) {
    if (!im.without_supports) return kBeyond;
    env = &*im.without_supports;
  }
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(s.x, s.y, s.z);
  // Free at a level means free at every narrower one: bisection for the widest free level.
  auto free = [&](std::size_t i) { return !collision::collides(*env, im.levels[i], X, true); };
  if (!free(0)) return 0.0;
  std::size_t lo = 0, hi = kClearanceLevels.size();  // free(lo); hi: not known free
  while (hi - lo > 1) {
    const std::size_t mid = (lo + hi) / 2;
    (free(mid) ? lo : hi) = mid;
  }
  return kClearanceLevels[lo];
}

}  // namespace mkp::task
