// The study's results from journal entries alone (no session runs): the summary in words and the
// report page say what each target asks, seen, reached or both (issue 25), and a reach alone's
// cell says why the hand is not at its point, from the run report's reach object.
#include "mkp/study/results.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "process.hpp"

namespace mkp::study {
namespace {

using json = nlohmann::json;

Target target(const std::string& name, bool see, bool reach) {
  Target t;
  t.name = name;
  t.see_target = see;
  t.has_reach = reach;
  if (reach)
    t.overrides["reach"] = {{"xyz", {0.0, 1.0, 2.1}}, {"hand", "right"}, {"tolerance", 0.02}};
  return t;
}

/// A three-target study: "look" (see only), "grab" (a reach alone), "both" (see and reach).
Study threeTargets() {
  Study s;
  s.name = "asked";
  s.scene = "/nowhere/scene.json";
  s.source = "/nowhere/study.json";
  s.targets = {target("look", true, false), target("grab", false, true),
               target("both", true, true)};
  s.manikins = {{"F5", 1.525, json::object()}, {"M95", 1.87, json::object()}};
  return s;
}

/// A run report as the server writes its fields (only those the results read).
json report(bool solved, const json& reach = nullptr) {
  json r = {{"solved", solved},
            {"reason", solved ? "solved" : "max ticks (1500) reached"},
            {"ticks", 400},
            {"final",
             {{"x", 0.1},
              {"y", 0.2},
              {"theta_deg", 3.0},
              {"alpha_deg", 10.0},
              {"beta_deg", 0.0},
              {"theta_b_deg", 0.0},
              {"eye_target_m", 0.6},
              {"posture", "stand"}}},
            {"comfort",
             {{"rula_neck", 2},
              {"iso11226", "acceptable"},
              {"rula_grand", 3},
              {"rula_worst_part", "upper_arm"},
              {"reba", 4},
              {"reba_worst_part", "trunk"}}}};
  if (!solved) r["failed"] = reach.is_object() && !reach["reached"].get<bool>() ? "hand" : "still";
  if (!reach.is_null()) r["reach"] = reach;
  return r;
}

json reached(double distance) {
  return {{"reached", true}, {"hand", "right"}, {"distance", distance}, {"tolerance", 0.02}};
}
json notReached(double distance, const json& why_not) {
  return {{"reached", false},
          {"hand", "right"},
          {"distance", distance},
          {"tolerance", 0.02},
          {"why_not", why_not}};
}

std::map<std::size_t, json> entries(const Study& s) {
  const std::vector<json> reports = {
      report(true),  // look F5
      report(true),  // look M95
      report(false, notReached(0.2712, {{"beyond_reach_m", 0.2712},
                                        {"text", "beyond the arm's reach by 0.27 m"}})),  // grab F5
      report(true, reached(0.004)),  // grab M95
      report(false, notReached(0.15, {{"blocking_parts", {"shelf"}},
                                      {"text", "the arm meets shelf on its way"}})),  // both F5
      report(false, reached(0.01)),  // both M95: the hand there, the target not seen
  };
  std::map<std::size_t, json> out;
  for (std::size_t i = 0; i < reports.size(); ++i) {
    const Target& t = s.targets[i / 2];
    const Manikin& m = s.manikins[i % 2];
    out[i] = journalEntry(i, t.name, m.name, m.stature, true, "", 1.0, reports[i]);
  }
  return out;
}

std::size_t count(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (auto at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

TEST(study_Results, TheSummarySaysWhatEachTargetAsks) {
  testing::TempDir dir;
  const Study s = threeTargets();
  const Summary sum = writeResults(s, dir.path(), entries(s), "2026-12-21");
  const std::vector<std::string> want = {
      "6 of 6 jobs done, 3 solved, 0 could not run.",
      "Every manikin can see: look.",
      "Only some can reach: grab (reached by M95; not by F5).",
      "No manikin of the family can see and reach: both.",
      "The hand reaches the point: both: M95, not F5.",
      "Worst comfort per target (among the solved): look: RULA neck 2, ISO 11226 acceptable (F5); "
      "grab: RULA neck 2, ISO 11226 acceptable (M95).",
  };
  EXPECT_EQ(sum.lines, want);
  for (const auto& line : sum.lines) EXPECT_EQ(line.find("see: grab"), std::string::npos) << line;
}

TEST(study_Results, AReachAloneIsReachedOrNotWithWhyNot) {
  testing::TempDir dir;
  const Study s = threeTargets();
  writeResults(s, dir.path(), entries(s), "2026-12-21");
  const std::string page = testing::readFile(dir.path() / "report.html");
  // grab: reached or not, the reason from the report's reach.why_not, the hand's distance.
  EXPECT_NE(page.find("data-manikin=\"F5\" data-reach=\"not_reached\"><b class=\"unreachable\">"
                      "not reached (beyond reach by 0.27 m)</b>"),
            std::string::npos)
      << page;
  EXPECT_NE(page.find("data-manikin=\"M95\" data-reach=\"reached\"><b class=\"reachable\">"
                      "reached</b>"),
            std::string::npos)
      << page;
  EXPECT_NE(page.find("(right hand 0.271 m from the point)"), std::string::npos) << page;
  // The family's change for the manikin that does not reach: reached, not seen, with M95.
  EXPECT_NE(page.find("reached with: manikin M95 of the family"), std::string::npos) << page;
  // both: the reach span says why the hand is not there; a solved cell would say both verbs.
  EXPECT_NE(page.find("not reachable</span> <span class=\"small\">(right hand 0.150 m from the "
                      "point; the arm meets shelf)"),
            std::string::npos)
      << page;
  // look: unchanged, "solved"; and only "both" carries the reachable/not reachable words.
  EXPECT_EQ(count(page, "<b>solved</b>"), 2U);
  EXPECT_EQ(count(page, "<span class=\"unreachable\">not reachable</span>"), 1U);
  EXPECT_EQ(count(page, "<span class=\"reachable\">reachable</span>"), 1U);
}

TEST(study_Results, ASeenAndReachedCellSaysBoth) {
  testing::TempDir dir;
  const Study s = threeTargets();
  auto e = entries(s);
  e[5] = journalEntry(5, "both", "M95", 1.87, true, "", 1.0, report(true, reached(0.01)));
  const Summary sum = writeResults(s, dir.path(), e, "2026-12-21");
  EXPECT_NE(std::find(sum.lines.begin(), sum.lines.end(),
                      "Only some can see and reach: both (seen and reached by M95; not by F5)."),
            sum.lines.end());
  const std::string page = testing::readFile(dir.path() / "report.html");
  EXPECT_NE(page.find("data-manikin=\"M95\" data-reach=\"reached\"><b>seen and reached</b>"),
            std::string::npos)
      << page;
}

TEST(study_Results, TheCsvKeepsItsColumnsForAReachAlone) {
  const Study s = threeTargets();
  std::istringstream csv(csvText(s, entries(s)));
  std::string header, grab;
  std::getline(csv, header);
  for (int i = 0; i < 3; ++i) std::getline(csv, grab);  // look F5, look M95, grab F5
  EXPECT_EQ(header, kCsvHeader);
  EXPECT_EQ(grab.rfind("grab,F5,1.525,false,max ticks (1500) reached; failed: hand,", 0), 0U)
      << grab;
  EXPECT_NE(grab.find(",false,right,0.2712,stand,3,upper_arm,4,trunk"), std::string::npos) << grab;
}

}  // namespace
}  // namespace mkp::study
