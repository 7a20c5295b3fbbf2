#include "posture_core.hpp"

#include <algorithm>
#include <stdexcept>

namespace mkp::agents {

PostureCore::PostureCore(std::shared_ptr<const task::TaskModel> model) : model_(std::move(model)) {
  if (!model_) throw std::invalid_argument("posture agent: null task model");
}

std::unique_ptr<const agent::Agent> PostureCore::make(const agent::Context& context) {
  agent::rejectOptions("posture", context.args);
  return std::make_unique<PostureCore>(std::make_shared<const task::TaskModel>(
      task::TaskModel::fromScene(context.scene, context.environment)));
}

manikin::Posture PostureCore::askedPosture(const bb::DynamicState& s) const {
  if (!s.reach_set) return manikin::Posture::kStand;
  const manikin::Manikin& m = model_->manikin();
  const double H = m.stature();
  const double h = s.reach[2] - s.z;
  const manikin::BodyPose rest{};
  const double shoulder =
      m.armPoints_W(task::reachingSide(m, s), manikin::TrunkPose{0, 0, 0, 0}, rest).shoulder.z();
  const double R = std::min(m.armReach(manikin::Side::kLeft), m.armReach(manikin::Side::kRight));
  if (h >= shoulder - kStandReach * R) return manikin::Posture::kStand;
  if (h >= kStoopFloor * H) return manikin::Posture::kStoop;
  if (h >= kSquatFloor * H) return manikin::Posture::kSquat;
  return manikin::Posture::kKneel;
}

agent::Output PostureCore::compute(const bb::DynamicState& s, const agent::Memory& memory) const {
  agent::Output out;
  Memory mem = memory.as<Memory>();
  const auto asked = static_cast<std::uint32_t>(askedPosture(s));
  const bool held = mem.changed && s.tick - mem.last_change_tick < kHoldTicks;
  // Only for a low point: lowering the body does not help a point at shoulder height.
  if (s.reach_set && asked > 0 && !held && s.posture >= asked && s.posture < 3 &&
      !task::handReached(model_->manikin(), s)) {
    // The upper body meets something while the hand is not there: one class lower.
    static constexpr const char* kUpper[] = {"trunk", "neck", "head"};
    bool upper_collides = false;
    for (const char* name : kUpper) {
      if (model_->memberCollides(s, model_->manikin().memberIndex(name))) {
        upper_collides = true;
        break;
      }
    }
    if (upper_collides) mem.escalation = s.posture + 1 - asked;
  }
  // Stalled: the hand has come no nearer for kStallTicks while it is not there. A standing
  // manikin held back by a rail, a machine's edge or its own feet leans over it once it may
  // stoop; a stoop that stalls goes down to a squat, a squat to a kneel.
  if (s.reach_set) {
    const task::HandReach hand = task::handReach(model_->manikin(), s);
    if (mem.best_tick == 0 || hand.distance < mem.best_distance) {
      mem.best_distance = hand.distance;
      mem.best_tick = s.tick + 1;  // 0 means "not started"
    }
    const bool stalled = !hand.reached && s.tick + 1 - mem.best_tick > kStallTicks;
    // A point the standing arm is asked for (above the waist) gains nothing from a squat or a
    // kneel: its stall goes as far as the stoop.
    const std::uint32_t deepest = asked == 0 ? 1U : 3U;
    if (stalled && !held && s.posture < deepest && s.posture >= asked) {
      mem.escalation = s.posture + 1 - asked;
      mem.best_distance = hand.distance;
      mem.best_tick = s.tick + 1;
    }
    // The hand there in a body the asked class also holds (a stoop that ended upright): back up.
    if (hand.reached && s.posture > asked && !held) {
      const manikin::BodyLimits lim = manikin::bodyLimits(static_cast<manikin::Posture>(asked));
      const double H = model_->manikin().stature();
      if (s.trunk_flexion >= lim.trunk_flexion_lo && s.trunk_flexion <= lim.trunk_flexion_hi &&
          s.pelvis_drop >= lim.pelvis_drop_lo * H && s.pelvis_drop <= lim.pelvis_drop_hi * H)
        mem.escalation = 0;
    }
  } else {
    mem.best_tick = 0;
  }
  mem.escalation = s.reach_set ? std::min(mem.escalation, 3 - asked) : 0;
  std::uint32_t wanted = asked + mem.escalation;
  // Near the spot, or farther out on the approach's line where a way that walks the trunk in
  // starts: the body walks in as it will stand there (the pose's way is not asked: it would cost
  // an arm search in every room with an approach, and taking the class a little early on the
  // line is harmless to a trunk that walks in along it).
  if (task::nearOrBehindPostedSpot(s)) {
    if (const auto pose = spot_pose_.at(*model_, task::atSpot(s), std::nullopt))
      wanted = static_cast<std::uint32_t>(pose->posture());
  }
  if (wanted != s.posture && !held) {
    out.proposals.posture_op = static_cast<std::uint32_t>(bb::PostureOp::kSet);
    out.proposals.posture = wanted;
    mem.changed = 1;
    mem.last_change_tick = s.tick;
  }
  out.memory = agent::Memory::of(mem);
  return out;
}

}  // namespace mkp::agents
