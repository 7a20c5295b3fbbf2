#pragma once
// Where a control value may put things: the scene's extent (every obstacle, the manikin at its
// start pose up to its stature, the scene's own target and waypoints) plus a margin. One check for
// every path that moves the target or adds an intermediate target (bbctl, the viewer, the operator
// agent, agent proposals), so that no value can drive an agent's geometry to overflow.

#include <string>

#include "mkp/scene/scene.hpp"

namespace mkp::master {

/// An axis-aligned box in world coordinates (metres), margin included.
struct WorldBounds {
  double min[3];
  double max[3];
  double margin;  // how far beyond the scene's extent the box reaches (for the messages)
};

inline constexpr double kWorldMargin = 5.0;  // m: room to walk around the mock-up, no more

/// The scene's extent grown by `margin` on every side.
WorldBounds worldBounds(const scene::Scene& scene, double margin = kWorldMargin);

/// Empty when (x, y) is a valid intermediate target on the floor; else one line naming the value
/// and the limits ("waypoint x = 1e+300 m is outside [-5, 10.25] m (the scene bounds ...)").
std::string validateFloorPoint(const WorldBounds& bounds, double x, double y,
                               const char* what = "waypoint");

/// Empty when (x, y, z) is a valid target; else one line as for validateFloorPoint.
std::string validateTarget(const WorldBounds& bounds, double x, double y, double z,
                           const char* what = "target");

}  // namespace mkp::master
