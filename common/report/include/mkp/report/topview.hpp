#pragma once
// SVG top view of a run: world x to the right, world y up (the floor seen from above), metres.
// Drawn: each obstacle's footprint as the convex hull of its vertices projected on the floor
// (so an opening in a plate, e.g. the trap-door hole, is not shown; obstacles entirely above
// 1.2 m are drawn dashed as "overhead"), the target, the waypoints, the trunk's path, the final
// manikin (every member's projected hull, posed with its body: arms, stoop, pelvis drop) with a
// forward arrow (y_T), the final vision cone (projected hull of its vertices), the task's reach
// point when the scene has one (a cross in a circle of its tolerance) and a 1 m scale bar. A
// scene with a reach alone (scene::Scene::see_target false) asks no view: no target, no cone.
#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include "mkp/manikin/body.hpp"
#include "mkp/scene/scene.hpp"

namespace mkp::report {

/// One trajectory sample (a line of the server's JSON-lines trajectory).
struct PoseSample {
  double x = 0, y = 0, theta = 0, z = 0, alpha = 0, beta = 0, theta_b = 0, eps = 0;
  /// The line's "body" (master::bodyFields); a line without one has the resting body.
  manikin::BodyPose body;
};

/// Reads the server's trajectory file. Throws std::runtime_error naming the file and line.
std::vector<PoseSample> readTrajectory(const std::filesystem::path& file);

/// Writes the SVG. With an empty trajectory the start pose of the scene is drawn.
void writeTopView(std::ostream& out, const scene::Scene& scene,
                  const std::vector<PoseSample>& trajectory);

}  // namespace mkp::report
