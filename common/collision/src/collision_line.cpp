#include "mkp/collision/collision_line.hpp"

#include <fcl/narrowphase/detail/primitive_shape_algorithm/triangle_distance.h>
#include <fcl/narrowphase/detail/traversal/collision/intersect.h>

#include <algorithm>
#include <array>
#include <functional>
#include <limits>
#include <queue>
#include <stdexcept>
#include <string>

#include "collision_impl.hpp"
#include "mkp/collision/triangle_intersection.hpp"
#include "pair_traversal.hpp"

namespace mkp::collision {
namespace {

using detail::Bvh;
using detail::EnvironmentImpl;

// A box round the body's vertices at pose X, from their box in the body's frame: it holds the
// posed vertices' own box (with a margin for their other roundings) without posing them.
Eigen::AlignedBox3d outerBox(const Eigen::AlignedBox3d& box_M, const Eigen::Isometry3d& X) {
  const Eigen::Vector3d c_W = X * box_M.center(), h_M = 0.5 * box_M.sizes();
  const double pad = 1e-9 * (1.0 + c_W.cwiseAbs().maxCoeff() + h_M.maxCoeff());
  const Eigen::Vector3d h_W = X.linear().cwiseAbs() * h_M + Eigen::Vector3d::Constant(pad);
  return {c_W - h_W, c_W + h_W};
}

// Whether an obstacle and the body can hold one another at all (the cheap necessary conditions of
// containment): the obstacle's solid (its box `solid`, empty when it bounds none) holds the body
// only if it holds the body's first vertex `first_W`, and the body holds the obstacle (its box
// `box`) only if `outer_W`, a box round the body, does.
bool containmentPossibleFor(const Eigen::AlignedBox3d& solid, const Eigen::AlignedBox3d& box,
                            const Eigen::Vector3d& first_W, const Eigen::AlignedBox3d& outer_W) {
  if (box.isEmpty()) return false;
  return (!solid.isEmpty() && solid.contains(first_W)) || outer_W.contains(box);
}

// The body at its pose: BVH in frame M (none for the small bodies tested without one), pose, and
// its vertices in W, each posed when first asked for: a query that meets nothing poses none.
class PosedBody {
 public:
  const Bvh* bvh = nullptr;
  fcl::Transform3d X_WM = fcl::Transform3d::Identity();
  const std::vector<std::array<std::uint32_t, 3>>* triangles = nullptr;

  PosedBody(const Bvh* bvh_in, const Eigen::Isometry3d& X, const mesh::TriMesh& mesh_M,
            const Eigen::AlignedBox3d* box_M = nullptr)
      : bvh(bvh_in),
        triangles(&mesh_M.triangles),
        X_(X),
        mesh_M_(&mesh_M),
        box_M_(box_M),
        p_W_(mesh_M.vertices.size()),
        posed_(mesh_M.vertices.size(), 0) {
    X_WM.matrix() = X.matrix();
  }
  [[nodiscard]] const Eigen::Vector3d& vertex(std::size_t j) const {
    if (!posed_[j]) {
      p_W_[j] = X_ * mesh_M_->vertices[j];
      posed_[j] = 1;
    }
    return p_W_[j];
  }
  [[nodiscard]] bool posed(std::size_t j) const { return posed_[j] != 0; }
  [[nodiscard]] std::size_t vertexCount() const { return p_W_.size(); }
  [[nodiscard]] const Eigen::AlignedBox3d& box_W() const {
    if (!boxed_) {
      for (std::size_t j = 0; j < p_W_.size(); ++j) box_W_.extend(vertex(j));
      boxed_ = true;
    }
    return box_W_;
  }
  /// A box holding box_W(), posing no vertex when the body's own box was given.
  [[nodiscard]] Eigen::AlignedBox3d outerBox_W() const {
    return box_M_ != nullptr ? outerBox(*box_M_, X_) : box_W();
  }
  [[nodiscard]] Triangle3 triangle(std::size_t i) const {
    const auto& t = (*triangles)[i];
    return {vertex(t[0]), vertex(t[1]), vertex(t[2])};
  }

 private:
  Eigen::Isometry3d X_;
  const mesh::TriMesh* mesh_M_;
  const Eigen::AlignedBox3d* box_M_;
  mutable std::vector<Eigen::Vector3d> p_W_;
  mutable std::vector<unsigned char> posed_;
  mutable Eigen::AlignedBox3d box_W_;
  mutable bool boxed_ = false;
};

void checkPose(const Eigen::Isometry3d& X_WM) {
  if (!X_WM.matrix().allFinite()) {
    throw std::invalid_argument("mkp::collision: pose X_WM is not finite");
  }
}

// Crossing part: fills length, pairs, per-obstacle lengths, segments; adds dl/dp_W(vertex j)
// to column j of G when G is given.
void crossingLine(const EnvironmentImpl& env, const PosedBody& body, const QueryOptions& options,
                  CollisionLine& out, Eigen::Matrix3Xd* G) {
  out.length_per_obstacle.assign(env.obstacle_count, 0.0);
  const std::size_t max_pairs = std::max<std::size_t>(options.max_pairs, 1);
  out.truncated =
      detail::forEachOverlappingLeafPair(env, *body.bvh, body.X_WM, [&](int env_id, int body_id) {
        const auto body_tri = static_cast<std::size_t>(body_id);
        const auto env_tri = static_cast<std::size_t>(env_id);
        const auto seg = intersectTriangles(body.triangle(body_tri), env.triangle(env_tri));
        if (!seg) return false;
        const double len = seg->length();
        if (!(len > 0.0)) return false;
        const std::uint32_t obstacle = env.obstacle_of_triangle[env_tri];
        out.length += len;
        out.length_per_obstacle[obstacle] += len;
        ++out.pairs;
        if (options.keep_segments) {
          out.segments.push_back({seg->a.p_W, seg->b.p_W, static_cast<std::uint32_t>(body_tri),
                                  static_cast<std::uint32_t>(env_tri), obstacle});
        }
        if (G != nullptr && !std::binary_search(options.gradient_skip.begin(),
                                                options.gradient_skip.end(), obstacle)) {
          const auto g = segmentLengthGradient(*seg);
          const auto& t = (*body.triangles)[body_tri];
          for (int k = 0; k < 3; ++k) G->col(t[k]) += g[k];
        }
        return out.pairs >= max_pairs;
      });
}

// Whether any body triangle crosses an environment triangle with a segment of positive length:
// the first such pair ends the descent.
bool anyCrossing(const EnvironmentImpl& env, const PosedBody& body) {
  return detail::forEachOverlappingLeafPair(
      env, *body.bvh, body.X_WM, [&](int env_id, int body_id) {
        const auto seg = intersectTriangles(body.triangle(static_cast<std::size_t>(body_id)),
                                            env.triangle(static_cast<std::size_t>(env_id)));
        return seg && seg->length() > 0.0;
      });
}

bool bodyContainsPoint(const PosedBody& body, const Eigen::Vector3d& p_W) {
  int votes = 0;
  for (const Eigen::Vector3d& d : detail::parityDirections()) {
    int hits = 0;
    for (std::size_t i = 0; i < body.triangles->size(); ++i) {
      const Triangle3 T = body.triangle(i);
      if (detail::rayHitsTriangle(p_W, d, T[0], T[1], T[2])) ++hits;
    }
    votes += hits % 2;
  }
  return votes >= 2;
}

// Containment for the obstacles with zero crossing length; fills inside / inside_obstacles.
void containment(const EnvironmentImpl& env, const PosedBody& body, CollisionLine& out) {
  std::vector<std::uint32_t> body_inside_candidates;
  if (body.vertexCount() == 0) return;
  // Cheap necessary conditions first, so that a clear body is posed no further than its crossing
  // test needed.
  const Eigen::Vector3d& first_W = body.vertex(0);
  const Eigen::AlignedBox3d outer_W = body.outerBox_W();
  // The body can lie inside an obstacle's solid only (solid_box: empty for a skin or a lining);
  // an obstacle of any kind can lie inside the body.
  for (std::uint32_t k = 0; k < env.obstacle_count; ++k) {
    const Eigen::AlignedBox3d& box = env.obstacle_box[k];
    if (box.isEmpty() || out.length_per_obstacle[k] > 0.0) continue;
    const Eigen::AlignedBox3d& solid = env.solid_box[k];
    if (!solid.isEmpty() && solid.contains(first_W) && solid.contains(body.box_W())) {
      body_inside_candidates.push_back(k);
    } else if (outer_W.contains(box) && body.box_W().contains(box) &&
               bodyContainsPoint(body, env.obstacle_probe[k])) {
      out.inside_obstacles.push_back(k);  // obstacle k inside the body
    }
  }
  if (!body_inside_candidates.empty()) {
    const auto holding = env.holding(body_inside_candidates, body.vertex((*body.triangles)[0][0]));
    out.inside_obstacles.insert(out.inside_obstacles.end(), holding.begin(), holding.end());
  }
  std::sort(out.inside_obstacles.begin(), out.inside_obstacles.end());
  out.inside = !out.inside_obstacles.empty();
}

// Containment alone, for the boolean queries that found no crossing.
bool containedEitherWay(const EnvironmentImpl& env, const PosedBody& body) {
  CollisionLine line;
  line.length_per_obstacle.assign(env.obstacle_count, 0.0);
  containment(env, body, line);
  return line.inside;
}

// containmentPossibleFor over every obstacle, posing one vertex and making no PosedBody (its
// buffers): containedEitherWay is false whenever this is (the boolean queries on a clear body,
// every tick).
bool containmentPossible(const EnvironmentImpl& env, const detail::BodyImpl& b,
                         const Eigen::Isometry3d& X_WM) {
  if (b.mesh_M.vertices.empty()) return false;
  const Eigen::Vector3d first_W = X_WM * b.mesh_M.vertices.front();
  const Eigen::AlignedBox3d outer_W = outerBox(b.box_M, X_WM);
  for (std::uint32_t k = 0; k < env.obstacle_count; ++k) {
    if (containmentPossibleFor(env.solid_box[k], env.obstacle_box[k], first_W, outer_W))
      return true;
  }
  return false;
}

// A body of at most this many triangles, given in world frame and asked only whether it crosses
// the environment (the vision cone, every tick and at every navigator candidate), is tested
// without a tree of its own: building one cost more than the descent.
constexpr std::size_t kSmallBody = 64;

// anyCrossing for such a body: the environment's tree against one box round the body, oriented
// along it (from its first vertex toward the mean of the others: the axis of a cone from its apex;
// an axis-aligned box round a long thin cone crossing a large scene held most of the scene),
// then each environment leaf against the body's triangles whose boxes meet the leaf's. The pairs
// that cross are the same as with a tree (a crossing pair's boxes always overlap), so is the
// answer.
bool anyCrossingSmall(const EnvironmentImpl& env, const mesh::TriMesh& body_W) {
  const std::size_t nb = body_W.triangles.size();
  if (nb == 0 || body_W.vertices.empty() || env.nodes.empty()) return false;
  std::array<Triangle3, kSmallBody> tri;
  std::array<Eigen::AlignedBox3d, kSmallBody> box;
  // Each body triangle's plane (normal, offset) and a margin well above the roundings of the
  // triangle test's own side computation: an environment triangle clearly on one side of the
  // plane cannot cross, and most near a fine mesh's surface are (the cone's box holds a patch of
  // it; a crossing is a band along the plane's cut).
  std::array<Eigen::Vector3d, kSmallBody> normal;
  std::array<double, kSmallBody> offset{}, margin{};
  for (std::size_t i = 0; i < nb; ++i) {
    const auto& t = body_W.triangles[i];
    tri[i] = {body_W.vertices[t[0]], body_W.vertices[t[1]], body_W.vertices[t[2]]};
    box[i] = Eigen::AlignedBox3d(tri[i][0]);
    box[i].extend(tri[i][1]).extend(tri[i][2]);
    normal[i] = (tri[i][1] - tri[i][0]).cross(tri[i][2] - tri[i][0]);
    offset[i] = normal[i].dot(tri[i][0]);
    margin[i] = 1e-9 * normal[i].norm() *
                (1.0 + box[i].max().cwiseAbs().maxCoeff() + box[i].min().cwiseAbs().maxCoeff());
  }
  // The body's oriented box: axes R (columns), centre, half extents.
  const Eigen::Vector3d& first = body_W.vertices.front();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& v : body_W.vertices) mean += v;
  mean /= static_cast<double>(body_W.vertices.size());
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  if ((mean - first).norm() > 1e-12) {
    const Eigen::Vector3d u = (mean - first).normalized();
    const Eigen::Vector3d any =
        std::abs(u.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    const Eigen::Vector3d v = u.cross(any).normalized();
    R.col(0) = u;
    R.col(1) = v;
    R.col(2) = u.cross(v);
  }
  Eigen::AlignedBox3d local;  // the vertices in the box's axes
  for (const auto& p : body_W.vertices) local.extend(Eigen::Vector3d(R.transpose() * p));
  // A margin for the roundings of the projection: the box must hold every vertex.
  const double body_scale =
      1.0 + local.max().cwiseAbs().maxCoeff() + local.min().cwiseAbs().maxCoeff();
  const double pad = 1e-9 * body_scale;
  const Eigen::Vector3d half = 0.5 * local.sizes() + Eigen::Vector3d::Constant(pad);
  const Eigen::Vector3d centre = R * local.center();
  // Each face plane with every vertex of the body on one side (all of them for a convex body,
  // the vision cone) bounds the body: no environment box wholly beyond it can meet the body.
  // This keeps the descent to the boxes near the body instead of all those in its oriented box
  // (a slim cone fills about a quarter of it; on a finely meshed wall beside the cone the rest
  // held most of the leaves visited: the navigator's first plan on a 3 M tank took 1.3-2.4 s).
  std::array<Eigen::Vector3d, kSmallBody> outward;  // u . x <= limit on the body's side
  std::array<double, kSmallBody> limit{};
  std::size_t planes = 0;
  for (std::size_t i = 0; i < nb; ++i) {
    if (!(normal[i].squaredNorm() > 0.0)) continue;  // a degenerate face bounds nothing
    double lo = 0.0, hi = 0.0;
    for (const auto& v : body_W.vertices) {
      const double d = normal[i].dot(v) - offset[i];
      lo = std::min(lo, d);
      hi = std::max(hi, d);
    }
    // The side margin (per unit of coordinate) at the body's coordinates.
    const double m = margin[i] * (1.0 + body_scale);
    if (hi <= m) {
      outward[planes] = normal[i];
      limit[planes++] = offset[i] + m;
    } else if (lo >= -m) {
      outward[planes] = -normal[i];
      limit[planes++] = -offset[i] + m;
    }
  }
  const auto near_body = [&](const Eigen::Vector3d& c, const Eigen::Vector3d& h) {
    for (std::size_t k = 0; k < planes; ++k) {
      // The box's nearest point along u: beyond the plane, the whole box is.
      if (outward[k].dot(c) - outward[k].cwiseAbs().dot(h) > limit[k]) return false;
    }
    return true;
  };
  return detail::forEachLeafInBox(
      env, R, centre, half,
      [&](int leaf) {
        const Triangle3 E = env.triangle(static_cast<std::size_t>(leaf));
        Eigen::AlignedBox3d leaf_box(E[0]);
        leaf_box.extend(E[1]).extend(E[2]);
        for (std::size_t i = 0; i < nb; ++i) {
          if (!box[i].intersects(leaf_box)) continue;
          const double s0 = normal[i].dot(E[0]) - offset[i], s1 = normal[i].dot(E[1]) - offset[i],
                       s2 = normal[i].dot(E[2]) - offset[i];
          const double m = margin[i] * (1.0 + leaf_box.max().cwiseAbs().maxCoeff() +
                                        leaf_box.min().cwiseAbs().maxCoeff());
          if ((s0 > m && s1 > m && s2 > m) || (s0 < -m && s1 < -m && s2 < -m)) continue;
          const auto seg = intersectTriangles(tri[i], E);
          if (seg && seg->length() > 0.0) return true;
        }
        return false;
      },
      near_body);
}

// The BVH of a body given in world frame and rebuilt per call (the vision cone): FCL's cheaper
// fit for the small ones.
std::unique_ptr<detail::Bvh> worldBodyBvh(const mesh::TriMesh& body_W) {
  return detail::buildBvh(body_W, /*fast_fit=*/body_W.triangles.size() <= 64);
}

std::array<double, 3> barycentric(const Triangle3& T, const Eigen::Vector3d& p) {
  const Eigen::Vector3d e1 = T[1] - T[0];
  const Eigen::Vector3d e2 = T[2] - T[0];
  const Eigen::Vector3d d = p - T[0];
  const double d11 = e1.dot(e1), d12 = e1.dot(e2), d22 = e2.dot(e2);
  const double d1 = d.dot(e1), d2 = d.dot(e2);
  const double det = d11 * d22 - d12 * d12;
  if (!(std::abs(det) > 0.0)) return {1.0 / 3, 1.0 / 3, 1.0 / 3};
  const double b1 = (d22 * d1 - d12 * d2) / det;
  const double b2 = (d11 * d2 - d12 * d1) / det;
  return {1.0 - b1 - b2, b1, b2};
}

Eigen::Vector3d unitNormal(const Triangle3& T) {
  const Eigen::Vector3d n = (T[1] - T[0]).cross(T[2] - T[0]);
  const double len = n.norm();
  return len > 0.0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::UnitZ();
}

struct NearestPair {
  double distance = std::numeric_limits<double>::infinity();
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero(), p_WE = Eigen::Vector3d::Zero();
  std::size_t body_triangle = 0, env_triangle = 0;
  bool found = false;
};

// The nearest points between the body's surface and the environment's: a best-first descent of
// the pair of trees ordered by the distance between their boxes (the environment's, and the
// body's oriented boxes bounded in world axes), the triangle pairs measured by FCL. A pair whose
// bound times (1 + rel_err) is no nearer than the best found is not opened.
NearestPair nearestPair(const EnvironmentImpl& env, const PosedBody& body, double rel_err) {
  NearestPair best;
  const Bvh& tree = *body.bvh;
  const int body_nodes = tree.getNumBVs();
  if (body_nodes <= 0 || env.nodes.empty()) return best;
  const Eigen::Matrix3d R = body.X_WM.linear();
  std::vector<Eigen::Vector3d> body_c(static_cast<std::size_t>(body_nodes)),
      body_h(static_cast<std::size_t>(body_nodes));
  std::vector<unsigned char> made(static_cast<std::size_t>(body_nodes), 0);
  auto bodyBox = [&](int ib) {
    const auto i = static_cast<std::size_t>(ib);
    if (!made[i]) {
      const fcl::OBBd& b = tree.getBV(ib).bv.obb;
      body_c[i] = body.X_WM * b.To;
      body_h[i] = (R * b.axis).cwiseAbs() * b.extent;
      made[i] = 1;
    }
  };
  // A lower bound of the distance between the two boxes: the larger of the gap between the
  // world boxes and the gap along the body box's own axes (both separate the boxes' contents).
  auto bound = [&](std::uint32_t ie, int ib) {
    Eigen::Vector3d c, h;
    detail::nodeBox(env.nodes[ie], c, h);
    bodyBox(ib);
    const auto i = static_cast<std::size_t>(ib);
    const Eigen::Vector3d d = c - body_c[i];
    const double world = (d.cwiseAbs() - h - body_h[i]).cwiseMax(0.0).norm();
    const fcl::OBBd& b = tree.getBV(ib).bv.obb;
    const Eigen::Matrix3d axes = R * b.axis;
    const Eigen::Vector3d along = axes.transpose() * d;
    const Eigen::Vector3d env_half = axes.transpose().cwiseAbs() * h;
    const double own = (along.cwiseAbs() - env_half - b.extent).cwiseMax(0.0).norm();
    return std::max(world, own);
  };
  struct Pair {
    double bound;
    std::uint32_t ie;
    int ib;
    bool operator>(const Pair& o) const { return bound > o.bound; }
  };
  std::priority_queue<Pair, std::vector<Pair>, std::greater<>> open;
  open.push({bound(0, 0), 0, 0});
  auto worthOpening = [&](double b) { return b * (1.0 + rel_err) < best.distance; };
  while (!open.empty() && best.distance > 0.0) {
    const Pair p = open.top();
    open.pop();
    if (!worthOpening(p.bound)) break;
    const ModelNode& ne = env.nodes[p.ie];
    const auto& nb = tree.getBV(p.ib);
    const bool le = ne.count > 0, lb = nb.isLeaf();
    if (le && lb) {
      const auto body_tri = static_cast<std::size_t>(nb.primitiveId());
      const Triangle3 B = body.triangle(body_tri);
      for (std::uint32_t k = ne.first; k < ne.first + ne.count; ++k) {
        const std::uint32_t env_tri = env.leaf_triangles[k];
        const Triangle3 E = env.triangle(env_tri);
        Eigen::Vector3d P, Q;
        const double d = fcl::detail::TriangleDistance<double>::triDistance(B[0], B[1], B[2], E[0],
                                                                            E[1], E[2], P, Q);
        if (d < best.distance) {
          best.distance = d;
          best.p_WB = P;
          best.p_WE = Q;
          best.body_triangle = body_tri;
          best.env_triangle = env_tri;
          best.found = true;
        }
      }
      continue;
    }
    Eigen::Vector3d c, h;
    detail::nodeBox(ne, c, h);
    if (lb || (!le && h.squaredNorm() > nb.bv.size())) {
      for (std::uint32_t child : {ne.first, ne.first + 1}) {
        const double b = bound(child, p.ib);
        if (worthOpening(b)) open.push({b, child, p.ib});
      }
    } else {
      for (int child : {nb.leftChild(), nb.rightChild()}) {
        const double b = bound(p.ie, child);
        if (worthOpening(b)) open.push({b, p.ie, child});
      }
    }
  }
  return best;
}

// Fallback: gradient of |p_body - q_env| between the nearest surface points, spread on the
// body's vertices (column j of F is d/dp_W(vertex j)).
void fallbackVertexGradient(const EnvironmentImpl& env, const PosedBody& body,
                            Eigen::Matrix3Xd& F) {
  // 10 % relative tolerance: only a direction is needed, and it keeps the traversal short when
  // the body sits deep inside a large obstacle (many boxes at nearly the same distance).
  const NearestPair nearest = nearestPair(env, body, 0.1);
  if (!nearest.found) return;
  const std::size_t body_tri = nearest.body_triangle, env_tri = nearest.env_triangle;
  const Eigen::Vector3d& p_WB = nearest.p_WB;
  Eigen::Vector3d n = p_WB - nearest.p_WE;
  if (n.norm() > 1e-12) {
    n.normalize();
  } else {
    // Touching: use a face normal. Body inside the obstacle: point into it (-n_env);
    // obstacle inside the body: the body's outward normal.
    const std::uint32_t k = env.obstacle_of_triangle[env_tri];
    const bool obstacle_inside_body = !env.obstacle_box[k].contains(body.box_W());
    n = obstacle_inside_body ? unitNormal(body.triangle(body_tri))
                             : Eigen::Vector3d(-unitNormal(env.triangle(env_tri)));
  }
  const auto beta = barycentric(body.triangle(body_tri), p_WB);
  const auto& t = (*body.triangles)[body_tri];
  for (int k = 0; k < 3; ++k) F.col(t[k]) += beta[k] * n;
}

TwistGradient toTwist(const PosedBody& body, const Eigen::Matrix3Xd& G,
                      const Eigen::Vector3d& p_WC) {
  TwistGradient g;
  for (Eigen::Index j = 0; j < G.cols(); ++j) {
    // A vertex never posed belongs to no crossing triangle: its column is zero.
    if (!body.posed(static_cast<std::size_t>(j))) continue;
    g.v += G.col(j);
    g.w += (body.vertex(static_cast<std::size_t>(j)) - p_WC).cross(G.col(j));
  }
  return g;
}

Eigen::VectorXd toParams(const std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>>& J,
                         const Eigen::Matrix3Xd& G, Eigen::Index k) {
  Eigen::VectorXd g = Eigen::VectorXd::Zero(k);
  if (k == 0) return g;
  for (std::size_t j = 0; j < J.size(); ++j) {
    g.noalias() += J[j].transpose() * G.col(static_cast<Eigen::Index>(j));
  }
  return g;
}

}  // namespace

CollisionLine collisionLine(const CollisionEnvironment& env, const CollisionBody& body,
                            const Eigen::Isometry3d& X_WM, const QueryOptions& options) {
  checkPose(X_WM);
  const PosedBody posed(body.impl().bvh.get(), X_WM, body.impl().mesh_M, &body.impl().box_M);
  CollisionLine out;
  crossingLine(env.impl(), posed, options, out, nullptr);
  if (options.detect_containment) containment(env.impl(), posed, out);
  return out;
}

RigidCollisionLine collisionLineRigid(const CollisionEnvironment& env, const CollisionBody& body,
                                      const Eigen::Isometry3d& X_WM, const Eigen::Vector3d& p_WC,
                                      const QueryOptions& options) {
  checkPose(X_WM);
  if (!p_WC.allFinite()) throw std::invalid_argument("collisionLineRigid: p_WC is not finite");
  const PosedBody posed(body.impl().bvh.get(), X_WM, body.impl().mesh_M, &body.impl().box_M);
  RigidCollisionLine out;
  Eigen::Matrix3Xd G = Eigen::Matrix3Xd::Zero(3, static_cast<Eigen::Index>(posed.vertexCount()));
  crossingLine(env.impl(), posed, options, out, &G);
  out.gradient = toTwist(posed, G, p_WC);
  if (options.detect_containment) {
    containment(env.impl(), posed, out);
    if (out.inside) {
      G.setZero();
      fallbackVertexGradient(env.impl(), posed, G);
      out.fallback_gradient = toTwist(posed, G, p_WC);
    }
  }
  return out;
}

GeneralCollisionLine collisionLineGeneral(
    const CollisionEnvironment& env, const mesh::TriMesh& body_W,
    const std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>>& J_W, const QueryOptions& options) {
  detail::validateMesh(body_W, "collisionLineGeneral");
  Eigen::Index k = 0;
  if (!J_W.empty()) {
    if (J_W.size() != body_W.vertices.size()) {
      throw std::invalid_argument("collisionLineGeneral: J_W has " + std::to_string(J_W.size()) +
                                  " entries for " + std::to_string(body_W.vertices.size()) +
                                  " vertices");
    }
    k = J_W.front().cols();
    for (std::size_t j = 0; j < J_W.size(); ++j) {
      if (J_W[j].cols() != k) {
        throw std::invalid_argument("collisionLineGeneral: J_W[" + std::to_string(j) + "] has " +
                                    std::to_string(J_W[j].cols()) + " columns, J_W[0] has " +
                                    std::to_string(k));
      }
    }
  }
  const auto bvh = worldBodyBvh(body_W);
  const PosedBody posed(bvh.get(), Eigen::Isometry3d::Identity(), body_W);
  GeneralCollisionLine out;
  Eigen::Matrix3Xd G = Eigen::Matrix3Xd::Zero(3, static_cast<Eigen::Index>(posed.vertexCount()));
  crossingLine(env.impl(), posed, options, out, k > 0 ? &G : nullptr);
  out.gradient = toParams(J_W, G, k);
  out.fallback_gradient = Eigen::VectorXd::Zero(k);
  if (options.detect_containment) {
    containment(env.impl(), posed, out);
    if (out.inside && k > 0) {
      G.setZero();
      fallbackVertexGradient(env.impl(), posed, G);
      out.fallback_gradient = toParams(J_W, G, k);
    }
  }
  return out;
}

bool lineCollides(const CollisionEnvironment& env, const mesh::TriMesh& body_W,
                  bool detect_containment) {
  detail::validateMesh(body_W, "lineCollides");
  if (body_W.triangles.size() <= kSmallBody) {
    if (anyCrossingSmall(env.impl(), body_W)) return true;
    return detect_containment &&
           containedEitherWay(env.impl(),
                              PosedBody(nullptr, Eigen::Isometry3d::Identity(), body_W));
  }
  const auto bvh = worldBodyBvh(body_W);
  const PosedBody posed(bvh.get(), Eigen::Isometry3d::Identity(), body_W);
  if (anyCrossing(env.impl(), posed)) return true;
  return detect_containment && containedEitherWay(env.impl(), posed);
}

bool collides(const CollisionEnvironment& env, const CollisionBody& body,
              const Eigen::Isometry3d& X_WM, bool detect_containment) {
  checkPose(X_WM);
  const detail::BodyImpl& b = body.impl();
  const PosedBody posed(b.bvh.get(), X_WM, b.mesh_M, &b.box_M);
  // FCL's triangle test, as fcl::collide runs it: touching and coplanar contact count.
  const bool crossing =
      detail::forEachOverlappingLeafPair(env.impl(), *b.bvh, X_WM, [&](int env_id, int body_id) {
        const Triangle3 B = posed.triangle(static_cast<std::size_t>(body_id));
        const Triangle3 E = env.impl().triangle(static_cast<std::size_t>(env_id));
        return fcl::detail::Intersect<double>::intersect_Triangle(B[0], B[1], B[2], E[0], E[1],
                                                                  E[2]);
      });
  if (crossing) return true;
  return detect_containment && containmentPossible(env.impl(), b, X_WM) &&
         containedEitherWay(env.impl(), posed);
}

DistanceResult minimumDistance(const CollisionEnvironment& env, const CollisionBody& body,
                               const Eigen::Isometry3d& X_WM) {
  checkPose(X_WM);
  const detail::BodyImpl& b = body.impl();
  const PosedBody posed(b.bvh.get(), X_WM, b.mesh_M, &b.box_M);
  const NearestPair nearest = nearestPair(env.impl(), posed, 0.0);
  DistanceResult out;
  if (!nearest.found) return out;
  out.distance = std::max(0.0, nearest.distance);
  out.p_WB = nearest.p_WB;
  out.p_WE = nearest.p_WE;
  out.body_triangle = static_cast<std::uint32_t>(nearest.body_triangle);
  out.env_triangle = static_cast<std::uint32_t>(nearest.env_triangle);
  out.obstacle = env.impl().obstacle_of_triangle[out.env_triangle];
  return out;
}

}  // namespace mkp::collision
