#include "mkp/study/results.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace mkp::study {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += (c == '\n' || c == '\r') ? ' ' : c;
  }
  return out + "\"";
}

std::string html(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

/// "reach (left hand, 2 cm), nothing to see" for a target's header in the report page.
std::string reachSummary(const Target& t) {
  const json& r = t.overrides.at("reach");
  return fmt::format("reach ({} hand, {:g} cm){}", r.at("hand").get<std::string>(),
                     r.at("tolerance").get<double>() * 100, t.see_target ? "" : ", nothing to see");
}

// Fixed decimals: the text of a value does not depend on how it was printed elsewhere.
std::string num(const json& v, int decimals) {
  if (!v.is_number()) return "";
  std::string s = fmt::format("{:.{}f}", v.get<double>(), decimals);
  // "-0.000" is zero: one text for one value.
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}
std::string integer(const json& v) {
  return v.is_number() ? fmt::format("{}", v.get<long long>()) : "";
}
std::string text(const json& v) { return v.is_string() ? v.get<std::string>() : ""; }

int isoSeverity(const std::string& iso) {
  return iso == "acceptable" ? 0 : iso == "conditional" ? 1 : iso == "not_acceptable" ? 2 : -1;
}

void writeFile(const fs::path& path, const std::string& content) {
  // Write beside, then rename: a reader never sees half a file, a crash never leaves one.
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << content;
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
  }
  fs::rename(tmp, path);
}

std::string join(const std::vector<std::string>& items, const char* sep = ", ") {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : sep) + s;
  return out;
}

/// The manikins that solved each target, in the study's order: the study's own why-not change
/// ("which manikin of the family does see it"), checked by the solve predicate of its job.
std::map<std::string, std::vector<std::string>> seersOf(
    const Study& study, const std::map<std::size_t, json>& entries) {
  std::map<std::string, std::vector<std::string>> out;
  for (const auto& [index, entry] : entries) {
    (void)index;
    const json rec = record(entry);
    if (rec["solved"].get<bool>()) out[text(rec["target"])].push_back(text(rec["manikin"]));
  }
  for (auto& [target, names] : out) {  // the study's order, not the journal's
    (void)target;
    std::vector<std::string> ordered;
    for (const auto& m : study.manikins)
      if (std::find(names.begin(), names.end(), m.name) != names.end()) ordered.push_back(m.name);
    names = std::move(ordered);
  }
  return out;
}

/// An unsolved job's why-not: its server's (report.json's why_not: blocking parts ranked,
/// checked changes) and the family's manikins that see the target; null for a solved job or
/// one that could not run.
json whyNotOf(const json& entry, const json& rec,
              const std::map<std::string, std::vector<std::string>>& seers) {
  if (!rec["ran"].get<bool>() || rec["solved"].get<bool>()) return nullptr;
  const json& r = entry.value("report", json());
  json w = {{"blocking_parts", json::array()}, {"changes", json::array()}};
  if (r.is_object() && r.contains("why_not") && r["why_not"].is_object()) {
    const json& from = r["why_not"];
    for (const char* k : {"blocking_parts", "changes", "none"})
      if (from.contains(k)) w[k] = from[k];
  }
  if (const auto it = seers.find(text(rec["target"])); it != seers.end()) {
    for (const auto& m : it->second) {
      w["changes"].push_back(
          {{"kind", "manikin"},
           {"value", m},
           {"checked", true},
           {"text", fmt::format("manikin {} of the family (its job is solved)", m)}});
    }
  }
  if (!w["changes"].empty()) w.erase("none");
  return w;
}

/// The why-not's two CSV fields: the blocking parts, and the changes as "kind part-or-value".
std::pair<std::string, std::string> whyNotFields(const json& w) {
  if (!w.is_object()) return {};
  std::vector<std::string> parts, changes;
  for (const auto& p : w["blocking_parts"]) parts.push_back(text(p));
  for (const auto& c : w["changes"]) {
    std::string what = text(c.value("kind", json()));
    if (c.contains("part")) what += fmt::format(" {}", text(c["part"]));
    if (c.contains("value"))
      what += fmt::format(" {}", c["value"].is_number() ? num(c["value"], 3) : text(c["value"]));
    if (c.contains("unit")) what += fmt::format(" {}", text(c["unit"]));
    changes.push_back(what);
  }
  if (changes.empty() && w.contains("none"))
    changes.push_back(fmt::format("none: {}", text(w["none"])));
  return {join(parts, "; "), join(changes, "; ")};
}

/// The job's hand got to the reach point (false for a job without a reach or that did not run).
bool reachedOf(const json& rec) {
  const json& r = rec.value("reach_reached", json());
  return r.is_boolean() && r.get<bool>();
}

/// What a target asks of each manikin: to see it, to reach it (a reach alone), or both.
enum class Asked { kSee, kReach, kBoth };
Asked askedOf(const Target& t) {
  return !t.has_reach ? Asked::kSee : t.see_target ? Asked::kBoth : Asked::kReach;
}
/// The summary's verb for a target ("can see", "can reach", "can see and reach") and the
/// participle of its "Only some" list ("seen by", "reached by", "seen and reached by").
const char* verbOf(Asked a) {
  return a == Asked::kSee ? "see" : a == Asked::kReach ? "reach" : "see and reach";
}
const char* participleOf(Asked a) {
  return a == Asked::kSee ? "seen" : a == Asked::kReach ? "reached" : "seen and reached";
}

/// Why the hand is not at its point, short, from the run report's reach.why_not: "beyond reach
/// by 0.12 m", "the arm meets <parts>", else the server's text; empty when it says nothing.
std::string reachWhyNotOf(const json& entry) {
  const json& r = entry.value("report", json());
  if (!r.is_object() || !r.contains("reach") || !r["reach"].is_object()) return "";
  const json& w = r["reach"].value("why_not", json());
  if (!w.is_object()) return "";
  if (w.contains("beyond_reach_m") && w["beyond_reach_m"].is_number())
    return fmt::format("beyond reach by {} m", num(w["beyond_reach_m"], 2));
  std::vector<std::string> parts;
  if (w.contains("blocking_parts") && w["blocking_parts"].is_array())
    for (const auto& p : w["blocking_parts"]) parts.push_back(text(p));
  if (!parts.empty()) return "the arm meets " + join(parts);
  return text(w.value("text", json()));
}

/// A reach alone's verdict for one job: "reached" (solved), "not reached (why)" (the hand is not
/// at the point), or "not solved" (the hand is there, another condition fails).
std::string reachVerdictOf(const json& rec) {
  if (rec["solved"].get<bool>()) return "reached";
  if (reachedOf(rec)) return "not solved";
  const std::string why = text(rec.value("reach_why_not", json()));
  return why.empty() ? "not reached" : fmt::format("not reached ({})", why);
}

}  // namespace

const char* toString(Verdict v) {
  switch (v) {
    case Verdict::kAcceptable:
      return "solved, ISO 11226 acceptable";
    case Verdict::kUncomfortable:
      return "solved, ISO 11226 conditional or not acceptable";
    case Verdict::kNotSolved:
      return "not solved";
    case Verdict::kNotRun:
      return "could not run";
    case Verdict::kMissing:
      return "not run yet";
  }
  return "";
}

json journalEntry(std::size_t index, const std::string& target, const std::string& manikin,
                  double stature, bool ran, const std::string& reason, double wall_s,
                  const json& report) {
  return {{"job", index}, {"target", target}, {"manikin", manikin}, {"stature_m", stature},
          {"ran", ran},   {"reason", reason}, {"wall_s", wall_s},   {"report", report}};
}

json record(const json& e) {
  const json& r = e.value("report", json());
  const bool ran = e.value("ran", false) && r.is_object();
  json rec;
  rec["target"] = e.value("target", "");
  rec["manikin"] = e.value("manikin", "");
  rec["stature_m"] = e.value("stature_m", 0.0);
  rec["ran"] = ran;
  rec["solved"] = ran && r.value("solved", false);
  if (!ran) {
    rec["reason"] = "could not run: " + e.value("reason", std::string("unknown"));
  } else {
    std::string reason = r.value("reason", "");
    if (!rec["solved"].get<bool>() && r.contains("failed") && r["failed"].is_string()) {
      reason += "; failed: " + r["failed"].get<std::string>();
    }
    rec["reason"] = reason;
  }
  rec["wall_s"] = e.value("wall_s", 0.0);
  const json none;
  const json& f = ran && r.contains("final") ? r["final"] : none;
  const json& c = ran && r.contains("comfort") ? r["comfort"] : none;
  auto get = [](const json& o, const char* k) {
    return o.is_object() && o.contains(k) ? o[k] : json();
  };
  rec["ticks"] = ran ? r.value("ticks", json()) : json();
  for (const char* k :
       {"x", "y", "theta_deg", "alpha_deg", "beta_deg", "theta_b_deg", "eye_target_m"}) {
    rec[k] = get(f, k);
  }
  rec["rula_neck"] = get(c, "rula_neck");
  rec["iso11226"] = get(c, "iso11226");
  // The reach (null when the job asks none) and the whole body.
  const json& reach = ran && r.contains("reach") ? r["reach"] : none;
  rec["reach_reached"] = get(reach, "reached");
  rec["reach_hand"] = get(reach, "hand");
  rec["reach_distance_m"] = get(reach, "distance");
  rec["posture"] = get(f, "posture");
  for (const char* k : {"rula_grand", "rula_worst_part", "reba", "reba_worst_part"})
    rec[k] = get(c, k);
  return rec;
}

Verdict verdictOf(const json& rec) {
  if (!rec.value("ran", false)) return Verdict::kNotRun;
  if (!rec.value("solved", false)) return Verdict::kNotSolved;
  return text(rec["iso11226"]) == "acceptable" ? Verdict::kAcceptable : Verdict::kUncomfortable;
}

std::string csvText(const Study& study, const std::map<std::size_t, json>& entries) {
  std::string out = std::string(kCsvHeader) + "\n";
  const auto seers = seersOf(study, entries);
  for (const auto& [index, entry] : entries) {
    (void)index;
    const json rec = record(entry);
    const auto [blocking, changes] = whyNotFields(whyNotOf(entry, rec, seers));
    std::string part;  // the study's target names it, whether the job ran or not
    for (const auto& t : study.targets)
      if (t.name == text(rec["target"])) part = t.part;
    const json& reached = rec["reach_reached"];
    out += fmt::format(
        "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
        csvField(text(rec["target"])), csvField(text(rec["manikin"])), num(rec["stature_m"], 3),
        rec["solved"].get<bool>() ? "true" : "false", csvField(text(rec["reason"])),
        integer(rec["ticks"]), num(rec["wall_s"], 3), num(rec["x"], 4), num(rec["y"], 4),
        num(rec["theta_deg"], 3), num(rec["alpha_deg"], 3), num(rec["beta_deg"], 3),
        num(rec["theta_b_deg"], 3), num(rec["eye_target_m"], 4), integer(rec["rula_neck"]),
        csvField(text(rec["iso11226"])), csvField(part), csvField(blocking), csvField(changes),
        reached.is_boolean() ? (reached.get<bool>() ? "true" : "false") : "",
        csvField(text(rec["reach_hand"])), num(rec["reach_distance_m"], 4),
        csvField(text(rec["posture"])), integer(rec["rula_grand"]),
        csvField(text(rec["rula_worst_part"])), integer(rec["reba"]),
        csvField(text(rec["reba_worst_part"])));
  }
  return out;
}

Summary writeResults(const Study& study, const fs::path& dir,
                     const std::map<std::size_t, json>& entries, const std::string& date) {
  const std::size_t nt = study.targets.size(), nm = study.manikins.size();
  Summary sum;
  sum.jobs = nt * nm;
  std::vector<json> recs(sum.jobs);
  const auto seers = seersOf(study, entries);
  for (const auto& [index, entry] : entries) {
    if (index < sum.jobs) {
      recs[index] = record(entry);
      recs[index]["why_not"] = whyNotOf(entry, recs[index], seers);
      recs[index]["reach_why_not"] = reachWhyNotOf(entry);  // the page's, not a results field
    }
  }

  // ---- The summary in words ----
  // Per what the targets ask (Asked's order): which no manikin, some, or every manikin does.
  std::array<std::vector<std::string>, 3> none_do, all_do, some_do;
  std::vector<std::string> comfort, not_run, reaches;
  for (std::size_t t = 0; t < nt; ++t) {
    std::vector<std::string> yes, no, unknown, reached, not_reached;
    const json* worst = nullptr;
    for (std::size_t m = 0; m < nm; ++m) {
      const json& rec = recs[t * nm + m];
      const std::string& mname = study.manikins[m].name;
      if (rec.is_null()) {
        unknown.push_back(mname);
        continue;
      }
      ++sum.done;
      const Verdict v = verdictOf(rec);
      if (v == Verdict::kNotRun) {
        ++sum.not_run;
        unknown.push_back(mname);
        not_run.push_back(
            fmt::format("{}/{} ({})", study.targets[t].name, mname, text(rec["reason"])));
        continue;
      }
      // Whether the hand got there, solved or not (a job may reach and still not see).
      if (askedOf(study.targets[t]) == Asked::kBoth)
        (reachedOf(rec) ? reached : not_reached).push_back(mname);
      if (v == Verdict::kNotSolved) {
        no.push_back(mname);
        continue;
      }
      ++sum.solved;
      yes.push_back(mname);
      const auto key = [](const json& r) {
        return std::pair{r["rula_neck"].is_number() ? r["rula_neck"].get<int>() : 0,
                         isoSeverity(text(r["iso11226"]))};
      };
      if (!worst || key(rec) > key(*worst)) worst = &rec;
    }
    const std::string& tname = study.targets[t].name;
    const Asked asked = askedOf(study.targets[t]);
    const auto a = static_cast<std::size_t>(asked);
    const std::string tail =
        unknown.empty() ? "" : fmt::format(" (no result for {})", join(unknown));
    if (yes.empty() && !no.empty())
      none_do[a].push_back(tname + tail);
    else if (!yes.empty() && no.empty())
      all_do[a].push_back(tname + tail);
    else if (!yes.empty())
      some_do[a].push_back(fmt::format("{} ({} by {}; not by {}){}", tname, participleOf(asked),
                                       join(yes), join(no), tail));
    if (!reached.empty() || !not_reached.empty()) {
      reaches.push_back(not_reached.empty() ? fmt::format("{}: every manikin", tname)
                        : reached.empty()   ? fmt::format("{}: no manikin", tname)
                                            : fmt::format("{}: {}, not {}", tname, join(reached),
                                                          join(not_reached)));
    }
    if (worst) {
      comfort.push_back(fmt::format("{}: RULA neck {}, ISO 11226 {} ({})", tname,
                                    integer((*worst)["rula_neck"]), text((*worst)["iso11226"]),
                                    text((*worst)["manikin"])));
    }
  }
  auto sentence = [&](const std::string& head, const std::vector<std::string>& items) {
    if (!items.empty()) sum.lines.push_back(head + join(items, "; ") + ".");
  };
  sum.lines.push_back(fmt::format("{} of {} jobs done, {} solved, {} could not run.", sum.done,
                                  sum.jobs, sum.solved, sum.not_run));
  for (const Asked asked : {Asked::kSee, Asked::kReach, Asked::kBoth}) {
    const auto a = static_cast<std::size_t>(asked);
    sentence(fmt::format("No manikin of the family can {}: ", verbOf(asked)), none_do[a]);
    sentence(fmt::format("Only some can {}: ", verbOf(asked)), some_do[a]);
    sentence(fmt::format("Every manikin can {}: ", verbOf(asked)), all_do[a]);
  }
  // A target to see and reach: whose hand got there, whether or not the job is solved.
  sentence("The hand reaches the point: ", reaches);
  sentence("Worst comfort per target (among the solved): ", comfort);
  sentence("Could not run: ", not_run);

  // ---- results.csv ----
  writeFile(dir / "results.csv", csvText(study, entries));

  // ---- results.json ----
  json jobs = json::array();
  for (const auto& [index, entry] : entries) {
    json rec = record(entry);
    rec["why_not"] = whyNotOf(entry, rec, seers);
    rec["job"] = index;
    rec["dir"] = fmt::format("jobs/{}/{}", text(rec["target"]), text(rec["manikin"]));
    rec["report"] = entry.value("report", json());
    jobs.push_back(std::move(rec));
  }
  json doc = {{"study", study.name},           {"study_file", study.source.string()},
              {"scene", study.scene.string()}, {"date", date},
              {"jobs_total", sum.jobs},        {"jobs_done", sum.done},
              {"summary", sum.lines},          {"targets", json::array()},
              {"manikins", json::array()},     {"jobs", jobs}};
  for (const auto& t : study.targets) {
    doc["targets"].push_back({{"name", t.name},
                              {"xyz", t.xyz},
                              {"part", t.part.empty() ? json(nullptr) : json(t.part)},
                              {"see_target", t.see_target},
                              {"reach", t.has_reach ? t.overrides.at("reach") : json(nullptr)}});
  }
  for (const auto& m : study.manikins)
    doc["manikins"].push_back({{"name", m.name}, {"stature_m", m.stature}});
  writeFile(dir / "results.json", doc.dump(1) + "\n");

  // ---- report.html (offline: inline style, top views linked from the job directories) ----
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>Study "
    << html(study.name) << "</title>\n<style>\n"
    << "body{font-family:sans-serif;margin:1.5em;color:#222}table{border-collapse:collapse}\n"
    << "th,td{border:1px solid #999;padding:.4em;vertical-align:top;text-align:left}\n"
    << "td.acceptable{background:#c8f0c8}td.uncomfortable{background:#ffe4a0}\n"
    << "td.not_solved{background:#f4b8b8}td.not_run{background:#d8d8d8}td.missing{background:#fff}"
       "\n"
    << "td img{width:220px;display:block;margin-top:.3em;background:#fff}.small{font-size:85%}\n"
    << ".views{display:flex;gap:4px;width:220px}.views a{flex:1}.views img{width:100%}\n"
    << ".legend span{display:inline-block;padding:.2em .5em;margin-right:.5em;border:1px solid "
       "#999}\n"
    << ".reachable{color:#0b5d0b;font-weight:bold}.unreachable{color:#a00000;font-weight:bold}\n"
    << "</style></head><body>\n";
  h << "<h1>Study: " << html(study.name) << "</h1>\n<p>Scene: <code>" << html(study.scene.string())
    << "</code><br>Study file: <code>" << html(study.source.string())
    << "</code><br>Date: " << html(date) << "<br>" << sum.done << " of " << sum.jobs
    << " jobs done.</p>\n";
  if (!study.description.empty()) h << "<p>" << html(study.description) << "</p>\n";
  h << "<h2>Summary</h2>\n<ul id=\"summary\">\n";
  for (const auto& line : sum.lines) h << "<li>" << html(line) << "</li>\n";
  h << "</ul>\n<p class=\"legend\"><span class=\"acceptable\" style=\"background:#c8f0c8\">solved, "
       "ISO 11226 acceptable</span><span style=\"background:#ffe4a0\">solved, conditional or not "
       "acceptable</span><span style=\"background:#f4b8b8\">not solved</span><span "
       "style=\"background:#d8d8d8\">could not run</span></p>\n";
  h << "<h2>Targets &times; manikins</h2>\n<table id=\"results\">\n<thead><tr><th>target</th>";
  for (const auto& m : study.manikins) {
    h << "<th>" << html(m.name) << "<br><span class=\"small\">" << fmt::format("{:.3f}", m.stature)
      << " m</span></th>";
  }
  h << "</tr></thead>\n<tbody>\n";
  for (std::size_t t = 0; t < nt; ++t) {
    const auto& tg = study.targets[t];
    h << "<tr data-target=\"" << html(tg.name) << "\"><th>" << html(tg.name)
      << "<br><span class=\"small\">"
      << fmt::format("({:.3f}, {:.3f}, {:.3f})", tg.xyz[0], tg.xyz[1], tg.xyz[2])
      << (tg.part.empty() ? std::string() : "<br>on part <code>" + html(tg.part) + "</code>")
      << (tg.has_reach ? "<br>" + html(reachSummary(tg)) : std::string()) << "</span></th>";
    for (std::size_t m = 0; m < nm; ++m) {
      const json& rec = recs[t * nm + m];
      const Verdict v = rec.is_null() ? Verdict::kMissing : verdictOf(rec);
      const char* cls = v == Verdict::kAcceptable      ? "acceptable"
                        : v == Verdict::kUncomfortable ? "uncomfortable"
                        : v == Verdict::kNotSolved     ? "not_solved"
                        : v == Verdict::kNotRun        ? "not_run"
                                                       : "missing";
      // With a reach asked: whether this manikin's hand got to the point, as an attribute too.
      const bool marks_reach = tg.has_reach && !rec.is_null() && v != Verdict::kNotRun;
      const bool solved = v == Verdict::kAcceptable || v == Verdict::kUncomfortable;
      const Asked asked = askedOf(tg);
      h << "<td class=\"" << cls << "\" data-manikin=\"" << html(study.manikins[m].name) << "\""
        << (marks_reach
                ? (reachedOf(rec) ? " data-reach=\"reached\"" : " data-reach=\"not_reached\"")
                : "")
        << ">";
      // The verdict says what was asked: a reach alone is reached or not (and why not), a target
      // to see and reach is seen and reached.
      if (asked == Asked::kReach && marks_reach) {
        h << "<b class=\"" << (solved ? "reachable" : "unreachable") << "\">"
          << html(reachVerdictOf(rec)) << "</b>";
      } else {
        h << "<b>"
          << (solved ? (asked == Asked::kBoth ? "seen and reached" : "solved") : toString(v))
          << "</b>";
      }
      if (!rec.is_null()) {
        const std::string jd = fmt::format("jobs/{}/{}", tg.name, study.manikins[m].name);
        if (solved) {
          h << "<br>RULA neck " << integer(rec["rula_neck"]) << ", ISO 11226 "
            << html(text(rec["iso11226"])) << "<br>" << integer(rec["ticks"]) << " ticks, trunk ("
            << num(rec["x"], 2) << ", " << num(rec["y"], 2) << ", " << num(rec["theta_deg"], 0)
            << "&deg;), head &alpha; " << num(rec["alpha_deg"], 0) << "&deg;";
        } else {
          h << "<br><span class=\"small\">" << html(text(rec["reason"])) << "</span>";
          if (const auto [blocking, changes] = whyNotFields(rec["why_not"]);
              !blocking.empty() || !changes.empty()) {
            h << "<br><span class=\"small why_not\">";
            if (!blocking.empty()) h << "hidden by " << html(blocking) << "<br>";
            std::vector<std::string> texts;
            for (const auto& c : rec["why_not"]["changes"]) texts.push_back(text(c["text"]));
            h << (texts.empty()            ? ""
                  : asked == Asked::kReach ? "reached with: "
                                           : "seen with: ")
              << html(texts.empty() ? changes : join(texts, "; ")) << "</span>";
          }
        }
        if (marks_reach && asked == Asked::kReach) {  // the verdict said it: the hand alone
          h << "<br><span class=\"small\">(" << html(text(rec["reach_hand"])) << " hand "
            << num(rec["reach_distance_m"], 3) << " m from the point)</span>";
        } else if (marks_reach) {
          const bool ok = reachedOf(rec);
          h << "<br><span class=\"" << (ok ? "reachable" : "unreachable") << "\">"
            << (ok ? "reachable" : "not reachable") << "</span> <span class=\"small\">("
            << html(text(rec["reach_hand"])) << " hand " << num(rec["reach_distance_m"], 3)
            << " m from the point"
            << (ok || text(rec["reach_why_not"]).empty() ? ""
                                                         : "; " + html(text(rec["reach_why_not"])))
            << ")</span>";
        }
        if (v != Verdict::kNotRun && rec["posture"].is_string()) {
          h << "<br><span class=\"small body\">" << html(text(rec["posture"])) << ", RULA "
            << integer(rec["rula_grand"]) << " (worst " << html(text(rec["rula_worst_part"]))
            << "), REBA " << integer(rec["reba"]) << " (worst "
            << html(text(rec["reba_worst_part"])) << ")</span>";
        }
        if (v != Verdict::kNotRun && fs::exists(dir / jd / "topview.svg")) {
          h << "<a href=\"" << html(jd)
            << "/topview.svg\"><img loading=\"lazy\" alt=\"top view\" src=\"" << html(jd)
            << "/topview.svg\"></a>";
        }
        // What the manikin sees and how it holds its head, side by side under the top view.
        if (v != Verdict::kNotRun && fs::exists(dir / jd / "eye_view.png")) {
          h << "<span class=\"views\">";
          for (const char* view : {"eye_view", "side_view"}) {
            if (!fs::exists(dir / jd / (std::string(view) + ".png"))) continue;
            h << "<a href=\"" << html(jd) << "/" << view << ".png\"><img loading=\"lazy\" class=\""
              << view << "\" alt=\"" << (view[0] == 'e' ? "eye view" : "side view") << "\" src=\""
              << html(jd) << "/" << view << ".png\"></a>";
          }
          h << "</span>";
        }
        h << "<span class=\"small\"><a href=\"" << html(jd) << "/report.json\">report</a>";
        if (v != Verdict::kNotRun && fs::exists(dir / jd / "posture.glb"))
          h << " &middot; <a href=\"" << html(jd) << "/posture.glb\" download>3D (glTF)</a>";
        h << "</span>";
      }
      h << "</td>";
    }
    h << "</tr>\n";
  }
  h << "</tbody></table>\n<p class=\"small\">Each job is a lockstep session of the agents "
       "(blackboard_server and one process per agent); its scene, report, trajectory, top view, "
       "eye view (what the manikin sees; parts hiding the target in magenta) and side view (the "
       "neck angle &alpha;) are in jobs/&lt;target&gt;/&lt;manikin&gt;/. results.csv and "
       "results.json hold the same "
       "records.</p>\n</body></html>\n";
  writeFile(dir / "report.html", h.str());
  return sum;
}

}  // namespace mkp::study
