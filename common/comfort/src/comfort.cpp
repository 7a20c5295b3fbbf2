#include "mkp/comfort/comfort.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace mkp::comfort {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;
/// Round-off tolerance: a flexion of -1e-12 rad is neutral, not extension.
constexpr double kTolDeg = 1e-9 * kRadToDeg;

void requireFinite(const manikin::HeadAngles& h, double extra, const char* extra_name) {
  if (!(std::isfinite(h.alpha) && std::isfinite(h.beta) && std::isfinite(h.theta_b) &&
        std::isfinite(extra))) {
    std::ostringstream msg;
    msg << "comfort: angles must be finite, got alpha=" << h.alpha << " beta=" << h.beta
        << " theta_b=" << h.theta_b << " " << extra_name << "=" << extra << " (rad)";
    throw std::invalid_argument(msg.str());
  }
}

int severity(Iso11226 v) { return static_cast<int>(v); }

IsoCriterion criterion(double angle_deg, Iso11226 verdict, IsoRule rule) {
  return IsoCriterion{verdict, verdict == Iso11226::acceptable ? IsoRule::kWithinLimits : rule,
                      angle_deg};
}

}  // namespace

// ------------------------------------------------------------------------------------------

RulaNeck rulaNeckScore(const manikin::HeadAngles& head, double trunk_flexion_rad) {
  return rulaNeckScore(head, trunk_flexion_rad, RulaThresholds{});
}

RulaNeck rulaNeckScore(const manikin::HeadAngles& head, double trunk_flexion_rad,
                       const RulaThresholds& thresholds) {
  requireFinite(head, trunk_flexion_rad, "trunk_flexion");
  RulaNeck r;
  r.neck_flexion_deg = head.alpha * kRadToDeg;
  const double f = r.neck_flexion_deg;
  if (f < -kTolDeg) {
    r.flexion_score = 4;  // in extension
  } else if (f <= 10.0 + kTolDeg) {
    r.flexion_score = 1;
  } else if (f <= 20.0 + kTolDeg) {
    r.flexion_score = 2;
  } else {
    r.flexion_score = 3;
  }
  r.twisted = std::abs(head.theta_b * kRadToDeg) > thresholds.twist_deg + kTolDeg;
  r.side_bent = std::abs(head.beta * kRadToDeg) > thresholds.side_bend_deg + kTolDeg;
  r.score = r.flexion_score + (r.twisted ? 1 : 0) + (r.side_bent ? 1 : 0);
  return r;
}

// ------------------------------------------------------------------------------------------

std::string_view toString(Iso11226 v) {
  switch (v) {
    case Iso11226::acceptable:
      return "acceptable";
    case Iso11226::conditional:
      return "conditional";
    case Iso11226::not_acceptable:
      return "not_acceptable";
  }
  return "unknown";
}

std::string_view toString(IsoRule r) {
  switch (r) {
    case IsoRule::kWithinLimits:
      return "within_limits";
    case IsoRule::kHeadInclinationHoldingTime:
      return "head_inclination_holding_time";
    case IsoRule::kHeadInclinationOver85:
      return "head_inclination_over_85";
    case IsoRule::kHeadExtensionUnsupported:
      return "head_extension_unsupported";
    case IsoRule::kNeckFlexionOver25:
      return "neck_flexion_over_25";
    case IsoRule::kNeckExtension:
      return "neck_extension";
    case IsoRule::kAxialRotationOver45:
      return "axial_rotation_over_45";
    case IsoRule::kLateralBendingOver10:
      return "lateral_bending_over_10";
  }
  return "unknown";
}

IsoHeadNeck iso11226HeadNeck(const manikin::HeadAngles& head, const IsoOptions& options) {
  requireFinite(head, options.trunk_inclination_rad, "trunk_inclination");
  IsoHeadNeck out;

  const double incl = (options.trunk_inclination_rad + head.alpha) * kRadToDeg;
  if (incl < -kTolDeg) {
    out.head_inclination =
        options.head_fully_supported
            ? criterion(incl, Iso11226::acceptable, IsoRule::kWithinLimits)
            : criterion(incl, Iso11226::not_acceptable, IsoRule::kHeadExtensionUnsupported);
  } else if (incl <= 25.0 + kTolDeg) {
    out.head_inclination = criterion(incl, Iso11226::acceptable, IsoRule::kWithinLimits);
  } else if (incl <= 85.0 + kTolDeg) {
    out.head_inclination =
        criterion(incl, Iso11226::conditional, IsoRule::kHeadInclinationHoldingTime);
  } else {
    out.head_inclination =
        criterion(incl, Iso11226::not_acceptable, IsoRule::kHeadInclinationOver85);
  }

  const double flex = head.alpha * kRadToDeg;
  if (flex < -kTolDeg) {
    out.neck_flexion = criterion(flex, Iso11226::not_acceptable, IsoRule::kNeckExtension);
  } else if (flex <= 25.0 + kTolDeg) {
    out.neck_flexion = criterion(flex, Iso11226::acceptable, IsoRule::kWithinLimits);
  } else {
    out.neck_flexion = criterion(flex, Iso11226::not_acceptable, IsoRule::kNeckFlexionOver25);
  }

  const double rot = head.theta_b * kRadToDeg;
  out.axial_rotation =
      std::abs(rot) <= 45.0 + kTolDeg
          ? criterion(rot, Iso11226::acceptable, IsoRule::kWithinLimits)
          : criterion(rot, Iso11226::not_acceptable, IsoRule::kAxialRotationOver45);

  const double bend = head.beta * kRadToDeg;
  out.lateral_bending =
      std::abs(bend) <= 10.0 + kTolDeg
          ? criterion(bend, Iso11226::acceptable, IsoRule::kWithinLimits)
          : criterion(bend, Iso11226::not_acceptable, IsoRule::kLateralBendingOver10);

  for (const IsoCriterion* c :
       {&out.head_inclination, &out.neck_flexion, &out.axial_rotation, &out.lateral_bending}) {
    if (severity(c->verdict) > severity(out.verdict)) {
      out.verdict = c->verdict;
      out.deciding_rule = c->rule;
    }
  }
  return out;
}

// ------------------------------------------------------------------------------------------

NeutralDeviation neutralDeviation(const manikin::HeadAngles& head) {
  requireFinite(head, 0.0, "unused");
  NeutralDeviation d;
  d.flexion_deg = head.alpha * kRadToDeg;
  d.lateral_bend_deg = head.beta * kRadToDeg;
  d.axial_rotation_deg = head.theta_b * kRadToDeg;
  // R_TH = Rz(theta_b) Rx(-alpha) Ry(beta), as in mkp/manikin/manikin.hpp.
  const Eigen::Matrix3d R_TH = (Eigen::AngleAxisd(head.theta_b, Eigen::Vector3d::UnitZ()) *
                                Eigen::AngleAxisd(-head.alpha, Eigen::Vector3d::UnitX()) *
                                Eigen::AngleAxisd(head.beta, Eigen::Vector3d::UnitY()))
                                   .toRotationMatrix();
  d.total_deg = Eigen::AngleAxisd(R_TH).angle() * kRadToDeg;
  return d;
}

namespace {
double limitPenalty(double distance_to_limit, double span) {
  const double x = std::clamp(distance_to_limit / span, 0.0, 1.0);
  return std::pow(0.5 * std::sin(5.0 * x + 1.571) + 0.5, 100.0);
}
}  // namespace

Discomfort jointDiscomfort(const manikin::HeadAngles& head, const HeadRanges& ranges) {
  requireFinite(head, 0.0, "unused");
  Discomfort d;
  const std::pair<double, AngleRange> joints[3] = {
      {head.alpha, ranges.alpha}, {head.beta, ranges.beta}, {head.theta_b, ranges.theta_b}};
  for (const auto& [q, r] : joints) {
    const double span = r.upper - r.lower;
    if (!(span > 0)) {
      throw std::invalid_argument("comfort: a joint range must have lower < upper, got [" +
                                  std::to_string(r.lower) + ", " + std::to_string(r.upper) + "]");
    }
    const double dq = q / span;  // neutral at 0
    d.range += dq * dq;
    d.limits += limitPenalty(r.upper - q, span) + limitPenalty(q - r.lower, span);
  }
  constexpr double kLimitWeight = 1e6;
  d.total = d.range + kLimitWeight * d.limits;
  return d;
}

PostureRank rankPosture(const manikin::HeadAngles& head, const HeadRanges& ranges,
                        const IsoOptions& options) {
  return PostureRank{severity(iso11226HeadNeck(head, options).verdict),
                     jointDiscomfort(head, ranges).total};
}

ComfortReport assessHead(const manikin::HeadAngles& head, const ComfortOptions& options) {
  ComfortReport r;
  r.head = head;
  r.deviation = neutralDeviation(head);
  r.rula = rulaNeckScore(head, options.trunk_inclination_rad, options.rula);
  r.iso = iso11226HeadNeck(head,
                           IsoOptions{options.trunk_inclination_rad, options.head_fully_supported});
  return r;
}

std::string describe(const ComfortReport& report) {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "flex %.1f bend %.1f rot %.1f deg (total %.1f) | RULA neck %d | ISO 11226 %s",
                report.deviation.flexion_deg, report.deviation.lateral_bend_deg,
                report.deviation.axial_rotation_deg, report.deviation.total_deg, report.rula.score,
                std::string(toString(report.iso.verdict)).c_str());
  std::string s(buf);
  if (report.iso.verdict != Iso11226::acceptable) {
    s += " (";
    s += toString(report.iso.deciding_rule);
    s += ")";
  }
  return s;
}

}  // namespace mkp::comfort
