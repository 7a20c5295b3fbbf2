// mkp_study end to end: every job is a real lockstep session (blackboard_server and the agent
// processes). Results do not depend on --jobs, on the order of the jobs, or on MPI; --resume
// after a SIGKILL runs each missing job exactly once; a killed MPI rank loses only its job; bad
// study files get one line and exit 2; the report page in headless Chromium has one row per
// target and every cell. Nothing may be left in /dev/shm.
#include <dirent.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "gltf_reader.hpp"
#include "mkp/scene/scene.hpp"
#include "mkp/scene/scene_file.hpp"
#include "mkp/study/study_file.hpp"
#include "process.hpp"

namespace mkp::testing {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using namespace std::chrono_literals;

std::string studyBin() { return (binDir() / "mkp_study").string(); }
std::string scene(const char* name) {
  return (sourceDir() / "scenes" / (std::string(name) + ".json")).string();
}

/// 2 targets x 2 manikins on the open room: one target seen from the start, one behind a wall
/// (never solved: the job runs to max_ticks).
json smallStudy() {
  return {
      {"name", "test study"},
      {"scene", scene("open_room")},
      {"targets",
       {{{"name", "ahead"}, {"xyz", {0.0, 2.0, 1.5}}},
        {{"name", "behind_wall"}, {"xyz", {6.0, 0.0, 1.5}}, {"standing_distance", 0.6}}}},
      {"manikins", {{{"name", "F5"}, {"stature", 1.525}}, {{"name", "M95"}, {"stature", 1.87}}}},
      {"max_ticks", 1500}};
}

fs::path writeStudy(const TempDir& dir, const std::string& name, const json& study) {
  const fs::path p = dir.path() / name;
  std::ofstream(p) << study.dump(1);
  return p;
}

/// A session prefix unique to this test process, so leftovers can be looked for.
std::string prefix() { return "ts" + std::to_string(getpid() % 100000) + "x"; }

std::vector<std::string> shmWithPrefix(const std::string& p) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator("/dev/shm")) {
    const std::string n = e.path().filename().string();
    if (n.rfind("mkp." + p, 0) == 0) out.push_back(n);
  }
  return out;
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

/// results.csv with the wall_s column (the 7th) removed: what must not depend on how it ran.
std::string csvWithoutWall(const fs::path& csv) {
  std::string out;
  for (const auto& l : lines(readFile(csv))) {
    std::vector<std::string> f;
    std::string cur;
    bool quoted = false;
    for (char c : l) {
      if (c == '"') quoted = !quoted;
      if (c == ',' && !quoted) {
        f.push_back(cur);
        cur.clear();
      } else {
        cur += c;
      }
    }
    f.push_back(cur);
    for (std::size_t i = 0; i < f.size(); ++i) {
      if (i == 6) continue;
      out += f[i] + (i + 1 < f.size() ? "," : "\n");
    }
  }
  return out;
}

std::string join(const std::vector<std::string>& f) {
  std::string out;
  for (const auto& s : f) out += (out.empty() ? "" : "|") + s;
  return out;
}

/// The fields of a CSV line (quoted fields keep their commas, lose their quotes).
std::vector<std::string> csvFields(const std::string& l) {
  std::vector<std::string> f(1);
  bool quoted = false;
  for (char c : l) {
    if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      f.emplace_back();
    } else {
      f.back() += c;
    }
  }
  return f;
}

/// The job indices of the journal's entries (line 1 is the header).
std::vector<std::size_t> journalJobs(const fs::path& dir) {
  std::vector<std::size_t> out;
  const auto ls = lines(readFile(dir / "journal.jsonl"));
  for (std::size_t i = 1; i < ls.size(); ++i) out.push_back(json::parse(ls[i]).at("job"));
  return out;
}

/// Without pictures unless asked (pictures = true): tests/render checks them, and a browser per
/// study would only slow these down.
RunResult runStudy(const fs::path& study, const fs::path& out, std::vector<std::string> extra,
                   bool pictures = false) {
  std::vector<std::string> argv = {studyBin(),   study.string(),     "--out",
                                   out.string(), "--session-prefix", prefix()};
  argv.insert(argv.end(), extra.begin(), extra.end());
  if (!pictures) argv.emplace_back("--no-pictures");
  return run(argv, 240s);
}

void expectCompleteResults(const fs::path& out, std::size_t jobs) {
  const auto csv = lines(readFile(out / "results.csv"));
  ASSERT_EQ(csv.size(), jobs + 1) << readFile(out / "results.csv");
  EXPECT_EQ(csv[0],
            "target,manikin,stature_m,solved,reason,ticks,wall_s,x,y,theta_deg,alpha_deg,beta_deg,"
            "theta_b_deg,eye_target_m,rula_neck,iso11226,target_part,why_not_blocking_parts,"
            "why_not_changes,reach_reached,reach_hand,reach_distance_m,posture,rula_grand,"
            "rula_worst_part,reba,reba_worst_part");
  const json results = json::parse(readFile(out / "results.json"));
  ASSERT_EQ(results.at("jobs").size(), jobs);
  for (const auto& j : results["jobs"]) {
    EXPECT_TRUE(j.at("ran").get<bool>()) << j.dump();
    EXPECT_TRUE(j.at("report").is_object());
    const fs::path jd = out / j.at("dir").get<std::string>();
    for (const char* f :
         {"report.json", "trajectory.jsonl", "topview.svg", "scene.json", "posture.glb"}) {
      EXPECT_TRUE(fs::exists(jd / f)) << jd / f;
    }
  }
  // No attempt's private directory is left behind.
  for (const auto& e : fs::recursive_directory_iterator(out / "jobs")) {
    EXPECT_EQ(e.path().filename().string().find(".part-"), std::string::npos) << e.path();
  }
  // The journal holds each job exactly once.
  auto js = journalJobs(out);
  std::sort(js.begin(), js.end());
  std::vector<std::size_t> want(jobs);
  for (std::size_t i = 0; i < jobs; ++i) want[i] = i;
  EXPECT_EQ(js, want);
}

class Study : public ::testing::Test {
 protected:
  void SetUp() override { becomeSubreaper(); }
  void TearDown() override { EXPECT_TRUE(shmWithPrefix(prefix()).empty()) << "segments left"; }
  TempDir dir;
};

TEST_F(Study, ResultsDoNotDependOnJobsOrOrder) {
  const fs::path study = writeStudy(dir, "study.json", smallStudy());
  const auto r1 = runStudy(study, dir.path() / "one", {"--jobs", "1"});
  ASSERT_EQ(r1.code, 0) << r1.out << r1.err;
  expectCompleteResults(dir.path() / "one", 4);
  const auto r2 = runStudy(study, dir.path() / "two", {"--jobs", "2"});
  ASSERT_EQ(r2.code, 0) << r2.out << r2.err;
  expectCompleteResults(dir.path() / "two", 4);
  EXPECT_EQ(csvWithoutWall(dir.path() / "one/results.csv"),
            csvWithoutWall(dir.path() / "two/results.csv"));

  // The same jobs listed in the other order: the same rows, in the study's (new) order.
  json reversed = smallStudy();
  std::reverse(reversed["targets"].begin(), reversed["targets"].end());
  std::reverse(reversed["manikins"].begin(), reversed["manikins"].end());
  const auto r3 =
      runStudy(writeStudy(dir, "reversed.json", reversed), dir.path() / "rev", {"--jobs", "2"});
  ASSERT_EQ(r3.code, 0) << r3.out << r3.err;
  auto a = lines(csvWithoutWall(dir.path() / "one/results.csv"));
  auto b = lines(csvWithoutWall(dir.path() / "rev/results.csv"));
  EXPECT_EQ(b[1].substr(0, b[1].find(',', b[1].find(',') + 1)), "behind_wall,M95");
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  EXPECT_EQ(a, b);

  // What the run found: the target ahead is seen by both, the one behind the wall by none.
  const auto csv = lines(readFile(dir.path() / "one/results.csv"));
  EXPECT_EQ(csv[1].rfind("ahead,F5,1.525,true,solved,", 0), 0u) << csv[1];
  EXPECT_EQ(csv[3].rfind("behind_wall,F5,1.525,false,max ticks (1500) reached", 0), 0u) << csv[3];
  EXPECT_NE(r1.out.find("No manikin of the family can see: behind_wall."), std::string::npos)
      << r1.out;
  EXPECT_NE(r1.out.find("Every manikin can see: ahead."), std::string::npos) << r1.out;
  EXPECT_NE(r1.out.find("[4/4]"), std::string::npos) << "plain progress lines: " << r1.out;

  // Why not, for the target behind the wall: the server's analysis in every file of the study.
  const json one_results = json::parse(readFile(dir.path() / "one/results.json"));
  for (const auto& j : one_results.at("jobs")) {
    const json& w = j.at("why_not");
    if (j.at("solved").get<bool>()) {
      EXPECT_TRUE(w.is_null()) << j.dump();
      continue;
    }
    ASSERT_TRUE(w.is_object()) << j.dump();
    EXPECT_FALSE(w.at("blocking_parts").empty()) << w.dump();
    // At least one checked change, or it says that none of them gives a view.
    EXPECT_TRUE(!w.at("changes").empty() || w.contains("none")) << w.dump();
    for (const auto& c : w.at("changes")) EXPECT_TRUE(c.at("checked").get<bool>()) << c.dump();
  }
  const std::string blocking = one_results.at("jobs")[2].at("why_not").at("blocking_parts")[0];
  EXPECT_NE(csv[3].find("," + blocking), std::string::npos) << csv[3];
  EXPECT_NE(readFile(dir.path() / "one/report.html").find("class=\"small why_not\">hidden by "),
            std::string::npos);

  // Each job's glTF beside its report: the scene's parts, the job's manikin at its final pose,
  // the job's own target (glTF y up: our (x, y, z) is (x, z, -y)).
  const json results = json::parse(readFile(dir.path() / "one/results.json"));
  for (const auto& j : results.at("jobs")) {
    const fs::path jd = dir.path() / "one" / j.at("dir").get<std::string>();
    const auto nodes = readGltf(jd / "posture.glb");
    const GltfNode* parts = findGltfNode(nodes, "parts");
    ASSERT_NE(parts, nullptr);
    EXPECT_EQ(parts->children.size(), scene::loadScene(scene("open_room")).obstacles.size());
    const GltfNode* body = findGltfNode(nodes, "manikin");
    ASSERT_NE(body, nullptr);
    EXPECT_EQ(body->children.size(), 16u);
    const auto& f = j.at("report").at("final");
    EXPECT_NEAR(body->global(0, 3), f.at("x").get<double>(), 1e-5) << jd;
    EXPECT_NEAR(-body->global(2, 3), f.at("y").get<double>(), 1e-5) << jd;
    const GltfNode* target = findGltfNode(nodes, "target");
    ASSERT_NE(target, nullptr);
    const double want_x = j.at("target") == "ahead" ? 0.0 : 6.0;
    EXPECT_NEAR(target->global(0, 3), want_x, 1e-6) << jd;
  }
  // --no-gltf leaves it out.
  json one = smallStudy();
  one["targets"].erase(1);
  one["manikins"].erase(1);
  const auto r4 = runStudy(writeStudy(dir, "one.json", one), dir.path() / "nogltf", {"--no-gltf"});
  ASSERT_EQ(r4.code, 0) << r4.out << r4.err;
  EXPECT_TRUE(fs::exists(dir.path() / "nogltf/jobs/ahead/F5/report.json"));
  EXPECT_FALSE(fs::exists(dir.path() / "nogltf/jobs/ahead/F5/posture.glb"));
}

// Issue 25: a study that asks reaches. A point at 2.1 m is within the tall manikin's reach and
// beyond the short one's; the CSV gives the reach, the posture and the whole-body scores per job
// (the reach columns empty for a target without one), the summary and the page say who reaches.
TEST_F(Study, AReachStudyTellsWhichManikinsReach) {
  const json study = {
      {"name", "reach study"},
      {"scene", scene("open_room")},
      {"targets",
       {{{"name", "shelf"}, {"reach", {{"xyz", {0.0, 1.0, 1.1}}, {"hand", "right"}}}},
        {{"name", "high"}, {"reach", {{"xyz", {0.0, 1.0, 2.1}}, {"hand", "right"}}}},
        {{"name", "ahead"}, {"xyz", {0.0, 2.0, 1.5}}}}},
      {"manikins", {{{"name", "F5"}, {"stature", 1.525}}, {{"name", "M95"}, {"stature", 1.87}}}},
      {"max_ticks", 1500}};
  const fs::path out = dir.path() / "reach";
  const auto r = runStudy(writeStudy(dir, "reach.json", study), out, {"--jobs", "2"});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  expectCompleteResults(out, 6);
  const auto csv = lines(readFile(out / "results.csv"));
  const auto header = csvFields(csv[0]);
  const auto col = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    EXPECT_NE(it, header.end()) << name;
    return static_cast<std::size_t>(it - header.begin());
  };
  // rows: shelf F5, shelf M95, high F5, high M95, ahead F5, ahead M95
  std::vector<std::vector<std::string>> row;
  for (std::size_t i = 1; i < csv.size(); ++i) row.push_back(csvFields(csv[i]));
  for (const auto& f : row) ASSERT_EQ(f.size(), header.size()) << join(f);
  const std::size_t reached = col("reach_reached"), hand = col("reach_hand"),
                    dist = col("reach_distance_m");
  EXPECT_EQ(row[0][reached], "true") << csv[1];
  EXPECT_EQ(row[1][reached], "true") << csv[2];
  EXPECT_EQ(row[2][reached], "false") << csv[3];  // F5 cannot get its hand to 2.1 m
  EXPECT_EQ(row[3][reached], "true") << csv[4];
  EXPECT_GT(std::stod(row[2][dist]), 0.1) << csv[3];
  EXPECT_LT(std::stod(row[3][dist]), 0.02) << csv[4];
  for (int i = 0; i < 4; ++i) EXPECT_EQ(row[i][hand], "right");
  for (int i = 4; i < 6; ++i) {  // "ahead" asks no reach
    EXPECT_EQ(row[i][reached], "");
    EXPECT_EQ(row[i][hand], "");
    EXPECT_EQ(row[i][dist], "");
  }
  // The body's columns in every job, from its report.
  const json results = json::parse(readFile(out / "results.json"));
  for (std::size_t i = 0; i < row.size(); ++i) {
    const json& rep = results.at("jobs")[i].at("report");
    EXPECT_EQ(row[i][col("posture")], rep.at("final").at("posture")) << csv[i + 1];
    EXPECT_EQ(std::stoi(row[i][col("rula_grand")]), rep.at("comfort").at("rula_grand"));
    EXPECT_EQ(row[i][col("rula_worst_part")], rep.at("comfort").at("rula_worst_part"));
    EXPECT_EQ(std::stoi(row[i][col("reba")]), rep.at("comfort").at("reba"));
    EXPECT_EQ(row[i][col("reba_worst_part")], rep.at("comfort").at("reba_worst_part"));
    EXPECT_FALSE(row[i][col("posture")].empty());
  }
  EXPECT_EQ(results.at("jobs")[2].at("reach_reached"), false);
  EXPECT_TRUE(results.at("jobs")[4].at("reach_reached").is_null());
  // Reaches alone: the summary says reach, never see.
  EXPECT_NE(r.out.find("Every manikin can reach: shelf."), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Only some can reach: high (reached by M95; not by F5)."), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("Every manikin can see: ahead."), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("see: shelf"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("see: high"), std::string::npos) << r.out;
  // The page marks each manikin of the reach targets, and none of the target to see.
  const std::string page = readFile(out / "report.html");
  const auto count = [&](const std::string& needle) {
    std::size_t n = 0;
    for (auto at = page.find(needle); at != std::string::npos; at = page.find(needle, at + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count("data-reach=\"reached\""), 3U);
  EXPECT_EQ(count("data-reach=\"not_reached\""), 1U);
  // Each cell of a reach alone says reached or not reached, and why not (the report's reach).
  EXPECT_NE(page.find("data-manikin=\"F5\" data-reach=\"not_reached\"><b "
                      "class=\"unreachable\">not reached (beyond reach by "),
            std::string::npos)
      << page;
  EXPECT_EQ(count("<b class=\"reachable\">reached</b>"), 3U);
  EXPECT_EQ(count("<span class=\"unreachable\">not reachable</span>"), 0U);
}

TEST_F(Study, ResumeAfterSigkillRunsEachMissingJobOnce) {
  json s = smallStudy();
  s["targets"].push_back({{"name", "left_high"}, {"xyz", {-1.0, 2.0, 1.8}}});  // 6 jobs
  const fs::path study = writeStudy(dir, "study.json", s), out = dir.path() / "out";
  const Child c = spawn({studyBin(), study.string(), "--out", out.string(), "--jobs", "1",
                         "--session-prefix", prefix()},
                        dir.path(), "first");
  // Kill it once two jobs are journaled (the third is then running, or about to).
  ASSERT_TRUE(eventually(
      [&] { return fs::exists(out / "journal.jsonl") && journalJobs(out).size() >= 2; }, 120s))
      << readFile(c.out) << readFile(c.err);
  kill(c.pid, SIGKILL);
  ASSERT_TRUE(waitExit(c.pid, 10s).has_value());
  const auto before = journalJobs(out);
  ASSERT_LT(before.size(), 6u);
  // The killed study's session ends too (its server gets SIGTERM when its parent dies).
  EXPECT_TRUE(eventually([&] { return shmWithPrefix(prefix()).empty(); }, 20s));
  // A torn last line, as a kill inside the write would leave, is tolerated.
  { std::ofstream(out / "journal.jsonl", std::ios::app) << R"({"job": 5, "target": "left_hi)"; }

  // Without --resume the journal is not overwritten.
  const auto refused = runStudy(study, out, {});
  EXPECT_EQ(refused.code, 2);
  EXPECT_NE(refused.err.find("--resume"), std::string::npos) << refused.err;

  const auto r = runStudy(study, out, {"--resume", "--jobs", "2"});
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find(std::to_string(before.size()) + " already done, resuming"),
            std::string::npos)
      << r.out;
  expectCompleteResults(out, 6);
  const auto after = journalJobs(out);
  ASSERT_EQ(after.size(), 6u);
  EXPECT_TRUE(std::equal(before.begin(), before.end(), after.begin())) << "journal kept as it was";
  // Only the missing jobs ran: the progress lines name 6 - before of them.
  std::size_t ran = 0;
  for (const auto& l : lines(r.out)) ran += l.rfind("[", 0) == 0 ? 1 : 0;
  EXPECT_EQ(ran, 6 - before.size()) << r.out;

  // A resume of a complete study runs nothing and still succeeds.
  const auto again = runStudy(study, out, {"--resume"});
  EXPECT_EQ(again.code, 0) << again.out << again.err;
  EXPECT_EQ(journalJobs(out).size(), 6u);

  // Another study cannot resume into this journal.
  json other = s;
  other["max_ticks"] = 1600;
  const auto wrong = runStudy(writeStudy(dir, "other.json", other), out, {"--resume"});
  EXPECT_EQ(wrong.code, 2);
  EXPECT_NE(wrong.err.find("belongs to another study"), std::string::npos) << wrong.err;
}

TEST_F(Study, AFailingJobDoesNotStopTheOthers) {
  // An agent set naming a missing binary: every server rejects its input; the study records why
  // for each job, runs them all and exits 1.
  const fs::path agents = dir.path() / "agents.json";
  std::ofstream(agents)
      << R"({"agents": [{"name": "a", "binary": "/nonexistent/agent", "rate": 1}]})";
  json s = smallStudy();
  s["agents"] = agents.string();
  const auto r = runStudy(writeStudy(dir, "study.json", s), dir.path() / "out",
                          {"--jobs", "2", "--job-timeout", "60"});
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  const auto csv = lines(readFile(dir.path() / "out/results.csv"));
  ASSERT_EQ(csv.size(), 5u);
  for (std::size_t i = 1; i < csv.size(); ++i) {
    EXPECT_NE(csv[i].find("could not run: the server rejected the input"), std::string::npos)
        << csv[i];
    EXPECT_NE(csv[i].find("agents[0].binary"), std::string::npos) << csv[i];
  }
  EXPECT_EQ(journalJobs(dir.path() / "out").size(), 4u);
}

TEST_F(Study, AJobOverItsTimeIsStoppedAndRecorded) {
  json s = smallStudy();
  s["targets"] = {{{"name", "behind_wall"}, {"xyz", {6.0, 0.0, 1.5}}}};
  s["manikins"] = {{{"name", "M50"}, {"stature", 1.755}}};
  s["max_ticks"] = 100000000;  // never reached: the job timeout stops it
  const auto r =
      runStudy(writeStudy(dir, "study.json", s), dir.path() / "out", {"--job-timeout", "2"});
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  const auto csv = lines(readFile(dir.path() / "out/results.csv"));
  ASSERT_EQ(csv.size(), 2u);
  EXPECT_NE(csv[1].find("could not run: timeout after 2 s"), std::string::npos) << csv[1];
}

TEST(StudyFile, ShippedStudiesLoadAndDefaultFamily) {
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(sourceDir() / "studies")) {
    if (e.path().extension() != ".json") continue;
    const auto st = mkp::study::loadStudy(e.path());
    EXPECT_GE(st.targets.size(), 2u) << e.path();
    ++n;
  }
  EXPECT_GE(n, 1u);
  const auto st = mkp::study::loadStudy(sourceDir() / "studies/aircraft_trap.json");
  ASSERT_EQ(st.manikins.size(), 4u);  // the default family, ANSUR II statures
  EXPECT_EQ(st.manikins[0].name, "F5");
  EXPECT_DOUBLE_EQ(st.manikins[0].stature, 1.525);
  EXPECT_DOUBLE_EQ(st.manikins[1].stature, 1.626);
  EXPECT_DOUBLE_EQ(st.manikins[2].stature, 1.755);
  EXPECT_EQ(st.manikins[3].name, "M95");
  EXPECT_DOUBLE_EQ(st.manikins[3].stature, 1.870);
  // A job's scene: the target replaced, the scene's start pose and head limits kept, mesh paths
  // made absolute.
  const json scene = mkp::study::jobScene(st, 1, 3);
  EXPECT_EQ(scene["target"]["xyz"],
            json({st.targets[1].xyz[0], st.targets[1].xyz[1], st.targets[1].xyz[2]}));
  EXPECT_DOUBLE_EQ(scene["manikin"]["stature"].get<double>(), 1.870);
  EXPECT_EQ(scene["manikin"]["head_limits_deg"], st.scene_json["manikin"]["head_limits_deg"]);
  EXPECT_TRUE(fs::path(scene["obstacles"][0]["mesh"].get<std::string>()).is_absolute());
}

// A scene whose target names the part it lies on: each study target is a point of its own, so
// the jobs' scenes drop the part (their reports name none); the study's startup timeout.
TEST(StudyFile, LowerFuselageTargetsNameTheirParts) {
  const auto st = mkp::study::loadStudy(sourceDir() / "studies/lower_fuselage.json");
  EXPECT_EQ(st.scene_json["target"]["part"], "lower_fuselage/bay/rack_1/connector_J12");
  // Its agents map the session's model: the default wait is enough, given explicitly here.
  EXPECT_DOUBLE_EQ(st.startup_timeout_s, 120);
  ASSERT_GE(st.targets.size(), 3u);
  for (std::size_t t = 0; t < st.targets.size(); ++t) {
    const json scene = mkp::study::jobScene(st, t, 0);
    // Each job names its own target's part, not the scene's.
    EXPECT_EQ(scene["target"]["part"], st.targets[t].part) << scene["target"].dump();
    EXPECT_NE(st.targets[t].part.find(st.targets[t].name.substr(st.targets[t].name.find('.') + 1)),
              std::string::npos)
        << st.targets[t].part;
    EXPECT_EQ(scene["target"]["xyz"],
              json({st.targets[t].xyz[0], st.targets[t].xyz[1], st.targets[t].xyz[2]}));
  }
  EXPECT_DOUBLE_EQ(
      mkp::study::loadStudy(sourceDir() / "studies/aircraft_trap.json").startup_timeout_s,
      120);  // the default
}

TEST(StudyFile, ManikinFieldsMergeIntoTheScenes) {
  TempDir dir;
  const fs::path p = dir.path() / "s.json";
  std::ofstream(p) << json{{"scene", (sourceDir() / "scenes/aircraft_trap.json").string()},
                           {"targets",
                            {{{"name", "a"},
                              {"xyz", {0, 0, 2.1}},
                              {"radius", 0.05},
                              {"standing_distance", 0.7}}}},
                           {"manikins",
                            {{{"name", "stiff"},
                              {"start", {{"x", -2.0}}},
                              {"head_limits_deg", {{"alpha", {-30, 30}}}}}}}}
                          .dump();
  const auto st = mkp::study::loadStudy(p);
  const json scene = mkp::study::jobScene(st, 0, 0);
  EXPECT_DOUBLE_EQ(st.manikins[0].stature, 1.75);  // the scene's
  EXPECT_EQ(scene["manikin"]["start"]["x"], -2.0);
  EXPECT_EQ(scene["manikin"]["start"]["y"], -0.2);  // kept from the scene
  EXPECT_EQ(scene["manikin"]["head_limits_deg"]["alpha"], json({-30, 30}));
  EXPECT_EQ(scene["manikin"]["head_limits_deg"]["beta"], json({-40, 40}));  // kept
  EXPECT_EQ(scene["target"]["radius"], 0.05);
  EXPECT_EQ(scene["task"]["standing_distance"], 0.7);
}

// A study target may name the part it lies on, as a scene's target does: the point and radius
// are resolved once by the scene's rule, the job's scene names the part, and the results do.
TEST(StudyFile, ATargetOnAPartGetsThePointAndRadiusOfTheScenesRule) {
  TempDir dir;
  const fs::path p = dir.path() / "s.json";
  std::ofstream(p) << json{{"scene", (sourceDir() / "scenes/aircraft_trap.json").string()},
                           {"targets",
                            {{{"name", "pipe"}, {"part", "hydraulic_p*"}},
                             {{"name", "at"}, {"part", "avionics_unit"}, {"xyz", {0, 0, 2.15}}},
                             {{"name", "plain"}, {"xyz", {0, 0, 2.1}}}}}}
                          .dump();
  const auto st = mkp::study::loadStudy(p);
  ASSERT_EQ(st.targets.size(), 3u);
  EXPECT_EQ(st.targets[0].part, "hydraulic_pipe");
  const json pipe = mkp::study::jobScene(st, 0, 0);
  EXPECT_EQ(pipe["target"]["part"], "hydraulic_pipe");
  EXPECT_NEAR(pipe["target"]["radius"].get<double>(), 0.01, 1e-12);  // a quarter of its 40 mm
  const auto sc = mkp::scene::loadScene(st.scene);
  std::size_t k = 0;
  while (sc.obstacles[k].name != "hydraulic_pipe") ++k;
  const auto at = mkp::scene::targetOnPart(sc.obstacles, k);
  ASSERT_TRUE(at.found);
  EXPECT_EQ(pipe["target"]["xyz"], json({at.p_W.x(), at.p_W.y(), at.p_W.z()}));
  const json given = mkp::study::jobScene(st, 1, 0);
  EXPECT_EQ(given["target"]["xyz"], json({0, 0, 2.15}));
  EXPECT_EQ(given["target"]["part"], "avionics_unit");
  EXPECT_FALSE(mkp::study::jobScene(st, 2, 0)["target"].contains("part"));
}

// A study target may ask for a reach in the scene's syntax: checked by the scene's rules when the
// study is read, resolved (a part's point, the normalised approach) and written into the job's
// scene, which the server's loader reads back. The study target is the job's whole task.
TEST(StudyFile, AReachTargetGivesItsJobsTheReach) {
  TempDir dir;
  const fs::path p = dir.path() / "s.json";
  std::ofstream(p) << json{
      {"scene", (sourceDir() / "scenes/aircraft_trap.json").string()},
      {"targets",
       {{{"name", "grab"},
         {"reach", {{"xyz", {0, 0, 2.1}}, {"hand", "left"}, {"approach", {0, 0, 2}}}}},
        {{"name", "both"},
         {"xyz", {0, 0, 2.15}},
         {"reach", {{"part", "avionics_unit"}, {"tolerance", 0.05}}}},
        {{"name", "plain"},
         {"xyz",
          {0, 0, 2.1}}}}}}.dump();
  const auto st = mkp::study::loadStudy(p);
  ASSERT_EQ(st.targets.size(), 3u);
  // Loads a job's scene as the server does (its mesh paths are absolute).
  auto load = [&](std::size_t t) {
    const fs::path f = dir.path() / ("job" + std::to_string(t) + ".json");
    std::ofstream(f) << mkp::study::jobScene(st, t, 0).dump();
    return mkp::scene::loadScene(f);
  };

  const auto& grab = st.targets[0];
  EXPECT_FALSE(grab.see_target);
  EXPECT_TRUE(grab.has_reach);
  EXPECT_EQ(json(grab.xyz), json({0, 0, 2.1}));  // the reach point, as the scene loader's
  const json gs = mkp::study::jobScene(st, 0, 0);
  EXPECT_FALSE(gs.contains("target")) << "a reach alone: nothing to see";
  EXPECT_EQ(gs["reach"]["approach"], json({0.0, 0.0, 1.0}));
  EXPECT_EQ(gs["reach"]["hand"], "left");
  const auto g = load(0);
  EXPECT_FALSE(g.see_target);
  ASSERT_TRUE(g.reach.has_value());
  EXPECT_EQ(g.reach->hand, mkp::scene::Hand::kLeft);
  EXPECT_EQ(g.reach->tolerance, mkp::scene::kDefaultReachTolerance);
  EXPECT_EQ(g.reach->approach_W, Eigen::Vector3d(0, 0, 1));
  EXPECT_EQ(g.target_W, Eigen::Vector3d(0, 0, 2.1));

  // Both: the target to see is the study target's point, the reach on the part by the scene's
  // rule, resolved once.
  const auto b = load(1);
  EXPECT_TRUE(st.targets[1].see_target);
  EXPECT_TRUE(b.see_target);
  EXPECT_EQ(b.target_W, Eigen::Vector3d(0, 0, 2.15));
  ASSERT_TRUE(b.reach.has_value());
  EXPECT_EQ(b.reach->part, "avionics_unit");
  EXPECT_EQ(b.reach->tolerance, 0.05);
  const auto sc = mkp::scene::loadScene(st.scene);
  std::size_t k = 0;
  while (sc.obstacles[k].name != "avionics_unit") ++k;
  const auto at = mkp::scene::targetOnPart(sc.obstacles, k);
  ASSERT_TRUE(at.found);
  EXPECT_EQ(b.reach->xyz_W, at.p_W);

  const auto plain = load(2);
  EXPECT_FALSE(st.targets[2].has_reach);
  EXPECT_FALSE(plain.reach.has_value());
  EXPECT_TRUE(plain.see_target);
}

// A scene with a reach alone: a study target to see replaces it (the job has no reach), a study
// reach replaces it, and every job's scene loads.
TEST(StudyFile, AReachSceneTakesTheStudyTargetsTask) {
  TempDir dir;
  const fs::path p = dir.path() / "s.json";
  std::ofstream(p) << json{{"scene", (sourceDir() / "scenes/reach_panel.json").string()},
                           {"targets",
                            {{{"name", "look"}, {"xyz", {0, 1.26, 1.2}}},
                             {{"name", "right"},
                              {"reach", {{"part", "connector"}, {"hand", "right"}}}}}}}
                          .dump();
  const auto st = mkp::study::loadStudy(p);
  EXPECT_TRUE(st.scene_json.contains("reach"));
  EXPECT_FALSE(st.scene_json.contains("target"));
  const json look = mkp::study::jobScene(st, 0, 0);
  EXPECT_FALSE(look.contains("reach"));
  EXPECT_EQ(look["target"]["xyz"], json({0, 1.26, 1.2}));
  const json right = mkp::study::jobScene(st, 1, 0);
  EXPECT_FALSE(right.contains("target"));
  EXPECT_EQ(right["reach"]["hand"], "right");
  EXPECT_EQ(right["reach"]["part"], "connector");
  EXPECT_FALSE(right["reach"].contains("approach")) << "the scene's approach is not the target's";
  for (std::size_t t = 0; t < 2; ++t) {
    const fs::path f = dir.path() / ("job" + std::to_string(t) + ".json");
    std::ofstream(f) << mkp::study::jobScene(st, t, 0).dump();
    EXPECT_NO_THROW((void)mkp::scene::loadScene(f)) << f;
  }
}

struct BadCase {
  std::string text;    // the study file
  std::string needle;  // in the one error line, after the file name
};

TEST_F(Study, BadStudyFilesGetOneLineAndExitTwo) {
  const std::string sc = scene("open_room");
  const std::string ok_targets = R"("targets": [{"name": "a", "xyz": [0, 2, 1.5]}])";
  const std::vector<BadCase> cases = {
      {"", "file: study file is empty"},
      {"{\"scene\": \"" + sc + "\",\n  " + ok_targets + ",\n  \"max_ticks\": }",
       "line 3, column 16: JSON syntax error"},
      {"{\"scene\": \"" + sc + "\", \"scene\": \"x\", " + ok_targets + "}", "scene: duplicate key"},
      {"{\"scene\": \"" + sc + "\", \"targts\": []}", "targts: unknown key"},
      {"{\"scene\": \"" + sc + "\"}", "targets: missing required field"},
      {"{\"scene\": \"nowhere.json\", " + ok_targets + "}",
       "scene: scene file 'nowhere.json' not found"},
      {"{\"scene\": 3, " + ok_targets + "}", "scene: expected a string, got number"},
      {"{\"scene\": \"" + sc + "\", \"targets\": []}", "targets: at least one target"},
      {"{\"scene\": \"" + sc + "\", \"targets\": [{\"name\": \"a\", \"xyz\": [0, 2]}]}",
       "targets[0].xyz: expected an array of 3 numbers, got 2 elements"},
      {"{\"scene\": \"" + sc + "\", \"targets\": [{\"name\": \"a\", \"xyz\": [0, 2, \"1\"]}]}",
       "targets[0].xyz[2]: expected a number, got string"},
      {"{\"scene\": \"" + sc + "\", \"targets\": [{\"name\": \"a/b\", \"xyz\": [0, 2, 1]}]}",
       "targets[0].name: name 'a/b' is invalid"},
      {"{\"scene\": \"" + sc + "\", \"targets\": [{\"name\": \"a\", \"part\": \"washer\"}]}",
       "targets[0].part: 'washer' names no obstacle of the scene"},
      {"{\"scene\": \"" + sc +
           "\", \"targets\": [{\"name\": \"a\", \"xyz\": [0, 2, 1]}, {\"name\": \"a\", \"xyz\": "
           "[0, 1, 1]}]}",
       "targets[1].name: duplicate target name 'a'"},
      {"{\"scene\": \"" + sc +
           "\", \"targets\": [{\"name\": \"a\", \"xyz\": [0, 2, 1], \"radius\": 0}]}",
       "targets[0].radius: must be > 0, got 0"},
      {"{\"scene\": \"" + sc + "\", " + ok_targets +
           ", \"manikins\": [{\"name\": \"F5\", \"stature\": 3}]}",
       "manikins[0].stature: must be in [1, 2.3] m, got 3"},
      {"{\"scene\": \"" + sc + "\", " + ok_targets +
           ", \"manikins\": [{\"name\": \"F5\", \"head_limits_deg\": {\"alpha\": [10, -10]}}]}",
       "manikins[0].head_limits_deg.alpha: min 10 > max -10"},
      {"{\"scene\": \"" + sc + "\", " + ok_targets +
           ", \"manikins\": [{\"name\": \"F5\", \"start\": {\"w\": 1}}]}",
       "manikins[0].start.w: unknown key"},
      {"{\"scene\": \"" + sc + "\", " + ok_targets + ", \"manikins\": []}",
       "manikins: at least one manikin"},
      {"{\"scene\": \"" + sc + "\", " + ok_targets + ", \"max_ticks\": 2.5}",
       "max_ticks: expected an integer from 1"},
      {"{\"scene\": \"" + sc + "\", " + ok_targets + ", \"agents\": \"none.json\"}",
       "agents: agent-set file 'none.json' not found"},
      {"{\"scene\": \"" + sc + "\", " + ok_targets + ", \"startup_timeout_s\": 0}",
       "startup_timeout_s: must be in [0.1, 600] s, got 0"},
      {"{\"scene\": \"" + sc + "\", " + ok_targets + ", \"startup_timeout_s\": \"1\"}",
       "startup_timeout_s: expected a number, got string"},
      {"{\"scene\": \"" + sc +
           "\", \"targets\": [{\"name\": \"a\", \"reach\": {\"xyz\": [0, 2, 1], "
           "\"tolerance\": 0}}]}",
       "targets[0].reach.tolerance: must be in (0, 0.5] m, got 0"},
      {"{\"scene\": \"" + sc +
           "\", \"targets\": [{\"name\": \"a\", \"reach\": {\"xyz\": [0, 2, 1], "
           "\"hand\": \"both\"}}]}",
       "targets[0].reach.hand: expected \"left\", \"right\" or \"either\", got 'both'"},
      {"{\"scene\": \"" + sc +
           "\", \"targets\": [{\"name\": \"a\", \"reach\": {\"xyz\": [0, 2, 1], "
           "\"approach\": [0, 0, 0]}}]}",
       "targets[0].reach.approach: must be a non-zero direction"},
      {"{\"scene\": \"" + sc +
           "\", \"targets\": [{\"name\": \"a\", \"reach\": {\"xyz\": [0, 2, 1e999]}}]}",
       "targets[0].reach.xyz[2]: number is not finite"},
      {"{\"scene\": \"" + sc +
           "\", \"targets\": [{\"name\": \"a\", \"reach\": {\"hand\": \"left\"}}]}",
       "targets[0].reach.xyz: missing required field"},
      {"{\"scene\": \"" + sc +
           "\", \"targets\": [{\"name\": \"a\", \"reach\": {\"part\": \"washer\"}}]}",
       "targets[0].reach.part: 'washer' names no obstacle"},
      {"{\"scene\": \"" + sc +
           "\", \"targets\": [{\"name\": \"a\", \"reach\": {\"xyz\": [0, 2, 1], \"r\": 1}}]}",
       "targets[0].reach.r: unknown key"},
      {"{\"scene\": \"" + sc + "\", \"targets\": [{\"name\": \"a\", \"reach\": [0, 2, 1]}]}",
       "targets[0].reach: expected an object, got array"},
      {"{\"scene\": \"" + sc +
           "\", \"targets\": [{\"name\": \"a\", \"radius\": 0.1, \"reach\": {\"xyz\": [0, 2, "
           "1]}}]}",
       "targets[0].radius: a radius is for a target to see"},
      {"[1, 2]", "(top level): expected an object, got array"},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const fs::path p = dir.path() / ("bad" + std::to_string(i) + ".json");
    std::ofstream(p) << cases[i].text;
    const auto r = runStudy(p, dir.path() / ("out" + std::to_string(i)), {});
    EXPECT_EQ(r.code, 2) << cases[i].text << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(p.string() + ": " + cases[i].needle), std::string::npos)
        << "want '" << cases[i].needle << "' in: " << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
  // A bad scene is reported with the scene's own one line.
  const fs::path bad_scene = dir.path() / "scene.json";
  std::ofstream(bad_scene) << R"({"obstacles": [], "target": {"xyz": [0, 0, 1]}})";
  const fs::path p = dir.path() / "with_bad_scene.json";
  std::ofstream(p) << "{\"scene\": \"scene.json\", " + ok_targets + "}";
  const auto r = runStudy(p, dir.path() / "outs", {});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find(p.string() + ": scene: " + bad_scene.string() + ": obstacles: at least one"),
            std::string::npos)
      << r.err;
  // A scene with neither a target nor a reach: the scene's line.
  std::ofstream(bad_scene) << R"({"obstacles": [{"box": [1, 1, 1]}]})";
  const auto n = runStudy(p, dir.path() / "outn", {});
  EXPECT_EQ(n.code, 2);
  EXPECT_EQ(std::count(n.err.begin(), n.err.end(), '\n'), 1) << n.err;
  EXPECT_NE(n.err.find(p.string() + ": scene: " + bad_scene.string() +
                       ": target: missing required field: a scene needs a target or a reach"),
            std::string::npos)
      << n.err;
  // Missing file, bad option.
  EXPECT_EQ(runStudy(dir.path() / "none.json", dir.path() / "o", {}).code, 2);
  EXPECT_EQ(runStudy(p, dir.path() / "o", {"--jobs", "0"}).code, 2);
  EXPECT_EQ(run({studyBin(), "--help"}).code, 0);
}

std::string findOnPath(const std::string& name) {
  std::istringstream path(std::getenv("PATH") ? std::getenv("PATH") : "/usr/bin:/bin");
  for (std::string d; std::getline(path, d, ':');) {
    if (fs::exists(fs::path(d) / name)) return (fs::path(d) / name).string();
  }
  return {};
}

TEST_F(Study, ReportPageInHeadlessChromium) {
  const std::string node = findOnPath("node");
  const fs::path chromium = std::getenv("MKP_CHROMIUM") ? fs::path(std::getenv("MKP_CHROMIUM"))
                                                        : fs::path("/usr/bin/chromium");
  const fs::path modules = sourceDir() / "viewer/node_modules";
  if (node.empty()) GTEST_SKIP() << "node is not installed (apt-get install nodejs)";
  if (!fs::exists(chromium)) GTEST_SKIP() << chromium << " is missing (apt-get install chromium)";
  if (!fs::exists(modules / "playwright-core/package.json")) {
    GTEST_SKIP() << "playwright-core is missing: run npm ci in viewer";
  }
  json s = smallStudy();
  s["targets"].push_back({{"name", "left_high"}, {"xyz", {-1.0, 2.0, 1.8}}});
  const fs::path out = dir.path() / "out";
  // With the pictures: the page must show them as it shows the top views.
  const auto r = runStudy(writeStudy(dir, "study.json", s), out, {"--jobs", "2"}, true);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  const auto page =
      run({node, (sourceDir() / "tests/study/report_page.mjs").string(), "--page",
           (out / "report.html").string(), "--chromium", chromium.string(), "--modules",
           modules.string(), "--profile", (dir.path() / "profile").string(), "--targets",
           "ahead,behind_wall,left_high", "--manikins", "F5,M95"},
          90s);
  std::cout << page.out;
  if (page.code == 77) GTEST_SKIP() << "Chromium could not start here: " << page.err;
  EXPECT_EQ(page.code, 0) << page.out << page.err;
}

// ---- MPI ----

/// mpirun on this machine: more ranks than cores, no binding (a rank's sessions use every core),
/// recovery from a dead rank, and no cross-memory-attach copies (containers often forbid the
/// ptrace they need; results messages are larger than the eager limit).
std::vector<std::string> mpirun(int ranks) {
  std::vector<std::string> argv = {findOnPath("mpirun"),
                                   "--oversubscribe",
                                   "--bind-to",
                                   "none",
                                   "--enable-recovery",
                                   "--mca",
                                   "btl_vader_single_copy_mechanism",
                                   "none",
                                   "-np",
                                   std::to_string(ranks)};
  if (geteuid() == 0) argv.insert(argv.begin() + 1, "--allow-run-as-root");
  return argv;
}

bool haveMpirun() { return !findOnPath("mpirun").empty(); }

/// The MPI tests' sanitizer settings. OpenMPI 4.1 leaks at init and finalize from components it
/// has dlclose'd by then (the frames are "<unknown module>", so no suppression can name them), so
/// leak checking is off in the mpirun'd processes only: the sessions they start run the same
/// binaries as the other study tests, where it is on. ASan and UBSan errors still count: mpirun
/// --enable-recovery hides a rank's exit code, so expectNoSanitizerErrors reads the output.
void noLeakCheckUnderMpirun() {
  std::string asan = std::getenv("ASAN_OPTIONS") ? std::getenv("ASAN_OPTIONS") : "";
  setenv("ASAN_OPTIONS", (asan + (asan.empty() ? "" : ":") + "detect_leaks=0").c_str(), 1);
}
void expectNoSanitizerErrors(const std::string& output) {
  EXPECT_EQ(output.find("ERROR: AddressSanitizer"), std::string::npos) << output;
  EXPECT_EQ(output.find("runtime error:"), std::string::npos) << output;
}

TEST_F(Study, MpiGivesTheLocalPoolsResults) {
  if (!haveMpirun()) GTEST_SKIP() << "mpirun is missing (apt-get install openmpi-bin)";
  const fs::path study = writeStudy(dir, "study.json", smallStudy());
  // The local pool as the issue names it: scripts/study.sh --jobs 2.
  const auto local =
      run({(sourceDir() / "scripts/study.sh").string(), study.string(), "--out",
           (dir.path() / "local").string(), "--jobs", "2", "--session-prefix", prefix()},
          240s);
  ASSERT_EQ(local.code, 0) << local.out << local.err;
  noLeakCheckUnderMpirun();
  auto argv = mpirun(3);
  const fs::path rc = dir.path() / "rc";
  for (const auto& a : {studyBin(), std::string("--mpi"), study.string(), std::string("--out"),
                        (dir.path() / "mpi").string(), std::string("--session-prefix"), prefix(),
                        std::string("--exit-code-file"), rc.string()}) {
    argv.push_back(a);
  }
  const auto r = run(argv, 240s);
  ASSERT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_EQ(readFile(rc), "0\n") << r.out << r.err;
  expectNoSanitizerErrors(r.out + r.err);
  EXPECT_NE(r.out.find("MPI study: 3 ranks, 2 worker(s)"), std::string::npos) << r.out;
  expectCompleteResults(dir.path() / "mpi", 4);
  EXPECT_EQ(csvWithoutWall(dir.path() / "local/results.csv"),
            csvWithoutWall(dir.path() / "mpi/results.csv"));
}

/// Processes whose parent is ppid and whose name is comm.
std::vector<pid_t> childrenNamed(pid_t ppid, const std::string& comm) {
  std::vector<pid_t> out;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string n = e.path().filename().string();
    if (n.find_first_not_of("0123456789") != std::string::npos) continue;
    const std::string stat = readFile(e.path() / "stat");
    const auto open = stat.find('('), close = stat.rfind(')');
    if (open == std::string::npos || close == std::string::npos) continue;
    std::istringstream rest(stat.substr(close + 2));
    char state = 0;
    pid_t parent = 0;
    rest >> state >> parent;
    if (parent == ppid && stat.substr(open + 1, close - open - 1) == comm)
      out.push_back(std::stoi(n));
  }
  return out;
}

TEST_F(Study, AKilledRankStillYieldsTheCompleteResults) {
  if (!haveMpirun()) GTEST_SKIP() << "mpirun is missing (apt-get install openmpi-bin)";
  json s = smallStudy();
  s["targets"].push_back({{"name", "left_high"}, {"xyz", {-1.0, 2.0, 1.8}}});
  const fs::path study = writeStudy(dir, "study.json", s), out = dir.path() / "mpi";
  noLeakCheckUnderMpirun();
  auto argv = mpirun(3);
  const fs::path rc = dir.path() / "rc";
  for (const auto& a :
       {studyBin(), std::string("--mpi"), study.string(), std::string("--out"), out.string(),
        std::string("--session-prefix"), prefix(), std::string("--lost-after"), std::string("3"),
        std::string("--exit-code-file"), rc.string()}) {
    argv.push_back(a);
  }
  const Child c = spawn(argv, dir.path(), "mpirun");
  // Find a worker rank (a child of mpirun) while it runs a job (it has a blackboard_server child),
  // and SIGKILL it.
  pid_t victim = 0;
  ASSERT_TRUE(eventually(
      [&] {
        for (pid_t rank : childrenNamed(c.pid, "mkp_study")) {
          if (!childrenNamed(rank, "blackboard_serv").empty()) {
            victim = rank;
            return true;
          }
        }
        return false;
      },
      120s))
      << readFile(c.out) << readFile(c.err);
  // Rank 0 does not run jobs while it has workers, so this is a worker.
  kill(victim, SIGKILL);
  const auto code = waitExit(c.pid, 240s);
  if (!code) killAndReap(c.pid);
  ASSERT_TRUE(code.has_value()) << "mpirun hung: " << readFile(c.out);
  const std::string log = readFile(c.out);
  EXPECT_EQ(*code, 0) << log << readFile(c.err);
  EXPECT_EQ(readFile(rc), "0\n") << "rank 0's exit code";
  expectNoSanitizerErrors(log + readFile(c.err));
  EXPECT_NE(log.find("taken as dead"), std::string::npos) << log;
  expectCompleteResults(out, 6);
  // The killed rank's session ended with it.
  EXPECT_TRUE(eventually([&] { return shmWithPrefix(prefix()).empty(); }, 20s));
}

}  // namespace
}  // namespace mkp::testing
