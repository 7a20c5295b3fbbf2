#pragma once
// A solid of vertical prisms stacked along z, each a convex polygon extruded over its z range,
// tested against the environment as a solid by a test of its own rather than as a mesh through
// FCL's two trees. The manikin's rotation envelope is such a solid (task/envelope.hpp): the
// navigator tests it in every floor cell it considers and the master's clearance at every tick,
// where FCL's descent of the envelope's tree cost 8-17 us a query in the bench rooms.
//
// The test is exact: a triangle meets a prism P x [z0, z1] exactly when the part of it between z0
// and z1, projected on the floor, meets the polygon P (a convex-convex test in the plane, by
// separating axes). So the answer is that of collides() on the stack's boundary mesh with
// containment detected, wherever the latter is exact: touching counts, an obstacle wholly inside
// the stack meets it (where the mesh test needs its probe vertex inside), and with
// detect_containment a stack wholly inside an obstacle is reported (parity rays, as collides()).
// Translation only: the stack keeps its axes along the world's (the envelope is the same at every
// heading).
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "mkp/collision/collision_geometry.hpp"

namespace mkp::collision {

class PrismStack {
 public:
  struct Layer {
    double z_bottom = 0.0, z_top = 0.0;    ///< m, in the stack's frame
    std::vector<Eigen::Vector2d> section;  ///< convex polygon, counter-clockwise, >= 3 vertices
  };
  /// Throws std::invalid_argument on no layer, a non-finite value, z_top < z_bottom, or a section
  /// that is not a convex counter-clockwise polygon of at least 3 vertices.
  explicit PrismStack(std::vector<Layer> layers);

  [[nodiscard]] const std::vector<Layer>& layers() const { return layers_; }
  /// Box round the stack in its own frame.
  [[nodiscard]] const Eigen::AlignedBox3d& box() const { return box_; }

  /// Per layer, its section's edge normals (unit, outward) and the extent of the section along
  /// each (min, max): the separating axes of the test.
  struct Axes {
    std::vector<Eigen::Vector2d> normal;
    std::vector<double> lo, hi;
  };
  [[nodiscard]] const std::vector<Axes>& axes() const { return axes_; }

 private:
  std::vector<Layer> layers_;
  std::vector<Axes> axes_;
  Eigen::AlignedBox3d box_;
};

/// Whether the stack, translated by `at` (world frame), meets an obstacle (touching counts) or,
/// with detect_containment, lies wholly inside one.
[[nodiscard]] bool collides(const CollisionEnvironment& env, const PrismStack& stack,
                            const Eigen::Vector3d& at, bool detect_containment);
/// The same as if the obstacles with a non-zero entry in `ignored` (one per obstacle of `env`)
/// were not in the environment: the same answer as collides() on an environment built without
/// them, without building it (the clearance leaves out the surfaces under the feet this way).
/// Throws std::invalid_argument when `ignored` has not one entry per obstacle.
[[nodiscard]] bool collides(const CollisionEnvironment& env, const PrismStack& stack,
                            const Eigen::Vector3d& at, bool detect_containment,
                            const std::vector<std::uint8_t>& ignored);

}  // namespace mkp::collision
