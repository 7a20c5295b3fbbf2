#pragma once
// Navigator agent: global perception as one more elementary agent (Bidault et al., section 1:
// local methods fail in local minima, so the paper mixes them with "the global view ability of a
// human operator"; this agent is that global view, automated). It acts only through the
// blackboard: it proposes a route (intermediate targets) and a standing spot, which attraction
// follows; repulsion, visibility and head orientation keep doing the local work on the way.
//
// Plan, from a snapshot:
//  1. Viewing spots. Candidate trunk positions on rings round the target's floor point (every
//     `cell` in distance and along the ring), the trunk facing the target, the head aimed at it.
//     A candidate is kept when the aim is within the head's joint limits, the eye-target
//     distance within the task's viewing distance, the real body collision-free and the vision
//     cone at its minimum width free: the solve predicate apart from stillness. On every one of
//     72 rays from the target's floor point, the spot 2 mm beyond the head's pitch limit is a
//     candidate too: under an overhead opening the views can lie in a band narrower than a cell,
//     between that limit and the edge that hides the target further out. Candidates are
//     tried in order of their ISO 11226 class (mkp::comfort::rankPosture), then of their
//     straight distance from the manikin: the nearest acceptable view first; the comfort agent
//     refines the posture once there. Spots where the agents already stalled are skipped. Where
//     the head's pitch limit keeps every aim beyond the task's viewing distance (a target high
//     above the eyes, seen through an overhead opening), the distance band is moved out to begin
//     where the neck can first aim (|h| / sin of the limit), its width kept.
//     With a reach in the task (issue 25), the spots are reach spots instead
//     (mkp/task/reach_spots.hpp): grid cells within reach of the reach point's floor point,
//     facing it (and, with an approach, facing along it from behind the point), nearest to the
//     manikin first, tried a posture class at a time from standing to kneeling; a spot holds in a
//     class when a reach pose of that class does there (task::reachPoseAt: the arm solved onto the
//     point, no member in an obstacle, the target seen when also asked). The spot is posted with
//     the heading it was found at; the posture and reach agents take the pose there once the
//     trunk is near it. The spots whose arm has a way to the pose (task::directWay) come first,
//     every class, before those without; with an approach the candidates also include the trunk
//     places that put the forearm along the approach line. A reach spot that no route reaches
//     may stand in a slot (between a rail and a machine): its mouth is sought by stepping
//     straight out of it at the spot's heading, sideways or back, the real body free, to the
//     first cell the rotation envelope clears; the route goes there, the body turns, and the last
//     leg is that side step (the spot's heading is kept on it). A spot whose way walks the trunk
//     in (a point as deep in a hole as the forearm and hand are long) is routed to the walk's
//     start, behind it along the approach; the trunk turns there and holds until the arm and body
//     hold the pose's, then walks straight onto the spot (walkInHold). Where no spot is found
//     with a route, the approach-line places are tried again with the arm slid clear of a graze
//     (task::ArmSlide, as the other agents take the pose at a posted spot; too costly for the first
//     screen). The narrow-place search (3.) takes reach spots too, after the direct routes (not
//     those that walk in).
//  2. Route. A* over a floor grid (8-connected, `cell` metres) from the trunk to the spot. A cell
//     is free when an envelope of the body is collision-free there: the solid of revolution
//     swept by the manikin turning about its trunk axis (its radius at every height, 5 cm
//     layers, from the support tolerance above the soles to the top of the head), widened by
//     half a cell diagonal so that no obstacle can hide between two neighbouring cells, and
//     tested as the prisms it is made of (collision::PrismStack: the same answers as its mesh,
//     at a sixth of FCL's cost). Being
//     built from the members' real heights, it passes under what is above the head and meets a
//     kerb at foot level the way the feet do. Near the start and the spot (half a metre), where
//     the manikin stands close to things, a cell is free when the real body is (at the current
//     heading near the start, facing the target near the spot). The path is shortened by
//     straight cuts through free cells, and its corners become the intermediate targets. At the
//     spot the real body must also be free through the turn from the last leg's heading to
//     facing the target (repulsion would undo a turn that meets something, tick after tick).
//  3. Narrow places (navigator_narrow.hpp). Where the envelope's grid reaches no seeing spot (the
//     manikin starts, or the views lie, where there is no room to turn round), the body walks at
//     its heading of travel, as attraction walks a route: A* over (cell, one of 16 headings: the 8
//     neighbours and the 8 knight's moves), a step forward needing the real body free at that
//     heading in the next cell (and half way for a knight's move), a turn to the next heading
//     needing it free there and half way, a turn costing the walk it would buy at Δ_pos per Δ_or.
//     It heads for all the seeing spots at once and takes the first it reaches where the body can
//     also turn to face the target; the path is shortened by straight cuts checked at the leg's
//     heading (and the turn onto each leg), and the spot's cell stays the last intermediate
//     target, so that the final turn is made there, in place, as checked. When that round is
//     exhausted, a second one also steps sideways (the trunk kept at its heading) and may stand
//     turned from the target by up to the head's axial rotation (the head makes up); its route
//     posts the trunk heading of every leg and of the spot, which attraction and the navigator's
//     walk keep, turning in place before a leg (measured on a cluttered room where neither side
//     steps nor turned spots alone found a route, and both together did). This search can take
//     20,000 body checks (0.4 ms each under ASan), so it runs in parts, 100 checks per activation
//     (Plan::pending), and no activation outlasts a realtime tick; the parts are counted in
//     checks, not time, so runs stay deterministic.
//
// Why a grid and A* rather than OMPL: walking the manikin is a 2-D problem once the body is
// replaced by its rotation envelope, and a grid search there is resolution-complete (it says "no
// route" when there is none, where a sampler only times out), needs no random numbers (lockstep
// runs and the in-process replica stay byte-identical) and checks each cell once, lazily.
//
// Walking: while its route and spot are on the blackboard, the navigator also posts the step
// and the trunk's turn toward the current intermediate target (then onto the spot, facing the
// target), as attraction does but at half its gain, so that the two together settle on the spot
// instead of overshooting it; it acts every tick (rate 1) where attraction acts every third, so a
// planned route is walked about four times as fast as attraction alone would walk it (both
// saturate at Δ there). The route was checked with the body's envelope; near the spot, repulsion
// answers for the contacts as always.
//
// What a plan learns at a viewing-spot candidate (cone free at the widest and the narrowest
// cone, body free) depends on the candidate, the target and the trunk's z only, so it is kept for
// the next plans (a replan after a stall was a cone and a body query per candidate again: 94 ms
// on the 100k-triangle aircraft scene, every 200 ticks).
//
// Replanning (the agent keeps its bookkeeping in its Memory, 256 bytes):
//  - at its first tick, and when the target or Δ change (a search under way is dropped);
//  - while a narrow-place search is under way: its next part, from the pose it began at;
//  - when the manikin has made no progress (moved less than 10 cm, turned less than 0.2 rad, the
//    hand come less than 2 cm nearer its reach point, its misalignment with an asked approach
//    weighed 0.25 m/rad) for `stall_ticks` ticks (at a reach spot at least π/Δ_or: the arm swings
//    at Δ_or a tick while the trunk stands) while
//    the solve predicate (apart from stillness) fails: the spot it was heading for is then banned;
//  - when the manikin is more than `off_route` metres from the remaining route (the operator
//    moved it, or the local agents pushed it away);
//  - after intermediate targets that someone else gave (the operator) have all been passed; while
//    they are active it waits;
//  - when its proposal does not show on the blackboard 20 ticks after it posted it (refused or
//    late): it posts the same plan again (memoised, so at once).
// Paused, it posts nothing: the other agents and the operator behave exactly as without it.
#include <Eigen/Core>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "mkp/agent/agent.hpp"
#include "mkp/collision/collision_geometry.hpp"
#include "mkp/collision/prism_stack.hpp"
#include "mkp/task/reach_spots.hpp"
#include "mkp/task/task_model.hpp"

namespace mkp::agents {

class NavigatorCore final : public agent::Agent {
 public:
  struct Options {
    double cell = 0.10;                   // m, grid and ring spacing
    std::uint64_t stall_ticks = 200;      // ticks without progress before a replan
    double off_route = 0.75;              // m
    std::size_t max_expansions = 200000;  // A* budget per search (each narrow-place round too)
  };
  /// Shares a model already built; throws std::invalid_argument on a null model or bad options.
  NavigatorCore(std::shared_ptr<const task::TaskModel> model, const Options& options);
  explicit NavigatorCore(std::shared_ptr<const task::TaskModel> model)
      : NavigatorCore(std::move(model), Options{}) {}
  ~NavigatorCore() override;
  /// Options: --cell M, --stall-ticks N, --off-route M.
  static std::unique_ptr<const agent::Agent> make(const agent::Context& context);
  static void checkOptions(const std::vector<std::string>& args);
  [[nodiscard]] agent::Output compute(const bb::DynamicState& s,
                                      const agent::Memory& memory) const override;

  struct Plan {
    bool found = false;
    Eigen::Vector2d spot = Eigen::Vector2d::Zero();
    std::vector<Eigen::Vector2d> route;  // intermediate targets, the spot excluded
    /// The trunk heading walking to each intermediate target, and standing on the spot, where
    /// the route needs them (side steps, a spot turned from the target); empty / none: the trunk
    /// faces the next point, and the target from the spot.
    std::vector<double> route_headings;
    std::optional<double> spot_heading;
    /// With a reach whose way walks the trunk in (task::WayIn::walk_in, m; 0: none): the route
    /// ends at the walk's start (task::walkInStart), where the trunk turns to spot_heading and
    /// the arm takes the pose's; the trunk walks on to the spot once the arm holds it.
    double walk_in = 0.0;
    /// No viewing spot lies within the task's viewing distance (the neck cannot aim from there):
    /// the spots were sought beyond it (header, step 1).
    bool beyond_viewing_distance = false;
    /// The spots were found with the head held at a joint limit, the gaze within half the
    /// narrowest cone of the target (no spot the head can aim at within its limits sees it).
    bool at_limit = false;
    std::size_t spots_tested = 0;   // candidates checked geometrically
    std::size_t views_queried = 0;  // of their cone and body tests, those not memoised
    std::size_t cells_checked = 0;  // grid cells whose collision was evaluated
    std::string why;                // when not found
    /// The narrow-place search is under way: call again with the same inputs (a budget of body
    /// checks per call), the manikin standing as it may meanwhile.
    bool pending = false;
  };
  /// A plan from the trunk pose of `s` (pure; memoised on its inputs).
  [[nodiscard]] Plan plan(const bb::DynamicState& s,
                          const std::vector<Eigen::Vector2d>& banned = {}) const;
  /// The body's rotation envelope used for the grid (for tests and the viewer).
  [[nodiscard]] const mesh::TriMesh& envelope() const { return envelope_mesh_; }

 private:
  struct Memo;
  struct Narrow;
  struct PlanRun;                           // one call of plan() (navigator_plan.cpp)
  [[nodiscard]] Plan resumeNarrow() const;  // memo_mutex_ held
  /// On the last leg of a route to a reach spot whose way walks the trunk in.
  struct WalkInHold {
    bool applies = false;  // the pose at the posted spot walks in, the trunk on its line
    /// Where the trunk holds (the walk's start) until the arm and body hold the pose's; none:
    /// they hold it (or the hand is nearly on the point), on to the spot.
    std::optional<Eigen::Vector2d> at;
  };
  [[nodiscard]] WalkInHold walkInHold(const bb::DynamicState& s) const;
  std::shared_ptr<const task::TaskModel> model_;
  Options options_;
  mesh::TriMesh envelope_mesh_;
  std::unique_ptr<collision::PrismStack> envelope_;  // the same solid, as the grid tests it
  mutable std::mutex memo_mutex_;
  mutable std::unique_ptr<Memo> memo_;
  mutable task::ReachPoseMemo walk_pose_;  // walkInHold's pose at the posted spot
};

}  // namespace mkp::agents
