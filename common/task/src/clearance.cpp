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
  // The last answer and the trunk position it was for: the bound depends on the position alone,
  // and the trunk stands still on many ticks (the head turning, the still ticks at the end).
  std::array<double, 3> last_at{std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0};
  double last_value = 0.0;
  std::size_t last_level = 0;  // where the next search starts
  double last_top = 0.0;       // the level the last search stopped at (+inf: the widest, exact)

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

  // The widest free level up to level `top`.
  double widestFreeLevel(const bb::DynamicState& s, std::size_t top) {
    constexpr double kBeyond = std::numeric_limits<double>::infinity();
    prepare(s.z);
    const collision::CollisionEnvironment* env = &model->environment();
    if (has_supports) {
      if (!without_supports) return kBeyond;
      env = &*without_supports;
    }
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = Eigen::Vector3d(s.x, s.y, s.z);
    // Free at a level means free at every narrower one, so the widest free level is one answer
    // however it is searched: from the last answer's level outward (the trunk moves a few
    // millimetres per tick, so the level mostly stays or moves by one: two tests, where a
    // bisection of the eight levels takes four).
    auto free = [&](std::size_t i) { return !collision::collides(*env, levels[i], X, true); };
    std::size_t at = std::min(last_level, top);
    if (free(at)) {
      while (at < top && free(at + 1)) ++at;
    } else {
      do {
        if (at == 0) {
          last_level = 0;
          return 0.0;
        }
        --at;
      } while (!free(at));
    }
    last_level = at;
    return kClearanceLevels[at];
  }
};

Clearance::Clearance(std::shared_ptr<const TaskModel> model) {
  if (!model) throw std::invalid_argument("Clearance needs a task model");
  impl_ = std::make_unique<Impl>(std::move(model));
}
Clearance::~Clearance() = default;
Clearance::Clearance(Clearance&&) noexcept = default;
Clearance& Clearance::operator=(Clearance&&) noexcept = default;

double Clearance::at(const bb::DynamicState& s, double enough) {
  Impl& im = *impl_;
  constexpr double kBeyond = std::numeric_limits<double>::infinity();
  if (im.top_z.empty()) return kBeyond;
  // The last answer serves at the same position when it was exact (below the level its search
  // stopped at) or is enough now.
  if (im.last_at == std::array<double, 3>{s.x, s.y, s.z} &&
      (im.last_value < im.last_top || im.last_value >= enough))
    return im.last_value;
  std::size_t top = 0;  // the first level of at least `enough`, or the widest
  while (top + 1 < kClearanceLevels.size() && kClearanceLevels[top] < enough) ++top;
  im.last_at = {s.x, s.y, s.z};
  im.last_top = top + 1 < kClearanceLevels.size() ? kClearanceLevels[top] : kBeyond;
  im.last_value = im.widestFreeLevel(s, top);
  return im.last_value;
}

}  // namespace mkp::task
