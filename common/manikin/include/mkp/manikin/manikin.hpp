#pragma once
// The manikin: an anthropometric skeleton scaled by stature, the trunk as leading member and a
// three-angle head joint. Frames (monogram notation): W world (z up), T trunk (origin on the floor
// under the pelvis, z up, y_T forward = the paper's y_m, x_T to the manikin's right), H head
// (origin at the head-neck joint, y_H = vision axis y_s).
//
// Trunk pose x_m = (x, y, theta, z): X_WT = Translation(x, y, z) * Rz(theta); at theta = 0 the
// manikin faces world +y.
// Head joint q_b = (alpha, beta, theta_b): R_TH = Rz(theta_b) * Rx(-alpha) * Ry(beta):
// alpha > 0 flexion (looking down), beta > 0 lateral bend to the right, theta_b > 0 turns the
// head to the left (counter-clockwise seen from above).
//
// Body (body.hpp): U is the upper-body frame. X_TU = Translation(0, 0, -pelvis_drop) *
// [rotation about the hip axis (x_T through the hip joints) by -trunk_flexion], so + flexion tips
// the shoulders forward. Trunk, neck, head and arms ride on U and the head frame H on U (the head
// angles stay relative to the trunk, as the ergonomic head limits are); the pelvis only moves down.
// At the neutral body U == T and every member is where the old, rigid manikin had it.
//
// Arms: chain shoulder -> elbow -> wrist -> hand in U, from the shoulder joint at
// (+-(kShoulderWidth/2 - upper-arm radius) H, 0, kShoulderHeight H), s = +1 right, -1 left:
//   R_shoulder = Rx(flexion) * Ry(-s abduction) * Rz(s rotation)   (intrinsic x, y', z'')
//   elbow at -kUpperArm H along z of that frame; R_elbow = Rx(elbow_flexion) * Rz(s pronation)
//   wrist at -kForearm H further;               R_wrist = Ry(s wrist_flexion) * Rx(-deviation)
//   grasp point (palm centre) and fingertip on -z of the hand frame.
// Why this order: flexion about the fixed lateral axis first makes the common forward reach
// (flexion up to 180 deg, any abduction) free of gimbal lock; the lock sits at abduction +-90 deg
// (arm straight out sideways), where the damped IK copes. Abduction after flexion turns into
// horizontal abduction when the arm is raised forward, which is how a reach sweeps sideways. The
// axial rotations (humerus, forearm) come last at their joints so they spin the segment about its
// own axis, as anatomy defines them; the wrist flexes before it deviates (ISB order).
//
// Legs by posture (all with the pelvis drop d; hip joints at (+-x_hip, 0, kHipHeight H - d)):
//   stand, stoop, squat: both feet flat where they stand; hip, knee, ankle of each leg in its
//     sagittal plane, knee forward of the hip-ankle line (2-link leg, d limited near 0 unless
//     squatting).
//   kneel (half kneel, as a mechanic kneels at a wheel): the right knee on the floor (the thigh
//     capsule touches z_T = 0), the right shank back along the floor to the ankle (shank capsule
//     touching the floor), the right foot in line with it sole up (instep just off the floor);
//     the left foot flat, a thigh length forward, the left knee up and forward (~90 deg).
// Kinematics do not check limits (checkBody does); an unreachable leg height straightens the leg.

#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "mkp/manikin/body.hpp"
#include "mkp/mesh/tri_mesh.hpp"

namespace mkp::manikin {

struct TrunkPose {
  double x = 0, y = 0, theta = 0, z = 0;  // m, m, rad, m
};
struct HeadAngles {
  double alpha = 0, beta = 0, theta_b = 0;  // rad
};

enum class Carrier { kTrunk, kHead };  // which frame a member rides on

/// Anthropometric proportions as fractions of stature H. Heights above the floor and segment
/// lengths are Drillis & Contini (1966), "Body segment parameters", Tech. Rep. 1166-03, NYU
/// School of Engineering and Science, as reproduced in D. A. Winter, Biomechanics and Motor
/// Control of Human Movement (4th ed., Wiley 2009), Fig. 4.1. Breadths and depths of the
/// members (the capsule radii) are not in that figure: they are rounded from the 50th-percentile
/// British adult male of S. Pheasant & C. M. Haslegrave, Bodyspace (3rd ed., CRC 2006), Table 10.1
/// (stature 1740 mm), divided by that stature (rounded; check them against the edition at hand).
/// Values marked "model" are modelling choices, not measurements.
namespace proportions {
// --- Drillis & Contini / Winter Fig. 4.1 ---
inline constexpr double kEyeHeight = 0.936;       // floor to the eyes (Pheasant: 1630/1740 = 0.937)
inline constexpr double kChinHeight = 0.870;      // floor to the chin (head height 0.130 H)
inline constexpr double kShoulderHeight = 0.818;  // floor to the shoulder joint
inline constexpr double kHipHeight = 0.530;       // floor to the hip joint (greater trochanter)
inline constexpr double kKneeHeight = 0.285;      // floor to the knee joint
inline constexpr double kAnkleHeight = 0.039;     // floor to the ankle joint
inline constexpr double kUpperArm = 0.186;        // shoulder to elbow
inline constexpr double kForearm = 0.146;         // elbow to wrist
inline constexpr double kHand = 0.108;            // wrist to finger tip
inline constexpr double kShoulderWidth = 0.259;   // across the shoulders
inline constexpr double kHipWidth = 0.191;        // hip breadth
inline constexpr double kChestWidth = 0.174;      // chest breadth
inline constexpr double kFootLength = 0.152;
inline constexpr double kFootWidth = 0.055;
// --- Pheasant & Haslegrave Table 10.1, 50th-percentile man, mm / 1740 ---
inline constexpr double kHeadBreadth = 0.089;  // 155 mm
inline constexpr double kHeadLength = 0.112;   // 195 mm (glabella to back of the head)
inline constexpr double kChestDepth = 0.144;   // 250 mm
inline constexpr double kHandBreadth = 0.050;  // 87 mm
// --- model ---
/// Head-neck joint (taken at C1, level with the chin: Winter's head segment ends there).
inline constexpr double kNeckJointHeight = kChinHeight;
/// Eyes forward of the head-neck joint (about half the head length less the depth of the orbit;
/// 0.087 m for H = 1.75 m).
inline constexpr double kEyeForward = 0.050;
/// Grasp point (palm centre) from the wrist, as a fraction of the hand length kHand: half the palm
/// length, the palm being a little over half the hand (Pheasant & Haslegrave Table 10.1: palm
/// length ~107 of a ~190 mm hand; rounded to 0.28).
inline constexpr double kPalmCentre = 0.28;
/// Capsule radii of the thigh and shank (mid-thigh girth ~0.50 m, between calf and ankle girths,
/// r = girth / 2 pi, at 1.75 m); the kneeling geometry rests the knee and shank on them.
inline constexpr double kThighRadius = 0.045;
inline constexpr double kShankRadius = 0.028;
}  // namespace proportions

struct Member {
  std::string name;        // "pelvis", "trunk", "neck", "head", "upper_arm_l", ...
  Carrier carrier;         // members below the neck ride on T, the head on H
  Eigen::Isometry3d X_CM;  // member frame M in its carrier frame C at the neutral body
  mesh::TriMesh mesh_M;    // closed capsule-like surface in M
};

/// Immutable after construction; copyable.
class Manikin {
 public:
  /// Standing, arms hanging 5 deg off the body, 16 members: pelvis, trunk, neck, head,
  /// upper_arm_{l,r}, forearm_{l,r}, hand_{l,r}, thigh_{l,r}, shank_{l,r}, foot_{l,r}, each a
  /// closed 144-triangle capsule (elliptic cross-section for trunk, head, hands, feet). Soles at
  /// z_T = 0, vertex at z_T = stature. Throws std::invalid_argument naming the value unless
  /// 0.5 <= stature_m <= 2.5.
  explicit Manikin(double stature_m);

  [[nodiscard]] double stature() const { return stature_; }
  [[nodiscard]] const std::vector<Member>& members() const { return members_; }
  /// Index of the member called `name`; throws std::out_of_range naming it when absent.
  [[nodiscard]] std::size_t memberIndex(std::string_view name) const;

  [[nodiscard]] static Eigen::Isometry3d X_WT(const TrunkPose& pose);
  /// Head frame H in T (fixed neck offset, then the joint rotation).
  [[nodiscard]] Eigen::Isometry3d X_TH(const HeadAngles& head) const;
  /// Pose of member i in the world.
  [[nodiscard]] Eigen::Isometry3d X_WM(std::size_t i, const TrunkPose& pose,
                                       const HeadAngles& head) const;
  /// The eye point (centre between the eyes) in world coordinates.
  [[nodiscard]] Eigen::Vector3d p_WE(const TrunkPose& pose, const HeadAngles& head) const;
  /// The vision axis y_s as a unit world vector.
  [[nodiscard]] static Eigen::Vector3d gazeDir_W(const TrunkPose& pose, const HeadAngles& head);
  /// Eye point in H (constant).
  [[nodiscard]] const Eigen::Vector3d& p_HE() const { return p_HE_; }
  /// Neck joint in T (constant).
  [[nodiscard]] const Eigen::Vector3d& p_TN() const { return p_TN_; }

  // --- With a body pose (body.hpp). The overloads above are these at the neutral body. ---

  /// Upper-body frame U in T (see the top of this file).
  [[nodiscard]] Eigen::Isometry3d X_TU(const BodyPose& body) const;
  /// Head frame H in T: X_TU(body) * X_TH(head).
  [[nodiscard]] Eigen::Isometry3d X_TH(const HeadAngles& head, const BodyPose& body) const;
  /// Pose of member i in the world; throws std::out_of_range for i >= members().size().
  [[nodiscard]] Eigen::Isometry3d X_WM(std::size_t i, const TrunkPose& pose, const HeadAngles& head,
                                       const BodyPose& body) const;
  [[nodiscard]] Eigen::Vector3d p_WE(const TrunkPose& pose, const HeadAngles& head,
                                     const BodyPose& body) const;
  /// U's rotation does not depend on the stature, so this stays static.
  [[nodiscard]] static Eigen::Vector3d gazeDir_W(const TrunkPose& pose, const HeadAngles& head,
                                                 const BodyPose& body);

  [[nodiscard]] ArmPoints armPoints_W(Side side, const TrunkPose& pose, const BodyPose& body) const;
  /// d(grasp point)/d(arm joint i) in W, analytic (joint axis x lever arm), columns in the order
  /// of ArmAngles::value.
  [[nodiscard]] Eigen::Matrix<double, 3, 7> graspJacobian_W(Side side, const TrunkPose& pose,
                                                            const BodyPose& body) const;
  /// Unit direction of the hand, wrist to fingertip, in W.
  [[nodiscard]] Eigen::Vector3d handAxis_W(Side side, const TrunkPose& pose,
                                           const BodyPose& body) const;
  /// d(handAxis_W)/d(arm joint i), analytic (joint axis x hand axis).
  [[nodiscard]] Eigen::Matrix<double, 3, 7> handAxisJacobian_W(Side side, const TrunkPose& pose,
                                                               const BodyPose& body) const;
  /// The grasp point, the hand's axis and their Jacobians at once, the arm's frames computed
  /// once: the same values as armPoints_W(...).grasp, handAxis_W, graspJacobian_W and
  /// handAxisJacobian_W, to the bit (the reach solver's step asks all four).
  struct ArmKinematics {
    Eigen::Vector3d grasp;
    Eigen::Vector3d hand_axis;
    Eigen::Matrix<double, 3, 7> grasp_jacobian;
    Eigen::Matrix<double, 3, 7> axis_jacobian;
  };
  [[nodiscard]] ArmKinematics armKinematics_W(Side side, const TrunkPose& pose,
                                              const BodyPose& body) const;
  /// The seven arm joints' rotation axes (unit, W) and a point of each axis (the shoulder, elbow
  /// or wrist joint), columns in the order of ArmAngles::value: a point P of a member distal to
  /// joint i moves by omega.col(i) x (P - at.col(i)) per radian of it. The upper arm is distal to
  /// joints 0-2, the forearm to 0-4, the hand to all seven.
  struct ArmJointAxes {
    Eigen::Matrix<double, 3, 7> omega;
    Eigen::Matrix<double, 3, 7> at;
  };
  [[nodiscard]] ArmJointAxes armJointAxes_W(Side side, const TrunkPose& pose,
                                            const BodyPose& body) const;
  /// Shoulder joint to grasp point with the arm straight (the same for both sides).
  [[nodiscard]] double armReach(Side side) const;
  /// Shoulder joint to wrist, wrist to grasp point, wrist to fingertip (m).
  [[nodiscard]] double upperArmLength() const { return upper_arm_; }
  [[nodiscard]] double forearmLength() const { return forearm_; }
  [[nodiscard]] double graspOffset() const { return grasp_; }
  [[nodiscard]] double handLength() const { return hand_; }
  /// Hip, knee and ankle joint of one leg in T.
  [[nodiscard]] LegPoints legPoints_T(Side side, const BodyPose& body) const;

  /// clampBody / checkBody (body.hpp) for this manikin's stature.
  [[nodiscard]] BodyPose clampBody(BodyPose body) const;
  [[nodiscard]] std::optional<std::string> checkBody(const BodyPose& body) const;

 private:
  // Which body segment a member rides on; X_SM is fixed, taken at the neutral body.
  enum class Segment : std::uint8_t {
    kPelvis,
    kUpper,
    kHead,
    kUpperArm,
    kForearm,
    kHand,
    kThigh,
    kShank,
    kFoot
  };
  struct Attachment {
    Segment segment;
    Side side;
    Eigen::Isometry3d X_SM;
  };
  struct ArmFrames {  // in U
    Eigen::Isometry3d upper, fore, hand;
  };
  struct LegFrames {  // in T
    LegPoints points;
    Eigen::Isometry3d thigh, shank, foot;
  };
  [[nodiscard]] ArmFrames armFrames_U(Side side, const ArmAngles& q) const;
  [[nodiscard]] LegFrames legFrames_T(Side side, const BodyPose& body) const;
  /// Segment frame S in T.
  [[nodiscard]] Eigen::Isometry3d X_TS(const Attachment& a, const HeadAngles& head,
                                       const BodyPose& body) const;

  double stature_;
  Eigen::Vector3d p_TN_;  // head-neck joint in T
  Eigen::Vector3d p_HE_;  // eye point in H
  std::vector<Member> members_;
  std::vector<Attachment> attachments_;  // one per member, same order
  double hip_height_ = 0;                // hip joints above the floor, standing
  double shoulder_height_ = 0;
  double upper_arm_ = 0, forearm_ = 0, grasp_ = 0, hand_ = 0;
  double thigh_ = 0, shank_ = 0;
  double x_shoulder_ = 0, x_hip_ = 0;  // |x_T| of the joints
  double ankle_height_ = 0, thigh_radius_ = 0, shank_radius_ = 0;
};

/// The head angles with beta = 0 that make the vision axis y_s point along the trunk-frame
/// direction u_T (need not be unit): alpha = -asin(u_z), theta_b = atan2(-u_x, u_y) for the
/// normalised u. Throws std::invalid_argument naming the vector when it is zero or not finite.
/// No joint limits are applied.
[[nodiscard]] HeadAngles headAnglesToward(const Eigen::Vector3d& u_T);

}  // namespace mkp::manikin
