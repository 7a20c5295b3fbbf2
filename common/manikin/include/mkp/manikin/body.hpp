#pragma once
// The manikin's body pose: arm joint angles, trunk flexion, pelvis drop and the leg posture, with
// the joint limits that bound them. Frames as in manikin.hpp (T trunk frame on the floor, x_T to
// the manikin's right, y_T forward, z_T up; U the upper-body frame, see Manikin::X_TU).

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace mkp::manikin {

enum class Side : std::uint32_t { kLeft = 0, kRight = 1 };
enum class Posture : std::uint32_t { kStand = 0, kStoop, kSquat, kKneel };

/// "stand", "stoop", "squat", "kneel"; throws std::invalid_argument naming a value that is no
/// Posture.
[[nodiscard]] std::string_view toString(Posture p);
/// The inverse of toString(Posture); std::nullopt for any other text (case-sensitive).
[[nodiscard]] std::optional<Posture> parsePosture(std::string_view s);
/// "left", "right"; throws std::invalid_argument naming a value that is no Side.
[[nodiscard]] std::string_view toString(Side s);

inline constexpr std::size_t kArmJoints = 7;
/// The kneeling knee and shank rest this far above the floor (m), as on a kneepad: a collision
/// model that takes what lies within 1 cm under the soles as support (mkp::task) would otherwise
/// see the knee in the floor it kneels on, while a 12 mm gap still meets any step or kerb under it.
inline constexpr double kKneelClearance = 0.012;
/// The arms of the standing manikin hang this far off the body (keeps the hands clear of the
/// thighs); the default of BodyPose::arm.
inline constexpr double kArmNeutralAbduction = 5.0 * std::numbers::pi / 180.0;

/// Radians. Zero = anatomical neutral: arm hanging straight down along the body, elbow straight,
/// palm facing the thigh (thumb forward), wrist straight. Both sides use the same signs
/// (anatomical, mirror-symmetric): the left arm is the mirror image of the right one.
struct ArmAngles {
  double shoulder_flexion = 0;    // + raises the arm forward in the sagittal plane, - extension
  double shoulder_abduction = 0;  // + raises the arm sideways, away from the body
  double shoulder_rotation = 0;   // + internal (medial) rotation of the humerus
  double elbow_flexion = 0;       // 0 straight, + bends
  double forearm_pronation = 0;   // + pronation, - supination
  double wrist_flexion = 0;       // + palmar flexion, - extension
  double wrist_deviation = 0;     // + ulnar deviation, - radial

  /// Joint i in the order above; throws std::invalid_argument naming i when i >= kArmJoints.
  [[nodiscard]] double value(std::size_t i) const {
    switch (i) {
      case 0:
        return shoulder_flexion;
      case 1:
        return shoulder_abduction;
      case 2:
        return shoulder_rotation;
      case 3:
        return elbow_flexion;
      case 4:
        return forearm_pronation;
      case 5:
        return wrist_flexion;
      case 6:
        return wrist_deviation;
      default:
        throw std::invalid_argument("arm joint index " + std::to_string(i) + " >= 7");
    }
  }
  void setValue(std::size_t i, double v) {
    switch (i) {
      case 0:
        shoulder_flexion = v;
        return;
      case 1:
        shoulder_abduction = v;
        return;
      case 2:
        shoulder_rotation = v;
        return;
      case 3:
        elbow_flexion = v;
        return;
      case 4:
        forearm_pronation = v;
        return;
      case 5:
        wrist_flexion = v;
        return;
      case 6:
        wrist_deviation = v;
        return;
      default:
        throw std::invalid_argument("arm joint index " + std::to_string(i) + " >= 7");
    }
  }
  bool operator==(const ArmAngles&) const = default;
};

/// The joint-space distance between two arms (rad): the root of the joints' squared differences.
[[nodiscard]] inline double armDistance(const ArmAngles& a, const ArmAngles& b) {
  double d2 = 0;
  for (std::size_t j = 0; j < kArmJoints; ++j)
    d2 += (a.value(j) - b.value(j)) * (a.value(j) - b.value(j));
  return std::sqrt(d2);
}

/// "shoulder_flexion", ... in the order of ArmAngles::value; throws std::invalid_argument naming i
/// when i >= kArmJoints.
[[nodiscard]] std::string_view armJointName(std::size_t i);

struct BodyPose {
  /// Indexed by Side (static_cast<std::size_t>(Side::kRight) == 1); default = today's arms.
  ArmAngles arm[2] = {ArmAngles{0, kArmNeutralAbduction, 0, 0, 0, 0, 0},
                      ArmAngles{0, kArmNeutralAbduction, 0, 0, 0, 0, 0}};
  double trunk_flexion = 0;  // rad, + bends the upper body forward about the hip axis (stoop)
  double pelvis_drop = 0;    // m >= 0: how far the hip joints are below their standing height
  Posture posture = Posture::kStand;

  [[nodiscard]] const ArmAngles& armOf(Side s) const { return arm[static_cast<std::size_t>(s)]; }
  [[nodiscard]] ArmAngles& armOf(Side s) { return arm[static_cast<std::size_t>(s)]; }
  bool operator==(const BodyPose&) const = default;
};

/// == BodyPose{}: standing upright, both arms at kArmNeutralAbduction, the rest 0.
[[nodiscard]] BodyPose neutralBody();

/// Closed ranges [lo, hi] per arm joint, in the order of ArmAngles::value (rad).
///
/// Source: the American Academy of Orthopaedic Surgeons' average ranges (AAOS, Joint Motion:
/// Method of Measuring and Recording, 1965), as tabulated in C. C. Norkin & D. J. White,
/// Measurement of Joint Motion: A Guide to Goniometry (F. A. Davis), Appendix A, Table A.1
/// "Shoulder, elbow, forearm, and wrist motion: mean values in degrees", AAOS column:
///   shoulder flexion 180, extension 60, abduction 180, medial rotation 70, lateral rotation 90;
///   elbow flexion 150, extension 0; forearm pronation 80, supination 80;
///   wrist flexion 80, extension 70, radial deviation 20, ulnar deviation 30.
/// The degrees are converted exactly (no rounding). AAOS measures pronation/supination from the
/// thumb-up mid position, which is this model's zero. Not in the table, so "model": shoulder
/// adduction -30 deg (the trunk blocks adduction from the anatomical position; with the arm
/// flexed -30 deg lets the hand cross in front of the body).
struct ArmLimits {
  std::array<double, kArmJoints> lo{};
  std::array<double, kArmJoints> hi{};
};
/// Limits of the trunk and pelvis per posture, with the arm limits (the same for every posture).
/// pelvis_drop is a fraction of stature (multiply by Manikin::stature()); trunk_flexion in rad.
/// Model values (the posture definitions, not measurements):
///   stand: trunk -10..20 deg (upright, a slight lean), pelvis drop 0..0.01 H (knees soft);
///   stoop: trunk 0..90 deg (lumbar flexion plus the pelvis tilting on the hips; the brief's
///          ~90 deg, not a table value), pelvis drop 0..0.01 H;
///   squat: trunk 0..60 deg, pelvis drop 0..0.30 H (at 0.30 H the 2-link leg's knee flexes
///          ~134 deg; the commonly quoted AAOS knee flexion is ~135 deg, not checked against the
///          table at hand);
///   kneel: trunk 0..80 deg (AAOS thoracolumbar flexion; the kneeling thigh already tilts the
///          pelvis), pelvis drop from the depth at which the kneeling thigh stands vertical
///          (about 0.24 H) down by 0.08 H (sitting back towards the heel).
struct BodyLimits {
  ArmLimits arm;
  double trunk_flexion_lo = 0, trunk_flexion_hi = 0;  // rad
  double pelvis_drop_lo = 0, pelvis_drop_hi = 0;      // fractions of stature
};
[[nodiscard]] const ArmLimits& armLimits();
/// Throws std::invalid_argument naming a value that is no Posture.
[[nodiscard]] BodyLimits bodyLimits(Posture p);

/// Every value into its limits for the pose's posture and a manikin of stature_m; a non-finite
/// value first becomes its neutral value. Throws std::invalid_argument naming an invalid posture.
[[nodiscard]] BodyPose clampBody(BodyPose body, double stature_m);
/// The first value that is not finite or outside its limits, e.g.
/// "right shoulder_flexion 3.2 rad outside [-1.05, 3.14]"; std::nullopt when all are within.
[[nodiscard]] std::optional<std::string> checkBody(const BodyPose& body, double stature_m);

/// Points of one arm in the world.
struct ArmPoints {
  Eigen::Vector3d shoulder = Eigen::Vector3d::Zero();
  Eigen::Vector3d elbow = Eigen::Vector3d::Zero();
  Eigen::Vector3d wrist = Eigen::Vector3d::Zero();
  Eigen::Vector3d grasp = Eigen::Vector3d::Zero();      // palm centre, on the hand's axis
  Eigen::Vector3d fingertip = Eigen::Vector3d::Zero();  // end of the hand
};
/// Joints of one leg in T.
struct LegPoints {
  Eigen::Vector3d hip = Eigen::Vector3d::Zero();
  Eigen::Vector3d knee = Eigen::Vector3d::Zero();
  Eigen::Vector3d ankle = Eigen::Vector3d::Zero();
};

}  // namespace mkp::manikin
