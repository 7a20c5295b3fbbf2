#include "mkp/manikin/manikin.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace mkp::manikin {
namespace {

namespace p = proportions;

// Member radii as fractions of stature ("model": a capsule has one radius where a limb tapers, so
// each is a middle value between the girths at both ends of the segment, r = girth / 2 pi).
constexpr double kUpperArmRadius = 0.026;         // 0.046 m at 1.75 m (mid upper-arm girth ~0.29 m)
constexpr double kForearmRadius = 0.021;          // 0.037 m (between forearm and wrist girths)
constexpr double kThighRadius = p::kThighRadius;  // 0.079 m at 1.75 m
constexpr double kShankRadius = p::kShankRadius;  // 0.049 m
constexpr double kNeckRadius = 0.033;             // 0.058 m (neck girth ~0.37 m)
constexpr double kPelvisRadius = 0.060;           // half the pelvis depth
constexpr double kHandThickness = 0.030;          // palm thickness (model)
constexpr double kFootHeight = 0.040;             // sole to instep, just above the ankle joint
constexpr double kHeelBehindAnkle = 0.026;        // heel behind the ankle joint (model)
constexpr double kArmAbduction = kArmNeutralAbduction;  // arms slightly off the body
constexpr double kTrunkBottom = 0.580;                  // trunk capsule from the waist ...
constexpr double kTrunkTop = 0.835;                     // ... to just above the shoulder joints
constexpr double kNeckBottom = 0.800;  // neck capsule axis, from the base of the neck ...
constexpr double kNeckTop = 0.860;     // ... to just under the head-neck joint
constexpr double kPelvisCentre = 0.560;
// Head: an ellipsoid-like capsule from the chin (joint level) to the vertex (z = H).
constexpr double kHeadForward = 0.008;  // centre of the head slightly forward of the joint
constexpr double kHeadCap = 0.050;      // semi-axis of the rounded ends along z_H

constexpr int kSegments = 12;  // 144 triangles per capsule with kRings = 3
constexpr int kRings = 3;

/// Capsule along z with an elliptic cross-section: semi-axes ax, ay, semi-axis `cap` of the end
/// caps along z, and `straight` between the cap centres (total extent straight + 2 cap). A
/// positive non-uniform scaling of a closed, outward-oriented mesh stays closed and outward.
mesh::TriMesh ellipticCapsule(double ax, double ay, double cap, double straight) {
  mesh::TriMesh m = mesh::makeCapsule(1.0, straight / cap, kSegments, kRings);
  for (auto& v : m.vertices) {
    v = Eigen::Vector3d(v.x() * ax, v.y() * ay, v.z() * cap);
  }
  return m;
}

/// Rotation taking z onto the unit vector d (shortest arc).
Eigen::Matrix3d rotationZTo(const Eigen::Vector3d& d) {
  return Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), d).toRotationMatrix();
}

/// A round capsule whose axis runs from joint a to joint b (the caps bulge past the joints).
Member limb(std::string name, const Eigen::Vector3d& p_Ta, const Eigen::Vector3d& p_Tb,
            double radius) {
  const Eigen::Vector3d d = p_Tb - p_Ta;
  Eigen::Isometry3d X_TM = Eigen::Isometry3d::Identity();
  X_TM.linear() = rotationZTo(d.normalized());
  X_TM.translation() = 0.5 * (p_Ta + p_Tb);
  return Member{std::move(name), Carrier::kTrunk, X_TM,
                mesh::makeCapsule(radius, d.norm(), kSegments, kRings)};
}

Eigen::Isometry3d translation(const Eigen::Vector3d& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = p;
  return X;
}

}  // namespace

Manikin::Manikin(double stature_m) : stature_(stature_m) {
  if (!(std::isfinite(stature_m) && stature_m >= 0.5 && stature_m <= 2.5)) {
    std::ostringstream msg;
    msg << "manikin stature must be in [0.5, 2.5] m, got " << stature_m;
    throw std::invalid_argument(msg.str());
  }
  const double H = stature_m;
  hip_height_ = p::kHipHeight * H;
  shoulder_height_ = p::kShoulderHeight * H;
  upper_arm_ = p::kUpperArm * H;
  forearm_ = p::kForearm * H;
  hand_ = p::kHand * H;
  grasp_ = p::kPalmCentre * hand_;
  thigh_ = (p::kHipHeight - p::kKneeHeight) * H;
  shank_ = (p::kKneeHeight - p::kAnkleHeight) * H;
  x_shoulder_ = (0.5 * p::kShoulderWidth - kUpperArmRadius) * H;
  x_hip_ = (0.5 * p::kHipWidth - kThighRadius) * H;
  ankle_height_ = p::kAnkleHeight * H;
  thigh_radius_ = kThighRadius * H;
  shank_radius_ = kShankRadius * H;
  p_TN_ = Eigen::Vector3d(0, 0, p::kNeckJointHeight * H);
  p_HE_ = Eigen::Vector3d(0, p::kEyeForward * H, (p::kEyeHeight - p::kNeckJointHeight) * H);

  members_.reserve(16);
  // Pelvis: a capsule across the hips, as wide as the hip breadth.
  {
    const double r = kPelvisRadius * H;
    Eigen::Isometry3d X_TM = translation({0, 0, kPelvisCentre * H});
    X_TM.linear() = rotationZTo(Eigen::Vector3d::UnitX());
    members_.push_back({"pelvis", Carrier::kTrunk, X_TM,
                        mesh::makeCapsule(r, p::kHipWidth * H - 2 * r, kSegments, kRings)});
  }
  // Trunk (thorax + abdomen): chest breadth by chest depth, waist to shoulders.
  {
    const double cap = 0.05 * H;
    const double straight = (kTrunkTop - kTrunkBottom) * H - 2 * cap;
    members_.push_back(
        {"trunk", Carrier::kTrunk, translation({0, 0, 0.5 * (kTrunkTop + kTrunkBottom) * H}),
         ellipticCapsule(0.5 * p::kChestWidth * H, 0.5 * p::kChestDepth * H, cap, straight)});
  }
  members_.push_back(limb("neck", {0, 0, kNeckBottom * H}, {0, 0, kNeckTop * H}, kNeckRadius * H));
  // Head on H: chin at the joint level, vertex at the stature.
  {
    const double extent = (1.0 - p::kNeckJointHeight) * H;
    const double cap = kHeadCap * H;
    members_.push_back({"head", Carrier::kHead, translation({0, kHeadForward * H, 0.5 * extent}),
                        ellipticCapsule(0.5 * p::kHeadBreadth * H, 0.5 * p::kHeadLength * H, cap,
                                        extent - 2 * cap)});
  }
  // Arms, legs and feet; side = +1 right (x_T), -1 left.
  for (const double side : {-1.0, 1.0}) {
    const std::string s = side > 0 ? "_r" : "_l";
    const Eigen::Vector3d arm_dir(side * std::sin(kArmAbduction), 0, -std::cos(kArmAbduction));
    // Winter's shoulder width is read as the outer breadth over the shoulders (it matches the
    // bideltoid breadth, Pheasant 465/1740 = 0.267 H): the joints sit one arm radius inside.
    const Eigen::Vector3d p_shoulder(side * (0.5 * p::kShoulderWidth - kUpperArmRadius) * H, 0,
                                     p::kShoulderHeight * H);
    const Eigen::Vector3d p_elbow = p_shoulder + p::kUpperArm * H * arm_dir;
    const Eigen::Vector3d p_wrist = p_elbow + p::kForearm * H * arm_dir;
    members_.push_back(limb("upper_arm" + s, p_shoulder, p_elbow, kUpperArmRadius * H));
    members_.push_back(limb("forearm" + s, p_elbow, p_wrist, kForearmRadius * H));
    {
      // Palm towards the thigh: thickness along x, breadth along y; wrist to finger tip.
      const double cap = 0.5 * kHandThickness * H;
      Eigen::Isometry3d X_TM = translation(p_wrist + 0.5 * p::kHand * H * arm_dir);
      X_TM.linear() = rotationZTo(arm_dir);
      members_.push_back({"hand" + s, Carrier::kTrunk, X_TM,
                          ellipticCapsule(0.5 * kHandThickness * H, 0.5 * p::kHandBreadth * H, cap,
                                          p::kHand * H - 2 * cap)});
    }
  }
  for (const double side : {-1.0, 1.0}) {
    const std::string s = side > 0 ? "_r" : "_l";
    // Hip joints set so that the thighs fill the hip breadth.
    const double x = side * (0.5 * p::kHipWidth - kThighRadius) * H;
    const Eigen::Vector3d p_hip(x, 0, p::kHipHeight * H);
    const Eigen::Vector3d p_knee(x, 0, p::kKneeHeight * H);
    const Eigen::Vector3d p_ankle(x, 0, p::kAnkleHeight * H);
    members_.push_back(limb("thigh" + s, p_hip, p_knee, kThighRadius * H));
    members_.push_back(limb("shank" + s, p_knee, p_ankle, kShankRadius * H));
    {
      // Foot along y_T, sole on the floor (z = 0), heel behind the ankle.
      const double length = p::kFootLength * H;
      const double cap = 0.5 * p::kFootWidth * H;
      const double half_height = 0.5 * kFootHeight * H;
      Eigen::Isometry3d X_TM =
          translation({x, (0.5 * p::kFootLength - kHeelBehindAnkle) * H, half_height});
      X_TM.linear() = Eigen::AngleAxisd(-0.5 * std::numbers::pi, Eigen::Vector3d::UnitX())
                          .toRotationMatrix();  // z_M -> y_T, y_M -> -z_T
      members_.push_back({"foot" + s, Carrier::kTrunk, X_TM,
                          ellipticCapsule(cap, half_height, cap, length - 2 * cap)});
    }
  }

  // Each member rides on a body segment; its offset in that segment is what puts it where the
  // rigid manikin above has it when the body is neutral.
  attachments_.reserve(members_.size());
  const auto attach = [&](Segment seg, Side side) {
    Attachment a{seg, side, Eigen::Isometry3d::Identity()};
    const Member& m = members_[attachments_.size()];
    a.X_SM = seg == Segment::kHead ? m.X_CM : X_TS(a, HeadAngles{}, BodyPose{}).inverse() * m.X_CM;
    attachments_.push_back(a);
  };
  attach(Segment::kPelvis, Side::kLeft);
  attach(Segment::kUpper, Side::kLeft);  // trunk
  attach(Segment::kUpper, Side::kLeft);  // neck
  attach(Segment::kHead, Side::kLeft);
  for (const Side side : {Side::kLeft, Side::kRight}) {
    for (const Segment seg : {Segment::kUpperArm, Segment::kForearm, Segment::kHand}) {
      attach(seg, side);
    }
  }
  for (const Side side : {Side::kLeft, Side::kRight}) {
    for (const Segment seg : {Segment::kThigh, Segment::kShank, Segment::kFoot}) {
      attach(seg, side);
    }
  }
}

std::size_t Manikin::memberIndex(std::string_view name) const {
  for (std::size_t i = 0; i < members_.size(); ++i) {
    if (members_[i].name == name) return i;
  }
  throw std::out_of_range("manikin has no member named '" + std::string(name) + "'");
}

Eigen::Isometry3d Manikin::X_WT(const TrunkPose& pose) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(pose.x, pose.y, pose.z);
  X.linear() = Eigen::AngleAxisd(pose.theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return X;
}

namespace {
Eigen::Matrix3d R_TH(const HeadAngles& head) {
  return (Eigen::AngleAxisd(head.theta_b, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(-head.alpha, Eigen::Vector3d::UnitX()) *
          Eigen::AngleAxisd(head.beta, Eigen::Vector3d::UnitY()))
      .toRotationMatrix();
}
}  // namespace

Eigen::Isometry3d Manikin::X_TH(const HeadAngles& head) const {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = p_TN_;
  X.linear() = R_TH(head);
  return X;
}

Eigen::Isometry3d Manikin::X_WM(std::size_t i, const TrunkPose& pose,
                                const HeadAngles& head) const {
  const Member& m = members_.at(i);
  if (m.carrier == Carrier::kHead) return X_WT(pose) * X_TH(head) * m.X_CM;
  return X_WT(pose) * m.X_CM;
}

Eigen::Vector3d Manikin::p_WE(const TrunkPose& pose, const HeadAngles& head) const {
  return X_WT(pose) * (X_TH(head) * p_HE_);
}

Eigen::Vector3d Manikin::gazeDir_W(const TrunkPose& pose, const HeadAngles& head) {
  return X_WT(pose).linear() * R_TH(head) * Eigen::Vector3d::UnitY();
}

// ---------------------------------------------------------------- body pose

namespace {
Eigen::Matrix3d Rx(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix();
}
Eigen::Matrix3d Ry(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix();
}
Eigen::Matrix3d Rz(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

Eigen::Isometry3d frame(const Eigen::Vector3d& p, const Eigen::Matrix3d& R) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = p;
  X.linear() = R;
  return X;
}

double sideSign(Side s) { return s == Side::kRight ? 1.0 : -1.0; }

/// Angle phi with Rx(phi) * (-z) = the unit direction d (d in the y-z plane).
double sagittalAngle(const Eigen::Vector3d& d) { return std::atan2(d.y(), -d.z()); }

/// Knee of a 2-link leg from hip P to ankle A in their common sagittal plane, forward of the
/// hip-ankle line; a straight leg when A is out of reach.
Eigen::Vector3d kneeOf(const Eigen::Vector3d& P, const Eigen::Vector3d& A, double L1, double L2) {
  const Eigen::Vector3d v = A - P;
  const double d = v.norm();
  const Eigen::Vector3d u = v / d;
  // The standing leg is straight up to rounding: no sqrt of a rounding error bends it.
  if (d >= (L1 + L2) * (1.0 - 1e-12)) return P + L1 * u;
  const double a = (L1 * L1 - L2 * L2 + d * d) / (2.0 * d);
  const double h = std::sqrt(std::max(0.0, L1 * L1 - a * a));
  const Eigen::Vector3d n(0.0, -u.z(), u.y());  // u turned 90 deg towards +y in the y-z plane
  return P + a * u + h * n;
}

/// Rotation axes (W) and points of the seven arm joints, for the Jacobians.
using ArmAxes = Manikin::ArmJointAxes;
ArmAxes armAxes(const Eigen::Isometry3d& X_WU, const Eigen::Isometry3d& upper,
                const Eigen::Isometry3d& fore, const Eigen::Isometry3d& hand, Side side,
                const ArmAngles& q) {
  const double s = sideSign(side);
  const Eigen::Matrix3d& R = X_WU.linear();
  const Eigen::Matrix3d R_flex = Rx(q.shoulder_flexion);
  const Eigen::Matrix3d R_up = upper.linear();
  const Eigen::Matrix3d R_fo = fore.linear();
  ArmAxes a;
  a.omega.col(0) = R * Eigen::Vector3d::UnitX();
  a.omega.col(1) = -s * (R * (R_flex * Eigen::Vector3d::UnitY()));
  a.omega.col(2) = s * (R * (R_up * Eigen::Vector3d::UnitZ()));
  a.omega.col(3) = R * (R_up * Eigen::Vector3d::UnitX());
  a.omega.col(4) = s * (R * (R_up * (Rx(q.elbow_flexion) * Eigen::Vector3d::UnitZ())));
  a.omega.col(5) = s * (R * (R_fo * Eigen::Vector3d::UnitY()));
  a.omega.col(6) = -(R * (R_fo * (Ry(s * q.wrist_flexion) * Eigen::Vector3d::UnitX())));
  const Eigen::Vector3d shoulder = X_WU * upper.translation();
  const Eigen::Vector3d elbow = X_WU * fore.translation();
  const Eigen::Vector3d wrist = X_WU * hand.translation();
  for (int i = 0; i < 3; ++i) a.at.col(i) = shoulder;
  a.at.col(3) = elbow;
  a.at.col(4) = elbow;
  a.at.col(5) = wrist;
  a.at.col(6) = wrist;
  return a;
}
}  // namespace

Eigen::Isometry3d Manikin::X_TU(const BodyPose& body) const {
  const Eigen::Matrix3d R = Rx(-body.trunk_flexion);
  const Eigen::Vector3d p_hip(0, 0, hip_height_);
  return frame(Eigen::Vector3d(0, 0, hip_height_ - body.pelvis_drop) - R * p_hip, R);
}

Manikin::ArmFrames Manikin::armFrames_U(Side side, const ArmAngles& q) const {
  const double s = sideSign(side);
  ArmFrames f;
  f.upper =
      frame(Eigen::Vector3d(s * x_shoulder_, 0, shoulder_height_),
            Rx(q.shoulder_flexion) * Ry(-s * q.shoulder_abduction) * Rz(s * q.shoulder_rotation));
  f.fore = f.upper * frame(Eigen::Vector3d(0, 0, -upper_arm_),
                           Rx(q.elbow_flexion) * Rz(s * q.forearm_pronation));
  f.hand = f.fore * frame(Eigen::Vector3d(0, 0, -forearm_),
                          Ry(s * q.wrist_flexion) * Rx(-q.wrist_deviation));
  return f;
}

Manikin::LegFrames Manikin::legFrames_T(Side side, const BodyPose& body) const {
  const double s = sideSign(side);
  const double x = s * x_hip_;
  LegFrames f;
  LegPoints& p = f.points;
  p.hip = Eigen::Vector3d(x, 0, hip_height_ - body.pelvis_drop);
  Eigen::Matrix3d R_foot = Eigen::Matrix3d::Identity();
  if (body.posture == Posture::kKneel && side == Side::kRight) {
    // Knee on the floor (thigh capsule kKneelClearance above it), forward of the hip when the hip
    // is lower than a vertical thigh puts it; shank back along the floor to the ankle.
    const double h = p.hip.z() - thigh_radius_ - kKneelClearance;
    if (h >= thigh_) {
      p.knee = p.hip - Eigen::Vector3d(0, 0, thigh_);
    } else {
      const double hh = std::max(h, 0.0);
      p.knee = Eigen::Vector3d(x, p.hip.y() + std::sqrt(thigh_ * thigh_ - hh * hh), p.hip.z() - hh);
    }
    const double sin_b = (thigh_radius_ - shank_radius_) / shank_;
    p.ankle = p.knee + shank_ * Eigen::Vector3d(0, -std::sqrt(1 - sin_b * sin_b), -sin_b);
    // Foot in line with the shank, sole up: toes (+y of the foot) turned onto the shank axis.
    R_foot = Rx(sagittalAngle((p.ankle - p.knee) / shank_) - 0.5 * std::numbers::pi);
  } else {
    // Feet flat where they stand; the kneeling left foot a thigh length forward.
    const double forward = body.posture == Posture::kKneel ? thigh_ : 0.0;
    p.ankle = Eigen::Vector3d(x, forward, ankle_height_);
    p.knee = kneeOf(p.hip, p.ankle, thigh_, shank_);
  }
  f.thigh = frame(p.hip, Rx(sagittalAngle((p.knee - p.hip).normalized())));
  f.shank = frame(p.knee, Rx(sagittalAngle((p.ankle - p.knee).normalized())));
  f.foot = frame(p.ankle, R_foot);
  return f;
}

Eigen::Isometry3d Manikin::X_TS(const Attachment& a, const HeadAngles& head,
                                const BodyPose& body) const {
  switch (a.segment) {
    case Segment::kPelvis:
      return frame(Eigen::Vector3d(0, 0, -body.pelvis_drop), Eigen::Matrix3d::Identity());
    case Segment::kUpper:
      return X_TU(body);
    case Segment::kHead:
      return X_TU(body) * X_TH(head);
    case Segment::kUpperArm:
      return X_TU(body) * armFrames_U(a.side, body.armOf(a.side)).upper;
    case Segment::kForearm:
      return X_TU(body) * armFrames_U(a.side, body.armOf(a.side)).fore;
    case Segment::kHand:
      return X_TU(body) * armFrames_U(a.side, body.armOf(a.side)).hand;
    case Segment::kThigh:
      return legFrames_T(a.side, body).thigh;
    case Segment::kShank:
      return legFrames_T(a.side, body).shank;
    case Segment::kFoot:
      return legFrames_T(a.side, body).foot;
  }
  return Eigen::Isometry3d::Identity();
}

Eigen::Isometry3d Manikin::X_TH(const HeadAngles& head, const BodyPose& body) const {
  return X_TU(body) * X_TH(head);
}

namespace {
/// The resting body, for the fast paths below: a visibility task never moves the body, and its
/// members are posed on their carriers as before the body had joints (within 1e-12 of the
/// segment chain's result, see the tests).
const BodyPose& restingBody() {
  static const BodyPose rest{};
  return rest;
}
}  // namespace

Eigen::Isometry3d Manikin::X_WM(std::size_t i, const TrunkPose& pose, const HeadAngles& head,
                                const BodyPose& body) const {
  if (body == restingBody()) return X_WM(i, pose, head);
  const Attachment& a = attachments_.at(i);
  return X_WT(pose) * X_TS(a, head, body) * a.X_SM;
}

Eigen::Vector3d Manikin::p_WE(const TrunkPose& pose, const HeadAngles& head,
                              const BodyPose& body) const {
  if (body == restingBody()) return p_WE(pose, head);
  return X_WT(pose) * (X_TH(head, body) * p_HE_);
}

Eigen::Vector3d Manikin::gazeDir_W(const TrunkPose& pose, const HeadAngles& head,
                                   const BodyPose& body) {
  return X_WT(pose).linear() * (Rx(-body.trunk_flexion) * (R_TH(head) * Eigen::Vector3d::UnitY()));
}

ArmPoints Manikin::armPoints_W(Side side, const TrunkPose& pose, const BodyPose& body) const {
  const Eigen::Isometry3d X_WU = X_WT(pose) * X_TU(body);
  const ArmFrames f = armFrames_U(side, body.armOf(side));
  ArmPoints p;
  p.shoulder = X_WU * f.upper.translation();
  p.elbow = X_WU * f.fore.translation();
  p.wrist = X_WU * f.hand.translation();
  p.grasp = X_WU * (f.hand * Eigen::Vector3d(0, 0, -grasp_));
  p.fingertip = X_WU * (f.hand * Eigen::Vector3d(0, 0, -hand_));
  return p;
}

Eigen::Matrix<double, 3, 7> Manikin::graspJacobian_W(Side side, const TrunkPose& pose,
                                                     const BodyPose& body) const {
  const Eigen::Isometry3d X_WU = X_WT(pose) * X_TU(body);
  const ArmAngles& q = body.armOf(side);
  const ArmFrames f = armFrames_U(side, q);
  const ArmAxes a = armAxes(X_WU, f.upper, f.fore, f.hand, side, q);
  const Eigen::Vector3d grasp = X_WU * (f.hand * Eigen::Vector3d(0, 0, -grasp_));
  Eigen::Matrix<double, 3, 7> J;
  for (int i = 0; i < 7; ++i) J.col(i) = a.omega.col(i).cross(grasp - a.at.col(i));
  return J;
}

Eigen::Vector3d Manikin::handAxis_W(Side side, const TrunkPose& pose, const BodyPose& body) const {
  const Eigen::Matrix3d R_WU = X_WT(pose).linear() * X_TU(body).linear();
  return R_WU * (armFrames_U(side, body.armOf(side)).hand.linear() * -Eigen::Vector3d::UnitZ());
}

Eigen::Matrix<double, 3, 7> Manikin::handAxisJacobian_W(Side side, const TrunkPose& pose,
                                                        const BodyPose& body) const {
  const Eigen::Isometry3d X_WU = X_WT(pose) * X_TU(body);
  const ArmAngles& q = body.armOf(side);
  const ArmFrames f = armFrames_U(side, q);
  const ArmAxes a = armAxes(X_WU, f.upper, f.fore, f.hand, side, q);
  const Eigen::Vector3d axis = X_WU.linear() * (f.hand.linear() * -Eigen::Vector3d::UnitZ());
  Eigen::Matrix<double, 3, 7> J;
  for (int i = 0; i < 7; ++i) J.col(i) = a.omega.col(i).cross(axis);
  return J;
}

Manikin::ArmJointAxes Manikin::armJointAxes_W(Side side, const TrunkPose& pose,
                                              const BodyPose& body) const {
  const Eigen::Isometry3d X_WU = X_WT(pose) * X_TU(body);
  const ArmAngles& q = body.armOf(side);
  const ArmFrames f = armFrames_U(side, q);
  return armAxes(X_WU, f.upper, f.fore, f.hand, side, q);
}

Manikin::ArmKinematics Manikin::armKinematics_W(Side side, const TrunkPose& pose,
                                                const BodyPose& body) const {
  // The expressions of the four functions it stands for, each value computed once.
  const Eigen::Isometry3d X_WT_pose = X_WT(pose);
  const Eigen::Isometry3d X_TU_body = X_TU(body);
  const Eigen::Isometry3d X_WU = X_WT_pose * X_TU_body;
  const ArmAngles& q = body.armOf(side);
  const ArmFrames f = armFrames_U(side, q);
  const ArmAxes a = armAxes(X_WU, f.upper, f.fore, f.hand, side, q);
  ArmKinematics k;
  k.grasp = X_WU * (f.hand * Eigen::Vector3d(0, 0, -grasp_));
  const Eigen::Matrix3d R_WU = X_WT_pose.linear() * X_TU_body.linear();
  k.hand_axis = R_WU * (f.hand.linear() * -Eigen::Vector3d::UnitZ());
  const Eigen::Vector3d axis = X_WU.linear() * (f.hand.linear() * -Eigen::Vector3d::UnitZ());
  for (int i = 0; i < 7; ++i) {
    k.grasp_jacobian.col(i) = a.omega.col(i).cross(k.grasp - a.at.col(i));
    k.axis_jacobian.col(i) = a.omega.col(i).cross(axis);
  }
  return k;
}

double Manikin::armReach(Side) const { return upper_arm_ + forearm_ + grasp_; }

LegPoints Manikin::legPoints_T(Side side, const BodyPose& body) const {
  return legFrames_T(side, body).points;
}

BodyPose Manikin::clampBody(BodyPose body) const {
  return manikin::clampBody(std::move(body), stature_);
}

std::optional<std::string> Manikin::checkBody(const BodyPose& body) const {
  return manikin::checkBody(body, stature_);
}

HeadAngles headAnglesToward(const Eigen::Vector3d& u_T) {
  const double n = u_T.norm();
  if (!(std::isfinite(n) && n > 0.0)) {
    std::ostringstream msg;
    msg << "headAnglesToward needs a non-zero finite direction, got (" << u_T.x() << ", " << u_T.y()
        << ", " << u_T.z() << ")";
    throw std::invalid_argument(msg.str());
  }
  const Eigen::Vector3d u = u_T / n;
  HeadAngles q;
  q.alpha = -std::asin(std::clamp(u.z(), -1.0, 1.0));
  q.beta = 0.0;
  q.theta_b = std::atan2(-u.x(), u.y());
  return q;
}

}  // namespace mkp::manikin
