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
  std::vector<collision::PrismStack> levels;  // the envelope widened by kClearanceLevels[i]
  // slack[i][j], i > j: the least, over the layers, of level i's radius less level j's. Level j's
  // envelope moved sideways by less than that lies inside level i's where it was (every section
  // is the same 16-gon about the trunk axis: a polygon with inradius r moved by t lies inside the
  // one with inradius r + |t|), so level i free there proves level j free here.
  std::vector<std::vector<double>> slack;
  std::vector<double> top_z;  // per obstacle, its highest vertex
  // The supports at `built_for_z` (see the header), left out of the queries: one flag per
  // obstacle (the tests skip them rather than a copy of the environment built without them,
  // which cost a tree build per run: a quarter of a fuselage room's run).
  double built_for_z = std::numeric_limits<double>::quiet_NaN();
  bool has_supports = false;
  bool only_supports = false;
  std::vector<std::uint8_t> supports;
  // The last answer and the trunk position it was for: the bound depends on the position alone,
  // and the trunk stands still on many ticks (the head turning, the still ticks at the end).
  std::array<double, 3> last_at{std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0};
  double last_value = 0.0;
  double last_top = 0.0;  // the level the last search stopped at (+inf: the widest, exact)
  // Where the last search ran, and the widest level it found free there (-1: none): the trunk
  // walks a few millimetres per tick, so the slack between two levels answers many ticks without
  // a test, and the next search starts from that level.
  std::array<double, 3> anchor_at{std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0};
  int anchor_level = -1;
  // Where a test one level beyond the search's top (for slack) last failed: not tried again
  // within kProbeAgain of it.
  std::array<double, 3> probe_failed_at{std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0};
  static constexpr double kProofMargin = 1e-6;  // m, kept off touching
  static constexpr double kProbeAgain = 0.05;   // m

  explicit Impl(std::shared_ptr<const TaskModel> m) : model(std::move(m)) {
    const EnvelopeProfile profile =
        envelopeProfile(model->manikin(), headCorners(model->params().head_limits));
    std::vector<std::vector<double>> radii;
    for (const double w : kClearanceLevels) {
      levels.push_back(envelopePrisms(profile, w, w));
      radii.push_back(envelopeRadii(profile, w));
    }
    slack.assign(levels.size(), std::vector<double>(levels.size(), 0.0));
    for (std::size_t i = 0; i < levels.size(); ++i) {
      for (std::size_t j = 0; j < i; ++j) {
        double least = std::numeric_limits<double>::infinity();
        for (std::size_t l = 0; l < radii[i].size(); ++l)
          least = std::min(least, radii[i][l] - radii[j][l]);
        slack[i][j] = std::max(0.0, least);
      }
    }
    top_z.assign(model->obstacleCount(), -std::numeric_limits<double>::infinity());
    for (std::size_t o = 0; o < top_z.size(); ++o) {
      const Eigen::AlignedBox3d box = model->environment().obstacleBox(o);
      if (!box.isEmpty()) top_z[o] = box.max().z();
    }
  }

  void prepare(double z) {
    if (z == built_for_z) return;
    built_for_z = z;
    const double bottom = z + kSupportTolerance;
    supports.assign(top_z.size(), 0);
    has_supports = false;
    only_supports = true;
    for (std::size_t o = 0; o < top_z.size(); ++o) {
      supports[o] = top_z[o] <= bottom ? 1 : 0;
      has_supports = has_supports || supports[o];
      only_supports = only_supports && supports[o];
    }
  }

  static double sidewaysFrom(const std::array<double, 3>& a, const bb::DynamicState& s) {
    return a[2] == s.z ? std::hypot(s.x - a[0], s.y - a[1])
                       : std::numeric_limits<double>::infinity();
  }

  // The widest level free by the anchor's slack alone (-1: none).
  [[nodiscard]] int provenFree(const bb::DynamicState& s) const {
    if (anchor_level < 0) return -1;
    const double moved = sidewaysFrom(anchor_at, s);
    if (moved == 0.0) return anchor_level;
    for (int j = anchor_level - 1; j >= 0; --j) {
      if (moved + kProofMargin <
          slack[static_cast<std::size_t>(anchor_level)][static_cast<std::size_t>(j)])
        return j;
    }
    return -1;
  }

  // The widest free level up to level `top` (-1: not even the narrowest).
  int widestFreeLevel(const bb::DynamicState& s, std::size_t top) {
    const int proven = provenFree(s);
    if (proven >= static_cast<int>(top)) return static_cast<int>(top);
    const collision::CollisionEnvironment& env = model->environment();
    static const std::vector<std::uint8_t> kNone;
    const std::vector<std::uint8_t>& ignored = has_supports ? supports : kNone;
    const Eigen::Vector3d trunk(s.x, s.y, s.z);
    auto free = [&](int i) {
      return i <= proven ||
             !collision::collides(env, levels[static_cast<std::size_t>(i)], trunk, true, ignored);
    };
    // Free at a level means free at every narrower one, so the widest free level is one answer
    // however it is searched: from the last answer's level outward (the trunk moves a few
    // millimetres per tick, so the level mostly stays or moves by one), never below what the
    // anchor proves.
    int at = std::max(std::min(std::max(anchor_level, 0), static_cast<int>(top)), proven);
    if (at >= 0 && free(at)) {
      while (at < static_cast<int>(top) && free(at + 1)) ++at;
    } else {
      do --at;
      while (at >= 0 && !free(at));
    }
    anchor_at = {s.x, s.y, s.z};
    anchor_level = at;
    // Free up to the top asked for: one level beyond it, free, gives the next ticks their slack
    // (not tried again near where it last failed).
    if (at == static_cast<int>(top) && top + 1 < levels.size() &&
        !(sidewaysFrom(probe_failed_at, s) < kProbeAgain)) {
      if (free(at + 1)) {
        anchor_level = at + 1;
      } else {
        probe_failed_at = {s.x, s.y, s.z};
      }
    }
    return at;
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
  im.prepare(s.z);
  if (im.only_supports) return kBeyond;  // nothing but supports
  // The last answer serves at the same position when it was exact (below the level its search
  // stopped at) or is enough now.
  if (im.last_at == std::array<double, 3>{s.x, s.y, s.z} &&
      (im.last_value < im.last_top || im.last_value >= enough))
    return im.last_value;
  std::size_t top = 0;  // the first level of at least `enough`, or the widest
  while (top + 1 < kClearanceLevels.size() && kClearanceLevels[top] < enough) ++top;
  im.last_at = {s.x, s.y, s.z};
  im.last_top = top + 1 < kClearanceLevels.size() ? kClearanceLevels[top] : kBeyond;
  const int level = im.widestFreeLevel(s, top);
  im.last_value = level < 0 ? 0.0 : kClearanceLevels[static_cast<std::size_t>(level)];
  return im.last_value;
}

}  // namespace mkp::task
