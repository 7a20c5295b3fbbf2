#pragma once
// glTF 2.0 export of a run's scene and final posture, for Blender, web viewers and DMU tools.
//
// Node tree (names are what a user looks for, so they are the project's own):
//   <scene name>     root; rotation -90 deg about x: our world is z up, glTF is y up
//     parts          one child per obstacle, named exactly as the scene's obstacle, its mesh in
//                    world coordinates (identity transform)
//     manikin        transform X_WT (trunk frame T: floor under the pelvis, y_T forward)
//       <member>     one child per manikin member (mkp::manikin::Manikin::members() names:
//                    pelvis, trunk, neck, head, upper_arm_l, ...), transform X_TM with the body
//                    (arms, trunk flexion, pelvis drop), mesh in M
//     target         a sphere of the target's radius, translated to the target point; absent
//                    for a reach alone (nothing to see)
//     reach          when the task has a reach: a sphere of the reach tolerance at the reach
//                    point (the hand's grasp point is to be within it)
//     vision_cone    the faceted cone the solve predicate tests (task::makeVisionCone); absent
//                    when the eye is at the target (no cone) and for a reach alone
// Metres (glTF's unit). One material per kind: manikin, part, target, vision_cone (translucent),
// reach.
// No normals: glTF viewers then shade flat, which suits CAD facets and the capsules alike.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>

#include "mkp/manikin/manikin.hpp"
#include "mkp/scene/scene.hpp"

namespace mkp::gltf_export {

/// Thrown when a file cannot be written; what() is one line naming the file and the problem.
class ExportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What the export draws of a run's end: the manikin's pose and the target as the blackboard
/// holds them (a control command may have moved the target away from the scene's).
struct Posture {
  manikin::TrunkPose pose;
  manikin::HeadAngles head;
  manikin::BodyPose body;      // the arms and the bend; the default is the standing manikin
  double cone_half_angle = 0;  // rad, the state's eps
  Eigen::Vector3d target_W = Eigen::Vector3d::Zero();
  double target_radius = scene::kDefaultTargetRadius;
  std::optional<Eigen::Vector3d> reach_W;  // the task's reach point, when it has one
  /// false for a reach alone (bb::DynamicState::reach_only): no target node, no vision cone.
  bool see_target = true;
  double reach_tolerance = scene::kDefaultReachTolerance;  // m, the reach marker's radius
};

/// The node names the export gives (besides the obstacles' and the members').
inline constexpr const char* kPartsNode = "parts";
inline constexpr const char* kManikinNode = "manikin";
inline constexpr const char* kTargetNode = "target";
inline constexpr const char* kConeNode = "vision_cone";
inline constexpr const char* kReachNode = "reach";

/// Binary (.glb, one file) or JSON (.gltf, with its buffer in <stem>.bin beside it), by the
/// extension (case-insensitive). Throws ExportError for any other extension.
enum class Format { kGlb, kGltf };
Format formatOf(const std::filesystem::path& file);

/// Checks, before a run, that `file` can be written: a known extension, an existing directory,
/// write permission. Throws ExportError (one line) otherwise. Creates nothing.
void checkWritable(const std::filesystem::path& file);

/// What was written, for logs.
struct Written {
  std::size_t nodes = 0;      // every node, the root included
  std::size_t triangles = 0;  // all meshes
  std::uintmax_t bytes = 0;   // the file (and its .bin for .gltf)
};

/// Writes the scene and the posture (stature scene.manikin.stature, cone facets
/// scene.cone.facets). Throws ExportError (one line naming the file) when it cannot; a partly
/// written file is removed.
Written writeGltf(const std::filesystem::path& file, const scene::Scene& scene,
                  const Posture& posture);

/// The root's rotation: glTF (y up) coordinates of a point given in our world (z up). Readers
/// undo it with its inverse.
Eigen::Matrix3d yUpFromZUp();

}  // namespace mkp::gltf_export
