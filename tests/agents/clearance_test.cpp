// task::Clearance, the lower bound of the manikin's distance to what it could walk into that the
// master's automatic Δ rests on.
#include "mkp/task/clearance.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "mkp/collision/collision_line.hpp"
#include "mkp/collision/prism_stack.hpp"
#include "mkp/master/master.hpp"
#include "mkp/task/envelope.hpp"

namespace mkp::task {
namespace {

scene::Scene emptyRoom() {
  scene::Scene sc;
  sc.name = "clearance";
  sc.target_W = {3, 0, 1.2};
  sc.manikin.stature = 1.75;
  return sc;
}

void addBox(scene::Scene& sc, const std::string& name, const Eigen::Vector3d& size,
            const Eigen::Vector3d& centre) {
  scene::Obstacle o;
  o.name = name;
  o.kind = "box";
  o.mesh_W =
      mesh::transformed(mesh::makeBox(size), Eigen::Isometry3d(Eigen::Translation3d(centre)));
  sc.obstacles.push_back(std::move(o));
}

double clearanceIn(const scene::Scene& sc) {
  Clearance c(std::make_shared<const TaskModel>(TaskModel::fromScene(sc)));
  return c.at(master::initialState(sc));
}

/// The envelope's largest radius (m), with the head anywhere in its limits.
double envelopeRadius() {
  const manikin::Manikin man(1.75);
  double r = 0;
  for (const auto& v : rotationEnvelope(man).vertices) r = std::max(r, std::hypot(v.x(), v.y()));
  return r;
}

TEST(task_Clearance, FloorsUnderTheFeetAreSupportsNotObstacles) {
  auto sc = emptyRoom();
  addBox(sc, "floor_panel", {4, 4, 0.02}, {0, 0, -0.01});   // its top exactly under the soles
  addBox(sc, "platform_far", {1, 1, 0.3}, {-20, 0, 0.15});  // not under the feet: 19 m away
  const double c = clearanceIn(sc);
  EXPECT_GT(c, 1.0) << "the floor panel under the soles held the clearance down";
}

TEST(task_Clearance, IsALowerBoundOfTheDistanceToAWall) {
  const double r = envelopeRadius();
  for (const double gap : {0.005, 0.03, 0.1, 0.3, 0.7}) {
    auto sc = emptyRoom();
    addBox(sc, "wall", {0.1, 4, 2.5}, {r + gap + 0.05, 0, 1.25});  // its face gap beyond r
    const double c = clearanceIn(sc);
    EXPECT_LE(c, gap + 0.02) << "gap " << gap;  // a bound (2 cm: the envelope's round-off)
    if (gap >= 0.1) {
      EXPECT_GE(c, gap / 4) << "gap " << gap;  // and not a useless one
    }
  }
}

TEST(task_Clearance, AKerbBesideTheFeetAndACeilingAboveTheHeadCount) {
  auto kerb = emptyRoom();
  addBox(kerb, "kerb", {0.3, 2, 0.05}, {0.45, 0, 0.025});  // 5 cm high, beside the feet
  EXPECT_LT(clearanceIn(kerb), 0.3);
  auto ceiling = emptyRoom();
  addBox(ceiling, "slab", {4, 4, 0.1}, {0, 0, 1.75 + 0.1 + 0.05});  // 10 cm above the head
  EXPECT_LE(clearanceIn(ceiling), 0.1);
}

TEST(task_Clearance, ZeroInsideAnObstacleOrAroundOne) {
  auto inside = emptyRoom();
  addBox(inside, "hangar", {3, 3, 3}, {0, 0, 1.0});  // encloses the manikin, surfaces far
  EXPECT_EQ(clearanceIn(inside), 0.0);
  auto around = emptyRoom();
  addBox(around, "cable_tie", {0.02, 0.02, 0.02}, {0.0, 0.0, 1.0});  // inside the envelope
  EXPECT_EQ(clearanceIn(around), 0.0);
}

// The navigator's grid and the clearance test the envelope as prisms (collision::PrismStack), not
// as its mesh: the same solid, so the same answers, at every margin they use, among walls, a kerb,
// a ceiling slab, a floor panel under the feet and a box small enough to stand inside it.
TEST(task_Clearance, TheEnvelopeAsPrismsAnswersAsItsMesh) {
  auto sc = emptyRoom();
  addBox(sc, "wall", {0.1, 4, 2.5}, {1.5, 0, 1.25});
  addBox(sc, "kerb", {2.0, 0.15, 0.12}, {0.0, -1.0, 0.06});
  addBox(sc, "ceiling", {1.5, 1.5, 0.1}, {-1.0, 0.8, 1.2});
  addBox(sc, "panel", {3.0, 3.0, 0.02}, {0.0, 0.0, -0.01});
  addBox(sc, "small", {0.04, 0.04, 0.04}, {0.4, 0.9, 1.0});
  const auto model = std::make_shared<const TaskModel>(TaskModel::fromScene(sc));
  const auto profile = envelopeProfile(model->manikin());
  const double z = master::initialState(sc).z;
  int yes = 0, no = 0;
  for (const double margin : {0.0, 0.07, 0.32}) {
    const collision::CollisionBody mesh(envelopeMesh(profile, margin, margin));
    const collision::PrismStack prisms = envelopePrisms(profile, margin, margin);
    for (double x = -2.0; x <= 2.2; x += 0.09) {
      for (double y = -1.8; y <= 1.8; y += 0.09) {
        const Eigen::Vector3d at(x, y, z);
        const bool expected = collision::collides(
            model->environment(), mesh, Eigen::Isometry3d(Eigen::Translation3d(at)), true);
        EXPECT_EQ(collision::collides(model->environment(), prisms, at, true), expected)
            << "margin " << margin << " at " << x << ", " << y;
        (expected ? yes : no) += 1;
      }
    }
  }
  EXPECT_GT(yes, 500);
  EXPECT_GT(no, 500);
}

// The search starts from the last answer's level (and a position asked twice is answered from
// memory): along a walk toward a wall, through it and back, with jumps, every answer must be the
// one a fresh Clearance gives at that point.
TEST(task_Clearance, ASearchFromTheLastAnswerGivesTheFreshAnswer) {
  const double r = envelopeRadius();
  auto sc = emptyRoom();
  addBox(sc, "wall", {0.1, 4, 2.5}, {r + 1.5, 0, 1.25});
  addBox(sc, "crate", {0.4, 0.4, 0.6}, {-r - 0.4, 1.0, 0.3});
  const auto model = std::make_shared<const TaskModel>(TaskModel::fromScene(sc));
  Clearance walking(model);
  auto s = master::initialState(sc);
  std::vector<double> xs;
  for (double x = -0.6; x <= 1.9; x += 0.07) xs.push_back(x);
  for (double x = 1.9; x >= -0.6; x -= 0.11) xs.push_back(x);
  for (const double x : {1.5, -0.5, 0.9, 0.9, 1.55, 0.0}) xs.push_back(x);  // jumps, a repeat
  auto standAt = [&](double x) {
    s.x = x;
    s.y = 0.3 * std::sin(3 * x);
  };
  std::vector<double> fresh_answers;  // a fresh Clearance's at every point of the walk
  int zero = 0, wide = 0;
  for (const double x : xs) {
    standAt(x);
    Clearance fresh(model);
    const double expected = fresh.at(s);
    fresh_answers.push_back(expected);
    EXPECT_EQ(walking.at(s), expected) << "x " << x;
    zero += expected == 0.0;
    wide += expected >= 0.32;
  }
  EXPECT_GT(zero, 0);  // the walk must reach contact...
  EXPECT_GT(wide, 0);  // ... and open floor, so that the level moves over its whole range

  // Asked for no more than `enough`: the exact answer below it, a free level of at least it
  // above (and never more than the exact one), whatever was asked before at the same spot.
  Clearance capped(model);
  int stopped = 0;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const double x = xs[i], exact = fresh_answers[i];
    standAt(x);
    for (const double enough : {0.05, std::numeric_limits<double>::min(), 0.3, 2.0, 0.05}) {
      const double got = capped.at(s, enough);
      if (exact < enough) {
        EXPECT_EQ(got, exact) << "x " << x << " enough " << enough;
      } else {
        EXPECT_GE(got, enough) << "x " << x;
        EXPECT_LE(got, exact) << "x " << x;
        stopped += got < exact;
      }
    }
  }
  EXPECT_GT(stopped, 0);  // some searches did stop short

  // Walking in steps of a few millimetres, as the trunk does, most answers come from the slack of
  // the last search's widest free level: each must still keep the contract above.
  Clearance strolling(model);
  for (double x = -0.6; x <= 1.9; x += 0.004) {
    standAt(x);
    Clearance fresh(model);
    const double exact = fresh.at(s);
    for (const double enough : {std::numeric_limits<double>::min(), 0.05, 0.3}) {
      const double got = strolling.at(s, enough);
      if (exact < enough) {
        EXPECT_EQ(got, exact) << "x " << x << " enough " << enough;
      } else {
        EXPECT_GE(got, enough) << "x " << x << " enough " << enough;
        EXPECT_LE(got, exact) << "x " << x << " enough " << enough;
      }
    }
  }
}

}  // namespace
}  // namespace mkp::task
