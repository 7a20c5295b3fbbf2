// The replay/record format: round trip, garbage lines, out-of-range values, a truncated last line.
#include <gtest/gtest.h>

#include <sstream>

#include "mkp/operator/event_log.hpp"
#include "operator_test_util.hpp"

namespace op = mkp::op;

namespace {
bool anyContains(const std::vector<std::string>& v, const std::string& s) {
  for (const auto& x : v) {
    if (x.find(s) != std::string::npos) return true;
  }
  return false;
}
}  // namespace

TEST(operator_event_log, RoundTrip) {
  mkp::optest::TempDir dir;
  const auto path = (dir.path() / "rec.jsonl").string();
  {
    op::EventRecorder rec(path);
    op::DeviceEvent m;
    m.t = 0.25;
    m.axes = {0.5, -1, 0, 0, 0, 0.125};
    rec.write(m);
    op::DeviceEvent b;
    b.t = 1.5;
    b.type = op::DeviceEvent::Type::kButton;
    b.button = 1;
    b.pressed = true;
    rec.write(b);
  }
  const auto log = op::loadEventLog(path);
  EXPECT_TRUE(log.warnings.empty());
  ASSERT_EQ(log.events.size(), 2u);
  EXPECT_EQ(log.events[0].type, op::DeviceEvent::Type::kMotion);
  EXPECT_DOUBLE_EQ(log.events[0].t, 0.25);
  EXPECT_DOUBLE_EQ(log.events[0].axes[1], -1.0);
  EXPECT_DOUBLE_EQ(log.events[0].axes[5], 0.125);
  EXPECT_EQ(log.events[1].type, op::DeviceEvent::Type::kButton);
  EXPECT_EQ(log.events[1].button, 1);
  EXPECT_TRUE(log.events[1].pressed);
}

TEST(operator_event_log, GarbageLinesAreSkippedWithFileAndLine) {
  std::istringstream in(
      "{\"t\": 0, \"type\": \"motion\", \"axes\": [0, 1, 0, 0, 0, 0]}\n"
      "hello world\n"
      "\n"
      "{\"t\": 0.1, \"type\": \"motion\", \"axes\": [0, 1, 0]}\n"
      "{\"t\": -1, \"type\": \"motion\", \"axes\": [0, 1, 0, 0, 0, 0]}\n"
      "{\"t\": 0.2, \"type\": \"jump\"}\n"
      "{\"t\": 0.3, \"type\": \"button\", \"button\": 999, \"pressed\": true}\n"
      "{\"t\": 0.3, \"type\": \"motion\", \"axes\": [0, \"x\", 0, 0, 0, 0]}\n"
      "{\"t\": 0.4, \"type\": \"motion\", \"axes\": [0, 1, 0, 0, 0, 0], \"extra\": 1}\n"
      "[1, 2]\n"
      "{\"t\": 0.5, \"type\": \"button\", \"button\": 0, \"pressed\": false}\n"
      // A number beyond a double made nlohmann throw out_of_range, which ended the process
      // (found by fuzz/fuzz_operator_replay.cpp).
      "{\"t\": 1e999, \"type\": \"motion\", \"axes\": [0, 1, 0, 0, 0, 0]}\n");
  const auto log = op::parseEventLog(in, "g.jsonl");
  ASSERT_EQ(log.events.size(), 2u);
  EXPECT_EQ(log.events[1].type, op::DeviceEvent::Type::kButton);
  EXPECT_EQ(log.warnings.size(), 9u);
  EXPECT_TRUE(anyContains(log.warnings, "g.jsonl:2: not a JSON object"));
  EXPECT_TRUE(anyContains(log.warnings, "g.jsonl:4: \"axes\" must be an array of 6"));
  EXPECT_TRUE(anyContains(log.warnings, "g.jsonl:5: \"t\" must be a finite number >= 0"));
  EXPECT_TRUE(anyContains(log.warnings, "g.jsonl:6: unknown"));
  EXPECT_TRUE(anyContains(log.warnings, "g.jsonl:7: button 999 is out of range"));
  EXPECT_TRUE(anyContains(log.warnings, "g.jsonl:8: axes[1] is not a number"));
  EXPECT_TRUE(anyContains(log.warnings, "g.jsonl:9: unknown key \"extra\""));
  EXPECT_TRUE(anyContains(log.warnings, "g.jsonl:10: not a JSON object"));
  EXPECT_TRUE(anyContains(log.warnings, "g.jsonl:12: a number is out of range"));
}

TEST(operator_event_log, OutOfRangeAxesAreClamped) {
  std::istringstream in(
      "{\"t\": 0, \"type\": \"motion\", \"axes\": [450, -3, 0.5, 0, 0, 1e300]}\n");
  const auto log = op::parseEventLog(in, "r.jsonl");
  ASSERT_EQ(log.events.size(), 1u);
  EXPECT_EQ(log.events[0].axes[0], 1.0);
  EXPECT_EQ(log.events[0].axes[1], -1.0);
  EXPECT_EQ(log.events[0].axes[2], 0.5);
  EXPECT_EQ(log.events[0].axes[5], 1.0);
  ASSERT_EQ(log.warnings.size(), 1u);
  EXPECT_NE(log.warnings[0].find("r.jsonl:1: axis values beyond [-1, 1] clamped"),
            std::string::npos);
}

TEST(operator_event_log, TruncatedLastLine) {
  std::istringstream in(
      "{\"t\": 0, \"type\": \"motion\", \"axes\": [0, 1, 0, 0, 0, 0]}\n"
      "{\"t\": 0.5, \"type\": \"motion\", \"axes\": [1, 0,");
  const auto log = op::parseEventLog(in, "cut.jsonl");
  ASSERT_EQ(log.events.size(), 1u);
  ASSERT_EQ(log.warnings.size(), 1u);
  EXPECT_NE(log.warnings[0].find("cut.jsonl:2: truncated last line"), std::string::npos);
  // A complete last line without its newline is fine.
  std::istringstream ok("{\"t\": 0, \"type\": \"button\", \"button\": 0, \"pressed\": true}");
  const auto log2 = op::parseEventLog(ok, "ok.jsonl");
  EXPECT_EQ(log2.events.size(), 1u);
  EXPECT_TRUE(log2.warnings.empty());
}

TEST(operator_event_log, TimeGoingBackIsHeld) {
  std::istringstream in(
      "{\"t\": 1.0, \"type\": \"motion\", \"axes\": [0, 1, 0, 0, 0, 0]}\n"
      "{\"t\": 0.5, \"type\": \"motion\", \"axes\": [0, 0, 0, 0, 0, 0]}\n");
  const auto log = op::parseEventLog(in, "b.jsonl");
  ASSERT_EQ(log.events.size(), 2u);
  EXPECT_EQ(log.events[1].t, 1.0);
  EXPECT_EQ(log.warnings.size(), 1u);
}

TEST(operator_event_log, ReplayCursorDeliversByClock) {
  std::vector<op::DeviceEvent> ev(3);
  ev[0].t = 0;
  ev[1].t = 0.5;
  ev[2].t = 0.5;
  op::ReplayCursor c(ev);
  int n = 0;
  c.deliverUntil(0.49, [&](const op::DeviceEvent&) { ++n; });
  EXPECT_EQ(n, 1);
  c.deliverUntil(0.5, [&](const op::DeviceEvent&) { ++n; });
  EXPECT_EQ(n, 3);
  EXPECT_TRUE(c.done());
}

TEST(operator_event_log, MissingFileThrowsNamingIt) {
  try {
    op::loadEventLog("/nonexistent/x.jsonl");
    FAIL() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/x.jsonl"), std::string::npos);
  }
}
