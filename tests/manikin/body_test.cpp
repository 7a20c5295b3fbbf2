#include "mkp/manikin/body.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <utility>

#include "mkp/manikin/manikin.hpp"

namespace mkp::manikin {
namespace {

using ::testing::HasSubstr;
constexpr double kPi = std::numbers::pi;
constexpr Side kSides[] = {Side::kLeft, Side::kRight};

double maxDiff(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff();
}
double minZ(const Manikin& m, std::size_t i, const BodyPose& body) {
  return mesh::bounds(mesh::transformed(m.members()[i].mesh_M, m.X_WM(i, {}, {}, body))).first.z();
}
BodyPose withArm(Side s, const ArmAngles& q) {
  BodyPose b;
  b.armOf(s) = q;
  return b;
}

TEST(manikin_Body, DefaultIsTodaysNeutralBody) {
  const BodyPose b;
  EXPECT_EQ(b, neutralBody());
  for (const Side s : kSides) {
    EXPECT_DOUBLE_EQ(b.armOf(s).shoulder_abduction, 5.0 * kPi / 180.0);
    EXPECT_EQ(b.armOf(s).shoulder_flexion, 0.0);
    EXPECT_EQ(b.armOf(s).elbow_flexion, 0.0);
  }
  EXPECT_EQ(b.posture, Posture::kStand);
  EXPECT_EQ(b.trunk_flexion, 0.0);
  EXPECT_EQ(b.pelvis_drop, 0.0);
}

TEST(manikin_Body, NeutralBodyPutsEveryMemberWhereTheRigidManikinHasIt) {
  for (const double H : {1.55, 1.75, 1.95}) {
    const Manikin m(H);
    const TrunkPose pose{0.4, -1.2, 0.8, 0.1};
    const HeadAngles head{0.3, -0.1, 0.5};
    for (std::size_t i = 0; i < m.members().size(); ++i) {
      EXPECT_LT(maxDiff(m.X_WM(i, pose, head, BodyPose{}), m.X_WM(i, pose, head)), 1e-12)
          << m.members()[i].name;
    }
    EXPECT_LT((m.p_WE(pose, head, BodyPose{}) - m.p_WE(pose, head)).norm(), 1e-12);
    EXPECT_LT((Manikin::gazeDir_W(pose, head, BodyPose{}) - Manikin::gazeDir_W(pose, head)).norm(),
              1e-15);
    EXPECT_LT(maxDiff(m.X_TH(head, BodyPose{}), m.X_TH(head)), 1e-15);
    EXPECT_LT(maxDiff(m.X_TU(BodyPose{}), Eigen::Isometry3d::Identity()), 1e-15);
  }
}

TEST(manikin_Body, MemberOrderIsUnchanged) {
  const Manikin m(1.75);
  const char* names[] = {"pelvis", "trunk",       "neck",      "head",   "upper_arm_l", "forearm_l",
                         "hand_l", "upper_arm_r", "forearm_r", "hand_r", "thigh_l",     "shank_l",
                         "foot_l", "thigh_r",     "shank_r",   "foot_r"};
  ASSERT_EQ(m.members().size(), 16u);
  for (std::size_t i = 0; i < 16; ++i) EXPECT_EQ(m.members()[i].name, names[i]);
}

TEST(manikin_Body, ArmLengthsFollowTheProportions) {
  const double H = 1.75;
  const Manikin m(H);
  EXPECT_NEAR(m.armReach(Side::kRight), (0.186 + 0.146 + 0.28 * 0.108) * H, 1e-12);
  EXPECT_EQ(m.armReach(Side::kLeft), m.armReach(Side::kRight));
  // The neutral arm's points lie on today's member axes: the hand member ends at the fingertip.
  const ArmPoints p = m.armPoints_W(Side::kRight, {}, BodyPose{});
  EXPECT_NEAR((p.elbow - p.shoulder).norm(), 0.186 * H, 1e-12);
  EXPECT_NEAR((p.wrist - p.elbow).norm(), 0.146 * H, 1e-12);
  EXPECT_NEAR((p.fingertip - p.wrist).norm(), 0.108 * H, 1e-12);
  EXPECT_NEAR(p.shoulder.z(), 0.818 * H, 1e-12);
  const Eigen::Isometry3d X_hand = m.X_WM(m.memberIndex("hand_r"), {}, {}, BodyPose{});
  EXPECT_LT((X_hand.translation() - 0.5 * (p.wrist + p.fingertip)).norm(), 1e-12);
}

TEST(manikin_Body, ShoulderFlexion90PointsTheArmForwardAtShoulderHeight) {
  const Manikin m(1.75);
  for (const Side s : kSides) {
    const ArmPoints p = m.armPoints_W(s, {}, withArm(s, {kPi / 2, 0, 0, 0, 0, 0, 0}));
    const Eigen::Vector3d expected = p.shoulder + Eigen::Vector3d(0, m.armReach(s), 0);
    EXPECT_LT((p.grasp - expected).norm(), 1e-12) << toString(s);
    EXPECT_NEAR(p.fingertip.z(), p.shoulder.z(), 1e-12);
    EXPECT_LT(
        (m.handAxis_W(s, {}, withArm(s, {kPi / 2, 0, 0, 0, 0, 0, 0})) - Eigen::Vector3d::UnitY())
            .norm(),
        1e-12);
  }
}

TEST(manikin_Body, Abduction90PointsTheArmSideways) {
  const Manikin m(1.75);
  for (const Side s : kSides) {
    const double out = s == Side::kRight ? 1.0 : -1.0;
    const ArmPoints p = m.armPoints_W(s, {}, withArm(s, {0, kPi / 2, 0, 0, 0, 0, 0}));
    EXPECT_LT((p.grasp - (p.shoulder + Eigen::Vector3d(out * m.armReach(s), 0, 0))).norm(), 1e-12);
  }
}

TEST(manikin_Body, ElbowRotationPronationAndWristSigns) {
  const Manikin m(1.75);
  const double fa = m.forearmLength(), g = m.graspOffset(), h = m.handLength();
  for (const Side s : kSides) {
    const double out = s == Side::kRight ? 1.0 : -1.0;
    // Elbow 90: forearm forward, elbow under the shoulder.
    ArmPoints p = m.armPoints_W(s, {}, withArm(s, {0, 0, 0, kPi / 2, 0, 0, 0}));
    EXPECT_LT((p.elbow - (p.shoulder - Eigen::Vector3d(0, 0, m.upperArmLength()))).norm(), 1e-12);
    EXPECT_LT((p.grasp - (p.elbow + Eigen::Vector3d(0, fa + g, 0))).norm(), 1e-12);
    // Internal rotation 90 with the elbow at 90: the forearm swings across the body (medially).
    p = m.armPoints_W(s, {}, withArm(s, {0, 0, kPi / 2, kPi / 2, 0, 0, 0}));
    EXPECT_LT((p.grasp - (p.elbow + Eigen::Vector3d(-out * (fa + g), 0, 0))).norm(), 1e-12);
    // Elbow 90, palm facing medially: palmar flexion turns the hand medially ...
    p = m.armPoints_W(s, {}, withArm(s, {0, 0, 0, kPi / 2, 0, kPi / 2, 0}));
    EXPECT_LT((p.fingertip - (p.wrist + Eigen::Vector3d(-out * h, 0, 0))).norm(), 1e-12);
    // ... after pronation 90 the palm faces down and palmar flexion turns the hand down.
    p = m.armPoints_W(s, {}, withArm(s, {0, 0, 0, kPi / 2, kPi / 2, kPi / 2, 0}));
    EXPECT_LT((p.fingertip - (p.wrist + Eigen::Vector3d(0, 0, -h))).norm(), 1e-12);
    // Thumb up: ulnar deviation turns the hand down (little-finger side).
    p = m.armPoints_W(s, {}, withArm(s, {0, 0, 0, kPi / 2, 0, 0, kPi / 2}));
    EXPECT_LT((p.fingertip - (p.wrist + Eigen::Vector3d(0, 0, -h))).norm(), 1e-12);
    // Pronation spins the hand about its own axis: the grasp point stays.
    const ArmPoints a = m.armPoints_W(s, {}, withArm(s, {0.3, 0.2, 0.1, 1.0, 0.0, 0.2, 0.1}));
    const ArmPoints b = m.armPoints_W(s, {}, withArm(s, {0.3, 0.2, 0.1, 1.0, 0.7, 0.0, 0.0}));
    EXPECT_LT((a.wrist - b.wrist).norm(), 1e-12);
  }
}

TEST(manikin_Body, LeftArmMirrorsTheRightOne) {
  const Manikin m(1.8);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Vector3d mirror(-1, 1, 1);
  for (int n = 0; n < 50; ++n) {
    ArmAngles q;
    for (std::size_t i = 0; i < kArmJoints; ++i) q.setValue(i, 1.5 * u(rng));
    BodyPose b;
    b.arm[0] = b.arm[1] = q;
    b.trunk_flexion = 0.5 * u(rng);
    const ArmPoints l = m.armPoints_W(Side::kLeft, {}, b);
    const ArmPoints r = m.armPoints_W(Side::kRight, {}, b);
    EXPECT_LT((l.grasp - r.grasp.cwiseProduct(mirror)).norm(), 1e-12);
    EXPECT_LT((l.elbow - r.elbow.cwiseProduct(mirror)).norm(), 1e-12);
    EXPECT_LT((l.fingertip - r.fingertip.cwiseProduct(mirror)).norm(), 1e-12);
  }
}

TEST(manikin_Body, ArmMembersFollowTheArmPoints) {
  const Manikin m(1.75);
  BodyPose b;
  b.armOf(Side::kLeft) = {1.2, 0.4, -0.3, 1.1, 0.5, -0.4, 0.2};
  b.trunk_flexion = 0.6;
  const TrunkPose pose{1, 2, 0.3, 0};
  const ArmPoints p = m.armPoints_W(Side::kLeft, pose, b);
  const auto centre = [&](const char* n) -> Eigen::Vector3d {
    return m.X_WM(m.memberIndex(n), pose, {}, b).translation();
  };
  EXPECT_LT((centre("upper_arm_l") - 0.5 * (p.shoulder + p.elbow)).norm(), 1e-12);
  EXPECT_LT((centre("forearm_l") - 0.5 * (p.elbow + p.wrist)).norm(), 1e-12);
  EXPECT_LT((centre("hand_l") - 0.5 * (p.wrist + p.fingertip)).norm(), 1e-12);
  // The capsule axis (z of the member) runs along the segment.
  const Eigen::Vector3d z = m.X_WM(m.memberIndex("forearm_l"), pose, {}, b).linear().col(2);
  EXPECT_NEAR(std::abs(z.dot((p.wrist - p.elbow).normalized())), 1.0, 1e-12);
}

/// A body with random arms and trunk flexion, and a random trunk pose (`reach`: its x and y
/// within that of the origin).
std::pair<BodyPose, TrunkPose> randomArmsAndTrunk(std::mt19937& rng, double reach) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  BodyPose b;
  for (const Side s : kSides) {
    for (std::size_t i = 0; i < kArmJoints; ++i) b.armOf(s).setValue(i, 1.4 * u(rng));
  }
  b.trunk_flexion = 0.7 * u(rng);
  const TrunkPose pose{reach * u(rng), reach * u(rng), 3 * u(rng), 0.2 * u(rng)};
  return {b, pose};
}

TEST(manikin_Body, JacobiansMatchCentralDifferences) {
  const Manikin m(1.75);
  std::mt19937 rng(11);
  for (int n = 0; n < 40; ++n) {
    const auto [b, pose] = randomArmsAndTrunk(rng, 1.0);
    for (const Side s : kSides) {
      const Eigen::Matrix<double, 3, 7> J = m.graspJacobian_W(s, pose, b);
      const Eigen::Matrix<double, 3, 7> Ja = m.handAxisJacobian_W(s, pose, b);
      const double eps = 1e-6;
      for (std::size_t i = 0; i < kArmJoints; ++i) {
        BodyPose hi = b, lo = b;
        hi.armOf(s).setValue(i, b.armOf(s).value(i) + eps);
        lo.armOf(s).setValue(i, b.armOf(s).value(i) - eps);
        const Eigen::Vector3d fd =
            (m.armPoints_W(s, pose, hi).grasp - m.armPoints_W(s, pose, lo).grasp) / (2 * eps);
        EXPECT_LT((J.col(static_cast<int>(i)) - fd).norm(), 1e-8) << armJointName(i);
        const Eigen::Vector3d fa =
            (m.handAxis_W(s, pose, hi) - m.handAxis_W(s, pose, lo)) / (2 * eps);
        EXPECT_LT((Ja.col(static_cast<int>(i)) - fa).norm(), 1e-8) << armJointName(i);
      }
      EXPECT_NEAR(m.handAxis_W(s, pose, b).norm(), 1.0, 1e-14);
    }
  }
}

// The reach solver's step takes the four at once (armKinematics_W); the same values to the bit,
// so that the agents' solves and every pose they agree on stay exactly as they were.
TEST(manikin_Body, ArmKinematicsAreTheFourFunctionsValuesToTheBit) {
  const Manikin m(1.68);
  std::mt19937 rng(12);
  for (int n = 0; n < 40; ++n) {
    auto [b, pose] = randomArmsAndTrunk(rng, 3.0);
    b.pelvis_drop = 0.1 + 0.2 * n / 40;
    for (const Side s : kSides) {
      const Manikin::ArmKinematics k = m.armKinematics_W(s, pose, b);
      EXPECT_EQ(k.grasp, m.armPoints_W(s, pose, b).grasp);
      EXPECT_EQ(k.hand_axis, m.handAxis_W(s, pose, b));
      EXPECT_EQ(k.grasp_jacobian, m.graspJacobian_W(s, pose, b));
      EXPECT_EQ(k.axis_jacobian, m.handAxisJacobian_W(s, pose, b));
    }
  }
}

TEST(manikin_Body, StoopTipsTheUpperBodyAboutTheHipAxis) {
  const double H = 1.75;
  const Manikin m(H);
  const double hip = 0.530 * H;
  const Eigen::Vector3d e0 = m.p_WE({}, {});
  for (const double a : {0.3, kPi / 3, kPi / 2}) {
    BodyPose b;
    b.posture = Posture::kStoop;
    b.trunk_flexion = a;
    const Eigen::Vector3d e = m.p_WE({}, {}, b);
    const double up = e0.z() - hip;
    EXPECT_NEAR(e.y(), e0.y() * std::cos(a) + up * std::sin(a), 1e-12);
    EXPECT_NEAR(e.z(), hip + up * std::cos(a) - e0.y() * std::sin(a), 1e-12);
    EXPECT_GT(e.y(), e0.y());
    EXPECT_LT(e.z(), e0.z());
    // The gaze tips down with the trunk; the head angles stay relative to it.
    EXPECT_LT(
        (Manikin::gazeDir_W({}, {}, b) - Eigen::Vector3d(0, std::cos(a), -std::sin(a))).norm(),
        1e-12);
    // Legs and pelvis stay, the upper body moves.
    for (std::size_t i = 0; i < m.members().size(); ++i) {
      const std::string& n = m.members()[i].name;
      const bool lower = n == "pelvis" || n.starts_with("thigh") || n.starts_with("shank") ||
                         n.starts_with("foot");
      EXPECT_EQ(maxDiff(m.X_WM(i, {}, {}, b), m.X_WM(i, {}, {})) < 1e-12, lower) << n;
    }
  }
  // At 90 deg the eye is about as far forward as it was above the hips.
  BodyPose b;
  b.trunk_flexion = kPi / 2;
  EXPECT_NEAR(m.p_WE({}, {}, b).y(), e0.z() - hip, 1e-12);
}

TEST(manikin_Body, SquatKeepsTheFeetFlatAndLowersTheHips) {
  const double H = 1.75;
  const Manikin m(H);
  const double thigh = (0.530 - 0.285) * H, shank = (0.285 - 0.039) * H;
  for (const double f : {0.05, 0.15, 0.30}) {
    BodyPose b;
    b.posture = Posture::kSquat;
    b.pelvis_drop = f * H;
    EXPECT_EQ(m.checkBody(b), std::nullopt);
    for (const Side s : kSides) {
      const LegPoints l = m.legPoints_T(s, b);
      const LegPoints l0 = m.legPoints_T(s, BodyPose{});
      EXPECT_NEAR(l.hip.z(), 0.530 * H - f * H, 1e-12);
      EXPECT_LT((l.ankle - l0.ankle).norm(), 1e-12);  // the feet stay
      EXPECT_NEAR((l.knee - l.hip).norm(), thigh, 1e-12);
      EXPECT_NEAR((l.ankle - l.knee).norm(), shank, 1e-12);
      EXPECT_GT(l.knee.y(), 0.0);  // knees forward
      EXPECT_NEAR(l.knee.x(), l.hip.x(), 1e-12);
    }
    for (const char* foot : {"foot_l", "foot_r"}) {
      EXPECT_NEAR(minZ(m, m.memberIndex(foot), b), 0.0, 1e-12) << foot;  // soles on the floor
    }
    for (std::size_t i = 0; i < m.members().size(); ++i) {
      EXPECT_GE(minZ(m, i, b), -1e-9) << m.members()[i].name;
    }
    // The upper body comes down with the hips.
    EXPECT_NEAR(m.p_WE({}, {}, b).z(), m.p_WE({}, {}).z() - f * H, 1e-12);
  }
}

TEST(manikin_Body, KneelPutsTheRightKneeAndShankOnTheFloor) {
  const double H = 1.75;
  const Manikin m(H);
  const BodyLimits lim = bodyLimits(Posture::kKneel);
  EXPECT_NEAR(lim.pelvis_drop_lo, 0.530 - 0.245 - 0.045, 1e-12);
  for (const double f :
       {lim.pelvis_drop_lo, 0.5 * (lim.pelvis_drop_lo + lim.pelvis_drop_hi), lim.pelvis_drop_hi}) {
    BodyPose b;
    b.posture = Posture::kKneel;
    b.pelvis_drop = f * H;
    b.trunk_flexion = 0.3;
    EXPECT_EQ(m.checkBody(b), std::nullopt);
    const LegPoints r = m.legPoints_T(Side::kRight, b);
    const LegPoints l = m.legPoints_T(Side::kLeft, b);
    EXPECT_NEAR(r.hip.z(), 0.530 * H - f * H, 1e-12);
    EXPECT_NEAR(l.hip.z(), 0.530 * H - f * H, 1e-12);
    // Thigh capsule resting on the floor, kKneelClearance above it (the kneepad).
    EXPECT_NEAR(r.knee.z(), 0.045 * H + kKneelClearance, 1e-12);
    EXPECT_LT(r.ankle.y(), r.knee.y());  // shank back along the floor
    EXPECT_NEAR(r.ankle.z(), 0.028 * H + kKneelClearance, 1e-12);
    EXPECT_NEAR((r.knee - r.hip).norm(), (0.530 - 0.285) * H, 1e-12);
    EXPECT_NEAR((l.knee - l.hip).norm(), (0.530 - 0.285) * H, 1e-12);
    EXPECT_NEAR((l.ankle - l.knee).norm(), (0.285 - 0.039) * H, 1e-12);
    EXPECT_GT(l.ankle.y(), 0.2 * H);  // left foot forward
    EXPECT_GT(l.knee.z(), 0.2 * H);   // left knee up
    EXPECT_NEAR(minZ(m, m.memberIndex("thigh_r"), b), kKneelClearance, 0.002 * H);
    EXPECT_NEAR(minZ(m, m.memberIndex("shank_r"), b), kKneelClearance, 0.002 * H);
    EXPECT_NEAR(minZ(m, m.memberIndex("foot_l"), b), 0.0, 1e-12);
    for (std::size_t i = 0; i < m.members().size(); ++i) {
      EXPECT_GE(minZ(m, i, b), -1e-9) << m.members()[i].name << " at drop " << f;
    }
  }
}

TEST(manikin_Limits, CheckNamesTheFirstBadValue) {
  const Manikin m(1.75);
  EXPECT_EQ(m.checkBody(BodyPose{}), std::nullopt);
  BodyPose b;
  b.armOf(Side::kRight).shoulder_flexion = 3.2;
  EXPECT_EQ(m.checkBody(b), "right shoulder_flexion 3.2 rad outside [-1.05, 3.14]");
  b = BodyPose{};
  b.armOf(Side::kLeft).elbow_flexion = std::nan("");
  EXPECT_THAT(m.checkBody(b).value(), HasSubstr("left elbow_flexion is not finite"));
  b = BodyPose{};
  b.trunk_flexion = 1.2;  // fine when stooping, not when standing
  EXPECT_THAT(m.checkBody(b).value(), HasSubstr("trunk_flexion 1.2 rad outside [-0.17, 0.35]"));
  b.posture = Posture::kStoop;
  EXPECT_EQ(m.checkBody(b), std::nullopt);
  b.pelvis_drop = 0.4;
  EXPECT_THAT(m.checkBody(b).value(),
              HasSubstr("pelvis_drop 0.4 m outside [0.00, 0.02] for stoop"));
  b.posture = Posture::kSquat;  // the squat allows the drop but not that much trunk flexion
  EXPECT_THAT(m.checkBody(b).value(),
              HasSubstr("trunk_flexion 1.2 rad outside [0.00, 1.05] for squat"));
  b.trunk_flexion = 0.9;
  EXPECT_EQ(m.checkBody(b), std::nullopt);
  b.posture = static_cast<Posture>(7);
  EXPECT_THAT(m.checkBody(b).value(), HasSubstr("posture 7"));
  EXPECT_THROW((void)bodyLimits(static_cast<Posture>(7)), std::invalid_argument);
}

TEST(manikin_Limits, ArmLimitsAreTheAaosRanges) {
  const ArmLimits& l = armLimits();
  const double d = kPi / 180;
  EXPECT_DOUBLE_EQ(l.hi[0], 180 * d);
  EXPECT_DOUBLE_EQ(l.lo[0], -60 * d);
  EXPECT_DOUBLE_EQ(l.hi[3], 150 * d);
  EXPECT_DOUBLE_EQ(l.lo[4], -80 * d);
  EXPECT_DOUBLE_EQ(l.hi[6], 30 * d);
  for (std::size_t i = 0; i < kArmJoints; ++i) {
    EXPECT_LT(l.lo[i], l.hi[i]) << armJointName(i);
    // The neutral arm is inside every range.
    EXPECT_GE(BodyPose{}.arm[0].value(i), l.lo[i]);
    EXPECT_LE(BodyPose{}.arm[0].value(i), l.hi[i]);
  }
}

TEST(manikin_Limits, ClampBringsEveryValueInside) {
  const Manikin m(1.75);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-6.0, 6.0);
  for (int n = 0; n < 200; ++n) {
    BodyPose b;
    for (const Side s : kSides) {
      for (std::size_t i = 0; i < kArmJoints; ++i) b.armOf(s).setValue(i, u(rng));
    }
    b.trunk_flexion = u(rng);
    b.pelvis_drop = u(rng);
    b.posture = static_cast<Posture>(n % 4);
    if (n % 7 == 0) b.armOf(Side::kLeft).wrist_flexion = std::nan("");
    const BodyPose c = m.clampBody(b);
    EXPECT_EQ(m.checkBody(c), std::nullopt) << m.checkBody(c).value_or("");
    EXPECT_EQ(c.posture, b.posture);
    // Values already inside are kept.
    EXPECT_EQ(m.clampBody(c), c);
  }
  BodyPose nan_body;
  nan_body.armOf(Side::kRight).shoulder_abduction = std::nan("");
  EXPECT_EQ(m.clampBody(nan_body), BodyPose{});  // a non-finite value becomes the neutral one
}

TEST(manikin_Names, PostureAndSideStrings) {
  for (const Posture p : {Posture::kStand, Posture::kStoop, Posture::kSquat, Posture::kKneel}) {
    EXPECT_EQ(parsePosture(toString(p)), p);
  }
  EXPECT_EQ(toString(Posture::kKneel), "kneel");
  EXPECT_EQ(parsePosture("sit"), std::nullopt);
  EXPECT_EQ(parsePosture("Stand"), std::nullopt);
  EXPECT_EQ(toString(Side::kLeft), "left");
  EXPECT_EQ(toString(Side::kRight), "right");
  EXPECT_EQ(armJointName(4), "forearm_pronation");
  EXPECT_THROW((void)armJointName(7), std::invalid_argument);
  ArmAngles q;
  for (std::size_t i = 0; i < kArmJoints; ++i) q.setValue(i, 0.1 * static_cast<double>(i + 1));
  EXPECT_DOUBLE_EQ(q.wrist_deviation, 0.7);
  EXPECT_EQ(q.shoulder_rotation, q.value(2));
  EXPECT_THROW(q.setValue(7, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace mkp::manikin
