// blackboard_server --resume reads back what the trajectory wrote: the state after the last
// complete line, bit for bit, trunk headings of the route and of the spot included.
#include "resume.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string_view>

#include "mkp/master/master.hpp"

namespace mkp::server {
namespace {

namespace fs = std::filesystem;

TEST(server_Resume, TheTrajectoryGivesBackTheStateWithItsTrunkHeadings) {
  bb::DynamicState s{};
  s.tick = 42;
  s.x = 0.25;
  s.y = -1.5;
  s.theta = 0.1;
  s.eps = 0.02;
  s.target[0] = 1;
  s.target[1] = 2;
  s.target[2] = 1.5;
  s.delta_pos = 0.01;
  s.delta_or = 0.008;
  s.waypoint_count = 3;
  s.waypoint_active = 1;
  for (std::uint32_t i = 0; i < 3; ++i) {
    s.waypoints[i][0] = 0.5 * i;
    s.waypoints[i][1] = -0.25 * i - 0.125;  // not -0: JSON reads "-0" back as 0
  }
  s.waypoint_heading_mask = 0b101;
  s.waypoint_headings[0] = 1.0 / 3.0;
  s.waypoint_headings[2] = -2.5;
  s.spot_set = 1;
  s.spot[0] = 1.25;
  s.spot[1] = 0.75;
  s.spot_heading_set = 1;
  s.spot_heading = 0.6;
  s.status = static_cast<std::uint32_t>(bb::RunStatus::kRunning);

  const fs::path file = fs::temp_directory_path() /
                        ("mkp_resume_" + std::to_string(std::random_device{}()) + ".jsonl");
  std::ofstream(file) << master::trajectoryLine(s, std::span<const std::string_view>{}, true);
  bb::DynamicState initial{};
  initial.status = s.status;
  const ResumePoint rp = readResumePoint(file, initial);
  fs::remove(file);
  EXPECT_EQ(rp.lines, 1u);
  EXPECT_EQ(rp.state.waypoint_heading_mask, s.waypoint_heading_mask);
  EXPECT_EQ(rp.state.waypoint_headings[0], s.waypoint_headings[0]);
  EXPECT_EQ(rp.state.waypoint_headings[2], s.waypoint_headings[2]);
  EXPECT_EQ(rp.state.spot_heading_set, 1u);
  EXPECT_EQ(rp.state.spot_heading, s.spot_heading);
  const auto* a = reinterpret_cast<const unsigned char*>(&rp.state);
  const auto* b = reinterpret_cast<const unsigned char*>(&s);
  std::size_t first = sizeof s;
  for (std::size_t i = 0; i < sizeof s && first == sizeof s; ++i) first = a[i] != b[i] ? i : first;
  EXPECT_EQ(first, sizeof s) << "the resumed state differs from byte " << first;
}

}  // namespace
}  // namespace mkp::server
