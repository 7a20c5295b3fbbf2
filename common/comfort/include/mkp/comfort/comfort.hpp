#pragma once
// Comfort of the head-neck posture q_b = (alpha, beta, theta_b) relative to the trunk (see
// mkp/manikin/manikin.hpp for the angle conventions), by two published methods:
//
//  * RULA neck score: L. McAtamney & E. N. Corlett, "RULA: a survey method for the investigation
//    of work-related upper limb disorders", Applied Ergonomics 24(2) (1993) 91-99.
//  * ISO 11226:2000, Ergonomics - Evaluation of static working postures, clause 4.2 (head and
//    neck posture), Table 1 step 1 and the holding-time step 2.
//
// Angle mapping (documented approximation). The manikin trunk is upright and only yaws, so:
//  * neck flexion (head relative to trunk, RULA and ISO) = alpha. Exactly: the projection of the
//    head axis z_H on the head's own sagittal plane makes the angle alpha with z_T, whatever
//    beta and theta_b are, because R_TH = Rz(theta_b) Rx(-alpha) Ry(beta).
//  * lateral bending = beta, axial rotation (twist) = theta_b.
//  * head inclination (ISO: head relative to the vertical) = trunk inclination + alpha, with the
//    trunk inclination passed by the caller (0 for this manikin). ISO measures the head by a line
//    through anatomical landmarks (ear-eye line / cervical spine); here the head frame z_H stands
//    for it, so "0" is the neutral head of the manikin, not a landmark-based zero.
//
// Band edges: a value on an edge belongs to the more favourable band (RULA 10 deg -> 1 point,
// ISO 25 deg -> acceptable). Extension is any negative flexion beyond a 1e-9 rad tolerance that
// absorbs round-off (e.g. from headAnglesToward).
//
// All functions are pure and thread-safe.

#include <string>
#include <string_view>

#include "mkp/manikin/manikin.hpp"

namespace mkp::comfort {

// ------------------------------------------------------------------------------------------
// RULA (neck only)

/// RULA leaves "neck twisted" and "neck side-bending" to the observer. We call them present
/// beyond 10 deg: the smallest deviation an observer reliably sees, and the lateral-bending
/// limit ISO 11226 uses for the head, so the two methods agree on side-bending.
struct RulaThresholds {
  double twist_deg = 10.0;      // |theta_b| above this: +1 (neck twisted)
  double side_bend_deg = 10.0;  // |beta| above this: +1 (neck side-bending)
};

struct RulaNeck {
  int score = 1;          // 1..6 = flexion_score + twisted + side_bent
  int flexion_score = 1;  // 1: 0-10 deg, 2: 10-20 deg, 3: > 20 deg, 4: in extension
  bool twisted = false;
  bool side_bent = false;
  double neck_flexion_deg = 0;  // alpha, the angle that was scored
};

/// RULA neck score (McAtamney & Corlett 1993, Fig. 2 "Group A... neck"): the neck angle is the
/// head relative to the trunk, i.e. alpha. `trunk_flexion_rad` (forward lean of the trunk from the
/// vertical) does not enter the neck score, which RULA takes relative to the trunk; it is
/// accepted so callers can pass the same arguments as to the ISO evaluation.
[[nodiscard]] RulaNeck rulaNeckScore(const manikin::HeadAngles& head, double trunk_flexion_rad = 0);
[[nodiscard]] RulaNeck rulaNeckScore(const manikin::HeadAngles& head, double trunk_flexion_rad,
                                     const RulaThresholds& thresholds);

// ------------------------------------------------------------------------------------------
// ISO 11226:2000, head and neck

enum class Iso11226 { acceptable, conditional, not_acceptable };
/// "acceptable", "conditional", "not_acceptable".
[[nodiscard]] std::string_view toString(Iso11226 v);

/// The rule of ISO 11226 Table 1 (step 1) or step 2 that produced a criterion's verdict.
enum class IsoRule {
  kWithinLimits,                // every criterion acceptable
  kHeadInclinationHoldingTime,  // head inclination 25-85 deg: acceptable within the maximum
                                // holding time of step 2 (ISO 11226 Fig. 2) -> conditional
  kHeadInclinationOver85,       // head inclination > 85 deg -> not acceptable
  kHeadExtensionUnsupported,    // head inclination < 0 without full head support
  kNeckFlexionOver25,           // neck flexion > 25 deg -> not acceptable
  kNeckExtension,               // neck flexion < 0 (extension) -> not acceptable
  kAxialRotationOver45,         // |axial rotation| > 45 deg -> not acceptable
  kLateralBendingOver10,        // |lateral bending| > 10 deg -> not acceptable
};
/// Short machine-friendly name, e.g. "neck_flexion_over_25".
[[nodiscard]] std::string_view toString(IsoRule r);

struct IsoOptions {
  double trunk_inclination_rad = 0;   // forward inclination of the trunk from the vertical
  bool head_fully_supported = false;  // ISO: backward head inclination is acceptable if so
};

struct IsoCriterion {
  Iso11226 verdict = Iso11226::acceptable;
  IsoRule rule = IsoRule::kWithinLimits;  // kWithinLimits when this criterion is acceptable
  double angle_deg = 0;                   // the angle that was evaluated
};

struct IsoHeadNeck {
  Iso11226 verdict = Iso11226::acceptable;         // the worst of the four criteria
  IsoRule deciding_rule = IsoRule::kWithinLimits;  // first criterion (order below) with it
  IsoCriterion head_inclination;                   // trunk inclination + alpha
  IsoCriterion neck_flexion;                       // alpha
  IsoCriterion axial_rotation;                     // theta_b
  IsoCriterion lateral_bending;                    // beta
};

/// ISO 11226:2000 4.2 for the head and neck:
///  - head inclination: 0..25 acceptable; (25, 85] conditional (step 2: holding time, not
///    modelled here); > 85 not acceptable; < 0 not acceptable unless the head is fully supported
///    (then acceptable);
///  - neck flexion: 0..25 acceptable; > 25 or < 0 (extension) not acceptable;
///  - axial rotation: |theta_b| <= 45 acceptable, beyond not acceptable;
///  - lateral bending: |beta| <= 10 acceptable, beyond not acceptable.
/// With the upright trunk (inclination 0) head inclination equals neck flexion, so the
/// conditional band of the head is shadowed by the neck rule; it shows with a leaning trunk.
[[nodiscard]] IsoHeadNeck iso11226HeadNeck(const manikin::HeadAngles& head,
                                           const IsoOptions& options = {});

// ------------------------------------------------------------------------------------------
// Deviation from the neutral head and the overall report

/// Signed deviations from the neutral head (q_b = 0), deg, and the total rotation angle of R_TH
/// (geodesic distance to the identity), deg, >= 0.
struct NeutralDeviation {
  double flexion_deg = 0;         // alpha: + looking down
  double lateral_bend_deg = 0;    // beta: + to the right
  double axial_rotation_deg = 0;  // theta_b: + to the left
  double total_deg = 0;
};
[[nodiscard]] NeutralDeviation neutralDeviation(const manikin::HeadAngles& head);

// ------------------------------------------------------------------------------------------
// Joint-range discomfort and the posture ranking

/// The range of one head angle (rad), lower < 0 < upper: the neutral head is at 0.
struct AngleRange {
  double lower = 0, upper = 0;
};
struct HeadRanges {
  AngleRange alpha, beta, theta_b;
};

/// The joint-range discomfort of J. Yang, R. T. Marler, H. Kim, J. Arora, K. Abdel-Malek,
/// "Multi-objective optimization for upper body posture prediction", 10th AIAA/ISSMO
/// Multidisciplinary Analysis and Optimization Conference (2004), the "Santos" discomfort:
///   range  = Σ_i γ_i Δq_i²,  Δq_i = (q_i − q_i^N) / (q_i^U − q_i^L)  (deviation from neutral,
///            normalised by the range; γ_i = 1 for the three head angles);
///   limits = Σ_i QU_i + QL_i,  QU_i = (0.5 sin(5 (q^U − q)/(q^U − q^L) + 1.571) + 0.5)^100
///            (≈ 0 inside the range, rising to 1 within about a tenth of it from the limit U;
///            QL_i alike at L);
///   total  = range + G · limits with G = 1e6 (the paper's weight; it divides the whole sum by G,
///            which changes no ranking, so the total keeps the range term's scale).
/// Angles beyond the range are clamped onto it for the limit terms (the penalty is then 1).
struct Discomfort {
  double range = 0;
  double limits = 0;
  double total = 0;
};
[[nodiscard]] Discomfort jointDiscomfort(const manikin::HeadAngles& head, const HeadRanges& ranges);

/// How two head postures compare: ISO 11226 first (acceptable before conditional before not
/// acceptable), then the joint-range discomfort. Lower is better; used by the comfort and
/// navigator agents so that both agree on "more comfortable".
struct PostureRank {
  int iso = 0;  // 0 acceptable, 1 conditional, 2 not acceptable
  double discomfort = 0;
  [[nodiscard]] bool betterThan(const PostureRank& o, double tolerance = 1e-9) const {
    if (iso != o.iso) return iso < o.iso;
    return discomfort < o.discomfort - tolerance;
  }
};
[[nodiscard]] PostureRank rankPosture(const manikin::HeadAngles& head, const HeadRanges& ranges,
                                      const IsoOptions& options = {});

struct ComfortOptions {
  double trunk_inclination_rad = 0;
  bool head_fully_supported = false;
  RulaThresholds rula;
};

struct ComfortReport {
  manikin::HeadAngles head;
  NeutralDeviation deviation;
  RulaNeck rula;
  IsoHeadNeck iso;
};

[[nodiscard]] ComfortReport assessHead(const manikin::HeadAngles& head,
                                       const ComfortOptions& options = {});
/// One line for logs and reports, e.g.
/// "flex 12.0 bend 0.0 rot -30.0 deg (total 32.2) | RULA neck 2 | ISO 11226 acceptable".
[[nodiscard]] std::string describe(const ComfortReport& report);

}  // namespace mkp::comfort
