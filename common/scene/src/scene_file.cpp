// Scene file loader: JSON (metres, degrees) -> Scene (world coordinates, radians).
// The format is documented field by field in scenes/README.md; keep the two in step.

#include "mkp/scene/scene_file.hpp"

#include <fmt/format.h>
#include <fnmatch.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <initializer_list>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <numeric>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "mkp/cad/step_file.hpp"
#include "mkp/mesh/mesh_file.hpp"
#include "mkp/mesh_cache/mesh_cache.hpp"

namespace mkp::scene {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

using json_reader::child;
using json_reader::element;
using json_reader::where;

// Defaults and ranges of the format are in scene.hpp (the one source); these are the loader's own.
constexpr int kCylinderSegments = 24;
constexpr int kSphereSubdivisions = 2;
constexpr double kMinLinearDeflection = 1e-5;  // m: below, a mock-up's tessellation explodes
constexpr double kMaxLinearDeflection = 0.5;   // m
constexpr double kMinAngularDeflectionDeg = 0.5;
constexpr double kMaxAngularDeflectionDeg = 90.0;
constexpr std::size_t kListedParts = 8;  // part names quoted in an error

/// Keeps a part name (STEP or mesh file) within kMaxObstacleNameBytes: its head and tail around a
/// hash of the whole, so two long names stay apart and the end of the path (the part itself) stays
/// readable.
std::string fitName(const std::string& name) {
  if (name.size() <= kMaxObstacleNameBytes) return name;
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : name) h = (h ^ c) * 1099511628211ULL;
  const std::string mark = fmt::format("~{:08x}~", static_cast<std::uint32_t>(h ^ (h >> 32)));
  const std::size_t head = 24;
  std::size_t tail_from = name.size() - (kMaxObstacleNameBytes - head - mark.size());
  std::size_t head_to = head;
  // Cut on UTF-8 character boundaries (never inside a multi-byte sequence).
  auto continuation = [&](std::size_t i) {
    return (static_cast<unsigned char>(name[i]) & 0xC0) == 0x80;
  };
  while (head_to > 0 && continuation(head_to)) --head_to;
  while (tail_from < name.size() && continuation(tail_from)) ++tail_from;
  return name.substr(0, head_to) + mark + name.substr(tail_from);
}

/// One head limit [min, max] in degrees, within [-180, 180].
void headLimit(const json_reader::Reader& rd, const json& limits, const char* key,
               const std::string& path, double& lo_rad, double& hi_rad) {
  const json* v = json_reader::Reader::optional(limits, key);
  if (!v) return;
  const std::string p = child(path, key);
  rd.numbers(*v, p, 2);
  double mm[2];
  for (std::size_t i = 0; i < 2; ++i)
    mm[i] = rd.inRange((*v)[i], element(p, i), -kHeadLimitDeg, kHeadLimitDeg, "deg");
  if (mm[0] > mm[1]) rd.fail(p, fmt::format("min {} > max {}", mm[0], mm[1]));
  lo_rad = mm[0] * kDegToRad;
  hi_rad = mm[1] * kDegToRad;
}

[[noreturn]] void raiseSceneError(const std::string& message) { throw SceneError(message); }

/// The obstacle `name` names: its exact name, else the one obstacle a glob (as parts patterns)
/// matches. None, or several for a glob, is an error at `path` listing the candidates.
std::size_t namedPart(const json_reader::Reader& rd, const std::string& name,
                      const std::vector<Obstacle>& obstacles, const std::string& path) {
  if (name.empty()) rd.fail(path, "part name is empty");
  const std::vector<std::size_t> matched = partsNamed(obstacles, name);
  auto list = [&](const std::vector<std::size_t>& which) {
    std::string names;
    for (std::size_t k = 0; k < which.size() && k < kListedParts; ++k)
      names += (k ? ", " : "") + obstacles[which[k]].name;
    if (which.size() > kListedParts) names += fmt::format(", ... ({} in all)", which.size());
    return names;
  };
  if (matched.size() == 1) return matched[0];
  if (matched.empty()) {
    std::vector<std::size_t> all(obstacles.size());
    std::iota(all.begin(), all.end(), std::size_t{0});
    rd.fail(path, fmt::format("'{}' names no obstacle (obstacles: {})", name, list(all)));
  }
  rd.fail(path, fmt::format("'{}' matches {} obstacles ({}): name one", name, matched.size(),
                            list(matched)));
}

/// [x, y, z], each finite.
Eigen::Vector3d vector3(const json_reader::Reader& rd, const json& v, const std::string& path) {
  rd.numbers(v, path, 3);
  return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
}

/// One log line for a scene's reach task.
std::string reachNote(const ReachTask& r, bool part_point, bool see_target) {
  std::string note =
      fmt::format("reach: {} hand to ({:.4f}, {:.4f}, {:.4f}) m within {:.4f} m", toString(r.hand),
                  r.xyz_W.x(), r.xyz_W.y(), r.xyz_W.z(), r.tolerance);
  if (r.has_approach) {
    note += fmt::format(", approach ({:.4f}, {:.4f}, {:.4f})", r.approach_W.x(), r.approach_W.y(),
                        r.approach_W.z());
  }
  if (!r.part.empty()) {
    note += fmt::format(", on part '{}'{}", r.part,
                        part_point ? " (the centre of its largest face seen from open space)" : "");
  }
  if (!see_target) note += "; no target: nothing need be seen";
  return note;
}

/// Reads one scene file; every check names the file and the JSON path of the offending field
/// (the strict reader is common/json_reader's).
class Loader : public json_reader::Reader {
 public:
  Loader(fs::path file, fs::path mesh_cache)
      : Reader(file.string(), raiseSceneError),
        file_(std::move(file)),
        mesh_cache_(std::move(mesh_cache)) {}

  template <int N>
  Eigen::Matrix<double, N, 1> vec(const json& v, const std::string& path) const {
    numbers(v, path, static_cast<std::size_t>(N));
    Eigen::Matrix<double, N, 1> out;
    for (int i = 0; i < N; ++i) out[i] = v[static_cast<std::size_t>(i)].get<double>();
    return out;
  }

  // ---- Sections ----

  Eigen::Isometry3d pose(const json& v, const std::string& path) const {
    requireObject(v, path);
    allowKeys(v, path, {"xyz", "rpy_deg"});
    Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
    Eigen::Vector3d rpy = Eigen::Vector3d::Zero();
    if (const json* p = optional(v, "xyz")) xyz = vec<3>(*p, child(path, "xyz"));
    if (const json* r = optional(v, "rpy_deg"))
      rpy = vec<3>(*r, child(path, "rpy_deg")) * kDegToRad;
    // URDF: R = Rz(yaw) Ry(pitch) Rx(roll), rpy = (roll, pitch, yaw).
    Eigen::Isometry3d X_WO = Eigen::Isometry3d::Identity();
    X_WO.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                     Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                     Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                        .toRotationMatrix();
    X_WO.translation() = xyz;
    return X_WO;
  }

  /// One obstacle, or one per part for a STEP file or a mesh file with several bodies.
  std::vector<Obstacle> obstaclesOf(const json& v, const std::string& path, std::size_t index) {
    requireObject(v, path);
    allowKeys(v, path,
              {"name", "mesh", "box", "cylinder", "sphere", "scale", "pose", "linear_deflection",
               "angular_deflection_deg", "parts", "reader_time_limit_s", "solid"});
    Obstacle ob;
    const bool named = optional(v, "name") != nullptr;
    ob.name = named ? string(v["name"], child(path, "name")) : fmt::format("obstacle_{}", index);
    if (ob.name.empty()) fail(child(path, "name"), "name is empty");
    if (ob.name.size() > kMaxObstacleNameBytes) {
      fail(child(path, "name"),
           fmt::format("name is longer than {} bytes ({})", kMaxObstacleNameBytes, ob.name.size()));
    }

    std::vector<std::string> kinds;
    for (const char* k : {"mesh", "box", "cylinder", "sphere"}) {
      if (v.contains(k)) kinds.emplace_back(k);
    }
    if (kinds.empty()) {
      fail(path, "no geometry: give exactly one of mesh, box, cylinder, sphere");
    }
    if (kinds.size() > 1) {
      fail(path, fmt::format("both '{}' and '{}' given: give exactly one of mesh, box, cylinder, "
                             "sphere",
                             kinds[0], kinds[1]));
    }
    ob.kind = kinds[0];
    const std::string gpath = child(path, ob.kind);
    const json& g = v[ob.kind];

    if (v.contains("scale") && ob.kind != "mesh") {
      fail(child(path, "scale"), "'scale' applies to mesh obstacles only");
    }
    const Eigen::Isometry3d X_WO =
        v.contains("pose") ? pose(v["pose"], child(path, "pose")) : Eigen::Isometry3d::Identity();

    fs::path mesh_path;
    if (ob.kind == "mesh") {
      const std::string rel = string(g, gpath);
      if (rel.empty()) fail(gpath, "mesh path is empty");
      mesh_path = rel;
      if (mesh_path.is_relative()) mesh_path = file_.parent_path() / mesh_path;
    }
    const bool step = ob.kind == "mesh" && cad::isStepPath(mesh_path);
    for (const char* k : {"linear_deflection", "angular_deflection_deg", "reader_time_limit_s"}) {
      if (v.contains(k) && !step) {
        fail(child(path, k), fmt::format("'{}' applies to STEP meshes (.step, .stp) only", k));
      }
    }
    if (v.contains("parts") && ob.kind != "mesh") {
      fail(child(path, "parts"), "'parts' applies to mesh obstacles only");
    }
    const std::string prefix = named ? ob.name + "/" : "";
    if (step) return stepParts(v, path, gpath, mesh_path, prefix, X_WO);
    if (ob.kind == "mesh") return meshParts(v, path, gpath, mesh_path, ob.name, prefix, X_WO);

    mesh::TriMesh mesh_O;
    if (ob.kind == "box") {
      const Eigen::Vector3d size = vec<3>(g, gpath);
      for (int i = 0; i < 3; ++i) {
        if (!(size[i] > 0.0)) fail(element(gpath, i), fmt::format("must be > 0, got {}", size[i]));
      }
      mesh_O = mesh::makeBox(size);
    } else if (ob.kind == "cylinder") {
      requireObject(g, gpath);
      allowKeys(g, gpath, {"radius", "length"});
      const double radius = positive(required(g, "radius", gpath), child(gpath, "radius"));
      const double length = positive(required(g, "length", gpath), child(gpath, "length"));
      mesh_O = mesh::makeCylinder(radius, length, kCylinderSegments);
    } else {  // sphere
      requireObject(g, gpath);
      allowKeys(g, gpath, {"radius"});
      const double radius = positive(required(g, "radius", gpath), child(gpath, "radius"));
      mesh_O = mesh::makeSphere(radius, kSphereSubdivisions);
    }
    ob.mesh_W = mesh::transformed(mesh_O, X_WO);
    return {std::move(ob)};
  }

  /// Patterns of parts.keep or parts.drop; each must match some part (a typo must not pass).
  std::vector<std::string> patterns(const json& parts, const char* key, const std::string& ppath,
                                    const std::vector<mesh::MeshPart>& all) const {
    std::vector<std::string> out;
    const json* list = optional(parts, key);
    if (!list) return out;
    const std::string lp = child(ppath, key);
    array(*list, lp);
    if (list->empty()) fail(lp, "empty list (leave the key out instead)");
    for (std::size_t i = 0; i < list->size(); ++i) {
      const std::string pat = string((*list)[i], element(lp, i));
      if (pat.empty()) fail(element(lp, i), "pattern is empty");
      bool any = false;
      for (const auto& p : all) any = any || partMatches(pat, p);
      if (!any) {
        std::string names;
        for (std::size_t k = 0; k < all.size() && k < kListedParts; ++k) {
          names += (k ? ", " : "") + all[k].name;
        }
        if (all.size() > kListedParts) names += fmt::format(", ... ({} parts)", all.size());
        fail(element(lp, i), fmt::format("pattern '{}' matches no part (parts: {})", pat, names));
      }
      out.push_back(pat);
    }
    return out;
  }

  /// A glob (fnmatch: *, ?, [..]; '*' also crosses '/') against the part's name or its full path.
  static bool partMatches(const std::string& pattern, const mesh::MeshPart& p) {
    return fnmatch(pattern.c_str(), p.name.c_str(), 0) == 0 ||
           fnmatch(pattern.c_str(), p.path.c_str(), 0) == 0;
  }

  std::vector<Obstacle> stepParts(const json& v, const std::string& path, const std::string& gpath,
                                  const fs::path& file, const std::string& prefix,
                                  const Eigen::Isometry3d& X_WO) {
    const double scale = v.contains("scale") ? positive(v["scale"], child(path, "scale")) : 1.0;
    cad::StepOptions opt;
    // Deflections are given in the scene (after `scale`); the tessellation sees the file's metres.
    const double lin = v.contains("linear_deflection")
                           ? inRange(v["linear_deflection"], child(path, "linear_deflection"),
                                     kMinLinearDeflection, kMaxLinearDeflection, "m")
                           : cad::kDefaultLinearDeflection;
    opt.linear_deflection = lin / scale;
    opt.angular_deflection =
        v.contains("angular_deflection_deg")
            ? inRange(v["angular_deflection_deg"], child(path, "angular_deflection_deg"),
                      kMinAngularDeflectionDeg, kMaxAngularDeflectionDeg, "deg") *
                  kDegToRad
            : cad::kDefaultAngularDeflection;
    // A file that makes OCCT loop is stopped there (cad::loadStep); none by default, since a
    // large assembly can take minutes and the cache makes the next loads fast.
    if (v.contains("reader_time_limit_s")) {
      opt.time_limit_s = inRange(v["reader_time_limit_s"], child(path, "reader_time_limit_s"), 0.0,
                                 cad::kMaxTimeLimit, "s");
    }
    if (const char* c = std::getenv("MKP_STEP_CACHE"); c != nullptr && std::string(c) == "0") {
      opt.use_cache = false;
    }
    cad::StepModel model;
    try {
      model = cad::loadStep(file, opt);
    } catch (const cad::StepError& e) {
      fail(gpath, e.what());
    }

    std::vector<mesh::MeshPart> parts;
    parts.reserve(model.parts.size());
    for (auto& part : model.parts) {
      for (auto& p : part.mesh_F.vertices) p *= scale;
      parts.push_back({std::move(part.name), std::move(part.path), std::move(part.mesh_F)});
    }
    std::size_t triangles = 0;
    std::vector<Obstacle> out = partObstacles(v, path, parts, "step", prefix, X_WO, triangles);
    notes_.push_back(fmt::format(
        "{}: {} of {} parts, {} triangles, {} in {:.3f} s{}", file.string(), out.size(),
        parts.size(), triangles, model.info.cache_hit ? "from the cache" : "read and tessellated",
        model.info.seconds,
        model.info.cache_note.empty() ? "" : " (" + model.info.cache_note + ")"));
    return out;
  }

  /// The bodies of a mesh file (mesh::loadMeshParts). A file of one body gives the one obstacle
  /// it gave before bodies were told apart (the obstacle's own name); several are named as STEP
  /// parts are.
  std::vector<Obstacle> meshParts(const json& v, const std::string& path, const std::string& gpath,
                                  const fs::path& file, const std::string& name,
                                  const std::string& prefix, const Eigen::Isometry3d& X_WO) {
    const double scale = v.contains("scale") ? positive(v["scale"], child(path, "scale")) : 1.0;
    std::vector<mesh_cache::LoadedPart> loaded;
    mesh_cache::LoadInfo info;
    try {
      loaded = mesh_cache::loadParts(file, scale, mesh_cache_, &info);
    } catch (const mesh::MeshError& e) {
      fail(gpath, e.what());
    }
    if (!info.note.empty()) notes_.push_back(info.note);
    std::vector<mesh::MeshPart> parts;
    parts.reserve(loaded.size());
    for (auto& l : loaded) parts.push_back(std::move(l.part));
    std::size_t triangles = 0;
    std::vector<std::size_t> kept;
    std::vector<Obstacle> out =
        partObstacles(v, path, parts, "mesh", prefix, X_WO, triangles, &kept);
    // The classification came with the bodies (made in the file's frame, so a cached one is the
    // same): kept unless the scene overrides it.
    for (std::size_t k = 0; k < out.size(); ++k) {
      mesh_cache::LoadedPart& l = loaded[kept[k]];
      out[k].shell_kind = l.shell_kind;
      out[k].shells = std::move(l.shells);
      out[k].bounds_solid = std::move(l.bounds_solid);
    }
    if (parts.size() == 1) {
      out[0].name = name;
    } else {
      notes_.push_back(fmt::format("{}: {} of {} parts, {} triangles", file.string(), out.size(),
                                   parts.size(), triangles));
    }
    if (info.cache_hit || triangles >= mesh_cache::kMinCachedTriangles) {
      notes_.push_back(fmt::format("{}: {} triangles {} in {:.2f} s", file.string(), triangles,
                                   info.cache_hit ? "from the mesh cache" : "read and classified",
                                   info.seconds));
    }
    return out;
  }

  /// One obstacle per part of a STEP or mesh file that the obstacle's `parts` filter keeps (every
  /// part without one), named "<prefix><part name>", posed by X_WO; adds their triangles to
  /// `triangles`, and the index of each kept part to `kept` when given. A filter that leaves
  /// nothing is an error.
  std::vector<Obstacle> partObstacles(const json& v, const std::string& path,
                                      const std::vector<mesh::MeshPart>& parts, const char* kind,
                                      const std::string& prefix, const Eigen::Isometry3d& X_WO,
                                      std::size_t& triangles,
                                      std::vector<std::size_t>* kept = nullptr) const {
    std::vector<std::string> keep, drop;
    if (const json* filter = optional(v, "parts")) {
      const std::string ppath = child(path, "parts");
      requireObject(*filter, ppath);
      allowKeys(*filter, ppath, {"keep", "drop"});
      keep = patterns(*filter, "keep", ppath, parts);
      drop = patterns(*filter, "drop", ppath, parts);
    }
    std::vector<Obstacle> out;
    for (std::size_t index = 0; index < parts.size(); ++index) {
      const mesh::MeshPart& part = parts[index];
      auto any = [&](const std::vector<std::string>& pats) {
        return std::any_of(pats.begin(), pats.end(),
                           [&](const std::string& p) { return partMatches(p, part); });
      };
      if ((!keep.empty() && !any(keep)) || any(drop)) continue;
      Obstacle ob;
      ob.name = fitName(prefix + part.name);
      ob.kind = kind;
      ob.mesh_W = mesh::transformed(part.mesh, X_WO);
      triangles += ob.mesh_W.triangles.size();
      out.push_back(std::move(ob));
      if (kept) kept->push_back(index);
    }
    if (out.empty()) fail(child(path, "parts"), "every part is left out");
    return out;
  }

  std::size_t targetPart(const std::string& name, const std::vector<Obstacle>& obstacles) const {
    return namedPart(*this, name, obstacles, "target.part");
  }

  /// One log line per obstacle taken as a surface or a hollow (or classified by the scene's
  /// override); past kListedParts of one scene entry, one line for the rest.
  void noteShells(const std::vector<const Obstacle*>& obstacles, const std::string& path) {
    for (std::size_t k = 0; k < obstacles.size() && k < kListedParts; ++k) {
      const Obstacle& ob = *obstacles[k];
      notes_.push_back(fmt::format("obstacle '{}': {}{}", ob.name, ob.shells,
                                   ob.shell_kind == mesh::ShellKind::kSolid
                                       ? ""
                                       : " (only a crossing collides, nothing lies inside it)"));
    }
    if (obstacles.size() > kListedParts) {
      notes_.push_back(fmt::format("{}: {} more obstacles taken as surfaces or hollows", path,
                                   obstacles.size() - kListedParts));
    }
  }

  ConeParams cone(const json* v, const std::string& path) const {
    double min_deg = kDefaultConeMinDeg, max_deg = kDefaultConeMaxDeg;
    ConeParams c;
    if (v) {
      requireObject(*v, path);
      allowKeys(*v, path, {"min_deg", "max_deg", "facets"});
      if (const json* x = optional(*v, "min_deg")) {
        min_deg = number(*x, child(path, "min_deg"));
        if (!(min_deg > 0.0 && min_deg < 90.0)) {
          fail(child(path, "min_deg"), fmt::format("must be in (0, 90) deg, got {}", min_deg));
        }
      }
      if (const json* x = optional(*v, "max_deg")) {
        max_deg = number(*x, child(path, "max_deg"));
        if (!(max_deg > 0.0 && max_deg < 90.0)) {
          fail(child(path, "max_deg"), fmt::format("must be in (0, 90) deg, got {}", max_deg));
        }
      }
      if (min_deg > max_deg) {
        fail(child(path, "min_deg"), fmt::format("min_deg {} > max_deg {}", min_deg, max_deg));
      }
      if (const json* x = optional(*v, "facets")) {
        c.facets = static_cast<int>(integer(*x, child(path, "facets"), 3, kMaxConeFacets));
      }
    }
    c.min_rad = min_deg * kDegToRad;
    c.max_rad = max_deg * kDegToRad;
    return c;
  }

  Deltas deltas(const json* v, const std::string& path) const {
    Deltas d;
    if (v) {
      requireObject(*v, path);
      allowKeys(*v, path, {"pos", "or_deg", "auto_max"});
      if (const json* x = optional(*v, "pos")) d.pos = positive(*x, child(path, "pos"));
      if (const json* x = optional(*v, "or_deg")) {
        d.or_rad = positive(*x, child(path, "or_deg")) * kDegToRad;
      }
      if (const json* x = optional(*v, "auto_max")) {
        d.auto_max = number(*x, child(path, "auto_max"));
        if (!(d.auto_max >= 1 && d.auto_max <= kMaxDeltaAutoMax)) {
          fail(child(path, "auto_max"), fmt::format("must be in [1, {}] (1: a fixed pos), got {}",
                                                    kMaxDeltaAutoMax, d.auto_max));
        }
      }
    }
    return d;
  }

  /// The "target" object into scene's target fields.
  void readTarget(const json& target, Scene& scene) {
    requireObject(target, "target");
    allowKeys(target, "target", {"xyz", "radius", "part"});
    const json* part = optional(target, "part");
    std::optional<std::size_t> part_index;
    if (part) {
      part_index = targetPart(string(*part, "target.part"), scene.obstacles);
      scene.target_part = scene.obstacles[*part_index].name;
    }
    if (!part || optional(target, "xyz")) {
      scene.target_W = vec<3>(required(target, "xyz", "target"), "target.xyz");
    } else {
      const PartTarget t = targetOnPart(scene.obstacles, *part_index);
      if (!t.found) {
        fail("target.part", fmt::format("no face of part '{}' is seen from open space: give "
                                        "target.xyz",
                                        scene.target_part));
      }
      scene.target_W = t.p_W;
    }
    if (const json* r = optional(target, "radius")) {
      scene.target_radius = positive(*r, "target.radius");
    } else if (part_index) {
      scene.target_radius = partTargetRadius(scene.obstacles[*part_index]);
    }
    if (part_index) {
      notes_.push_back(fmt::format(
          "target on part '{}' at ({:.4f}, {:.4f}, {:.4f}) m{}, radius {:.4f} m{}",
          scene.target_part, scene.target_W.x(), scene.target_W.y(), scene.target_W.z(),
          optional(target, "xyz") ? "" : " (the centre of its largest face seen from open space)",
          scene.target_radius, optional(target, "radius") ? "" : " (from the part's size)"));
    }
  }

  Scene load() {
    const json root = parseFile(file_, "scene");
    requireObject(root, "");
    allowKeys(root, "",
              {"name", "description", "obstacles", "target", "reach", "manikin", "cone", "deltas",
               "waypoints", "task"});
    Scene scene;
    scene.source = file_;
    scene.name = optional(root, "name") ? string(root["name"], "name") : file_.stem().string();
    if (const json* d = optional(root, "description"))
      scene.description = string(*d, "description");

    const json& obstacles = array(required(root, "obstacles", ""), "obstacles");
    if (obstacles.empty()) fail("obstacles", "at least one obstacle is required");
    std::map<std::string, std::size_t> seen;
    for (std::size_t i = 0; i < obstacles.size(); ++i) {
      const std::string p = element("obstacles", i);
      std::vector<Obstacle> parts = obstaclesOf(obstacles[i], p, i);
      std::vector<const Obstacle*> not_solid;
      std::optional<bool> solid;
      if (const json* x = optional(obstacles[i], "solid")) solid = boolean(*x, child(p, "solid"));
      for (Obstacle& ob : parts) {
        const auto [it, inserted] = seen.emplace(ob.name, i);
        if (!inserted) {
          fail(child(p, "name"), fmt::format("duplicate obstacle name '{}' (also obstacles[{}])",
                                             ob.name, it->second));
        }
        ob.solid = solid;
        // A mesh file's bodies come classified (mesh_cache::loadParts); an override redoes it.
        if (solid || ob.bounds_solid.size() != ob.mesh_W.triangles.size()) classify(ob);
        if (ob.shell_kind != mesh::ShellKind::kSolid || ob.solid) not_solid.push_back(&ob);
      }
      noteShells(not_solid, p);
      for (Obstacle& ob : parts) scene.obstacles.push_back(std::move(ob));
    }

    // A target (to be seen), a reach (to be touched), or both: each given one must hold.
    const json* target_v = optional(root, "target");
    const json* reach_v = optional(root, "reach");
    if (!target_v && !reach_v) {
      fail("target", "missing required field: a scene needs a target or a reach");
    }
    scene.see_target = target_v != nullptr;
    if (target_v) readTarget(*target_v, scene);
    if (reach_v) {
      scene.reach = readReach(*this, *reach_v, "reach", scene.obstacles);
      // Code that needs a point of interest (bounds, attraction, the top view) gets the reach.
      if (!target_v) scene.target_W = scene.reach->xyz_W;
      notes_.push_back(reachNote(*scene.reach,
                                 !optional(*reach_v, "xyz") && optional(*reach_v, "part"),
                                 scene.see_target));
    }

    if (const json* m = optional(root, "manikin"))
      scene.manikin = readManikin(*this, *m, "manikin");
    scene.cone = cone(optional(root, "cone"), "cone");
    scene.deltas = deltas(optional(root, "deltas"), "deltas");

    if (const json* w = optional(root, "waypoints")) {
      array(*w, "waypoints");
      for (std::size_t i = 0; i < w->size(); ++i) {
        scene.waypoints.push_back(vec<2>((*w)[i], element("waypoints", i)));
      }
    }

    if (const json* t = optional(root, "task")) {
      requireObject(*t, "task");
      allowKeys(*t, "task", {"standing_distance", "viewing_distance"});
      if (const json* v = optional(*t, "viewing_distance")) {
        const std::string vp = "task.viewing_distance";
        requireObject(*v, vp);
        allowKeys(*v, vp, {"min", "max"});
        if (const json* x = optional(*v, "min")) scene.viewing_min = positive(*x, vp + ".min");
        if (const json* x = optional(*v, "max")) scene.viewing_max = positive(*x, vp + ".max");
        if (!(scene.viewing_min < scene.viewing_max)) {
          fail(vp, fmt::format("min must be below max, got min {} and max {}", scene.viewing_min,
                               scene.viewing_max));
        }
      }
      if (const json* s = optional(*t, "standing_distance")) {
        scene.standing_distance = number(*s, "task.standing_distance");
        if (scene.standing_distance < 0.0) {
          fail("task.standing_distance",
               fmt::format("must be >= 0, got {}", scene.standing_distance));
        }
      }
    }
    scene.notes = std::move(notes_);
    return scene;
  }

 private:
  fs::path file_;
  fs::path mesh_cache_;  // empty: none
  std::vector<std::string> notes_;
};

}  // namespace

ManikinParams readManikin(const json_reader::Reader& rd, const json_reader::json& v,
                          const std::string& path, ManikinParams base, bool named) {
  ManikinParams m = base;
  rd.requireObject(v, path);
  if (named) {
    rd.allowKeys(v, path, {"name", "stature", "start", "head_limits_deg"});
  } else {
    rd.allowKeys(v, path, {"stature", "start", "head_limits_deg"});
  }
  if (const json* s = json_reader::Reader::optional(v, "stature")) {
    m.stature = rd.inRange(*s, child(path, "stature"), kMinStature, kMaxStature, "m");
  }
  if (const json* s = json_reader::Reader::optional(v, "start")) {
    const std::string sp = child(path, "start");
    rd.object(*s, sp, {"x", "y", "theta_deg", "z"});
    m.start_x = rd.numberOr(*s, "x", sp, m.start_x);
    m.start_y = rd.numberOr(*s, "y", sp, m.start_y);
    if (const json* t = json_reader::Reader::optional(*s, "theta_deg"))
      m.start_theta = rd.number(*t, child(sp, "theta_deg")) * kDegToRad;
    m.start_z = rd.numberOr(*s, "z", sp, m.start_z);
  }
  if (const json* h = json_reader::Reader::optional(v, "head_limits_deg")) {
    const std::string hp = child(path, "head_limits_deg");
    rd.object(*h, hp, {"alpha", "beta", "theta"});
    HeadLimits& l = m.head_limits;
    headLimit(rd, *h, "alpha", hp, l.alpha_min, l.alpha_max);
    headLimit(rd, *h, "beta", hp, l.beta_min, l.beta_max);
    headLimit(rd, *h, "theta", hp, l.theta_min, l.theta_max);
  }
  return m;
}

Scene loadScene(const std::filesystem::path& path, const LoadOptions& options) {
  return Loader(path, options.mesh_cache ? *options.mesh_cache : mesh_cache::defaultDir()).load();
}

ReachTask readReach(const json_reader::Reader& rd, const json_reader::json& v,
                    const std::string& path, const std::vector<Obstacle>& obstacles) {
  using R = json_reader::Reader;
  rd.object(v, path, {"xyz", "hand", "tolerance", "approach", "part"});
  ReachTask task;
  const json* part = R::optional(v, "part");
  std::optional<std::size_t> part_index;
  if (part) {
    const std::string pp = child(path, "part");
    part_index = namedPart(rd, rd.string(*part, pp), obstacles, pp);
    task.part = obstacles[*part_index].name;
  }
  if (!part || R::optional(v, "xyz")) {
    task.xyz_W = vector3(rd, rd.required(v, "xyz", path), child(path, "xyz"));
  } else {
    const PartTarget t = targetOnPart(obstacles, *part_index);
    if (!t.found) {
      rd.fail(child(path, "part"),
              fmt::format("no face of part '{}' is seen from open space: give {}", task.part,
                          child(path, "xyz")));
    }
    task.xyz_W = t.p_W;
  }
  if (const json* h = R::optional(v, "hand")) {
    const std::string hp = child(path, "hand");
    const std::string text = rd.string(*h, hp);
    const std::optional<Hand> hand = handFromString(text);
    if (!hand)
      rd.fail(hp, fmt::format("expected \"left\", \"right\" or \"either\", got '{}'", text));
    task.hand = *hand;
  }
  if (const json* t = R::optional(v, "tolerance")) {
    task.tolerance = rd.inRange(*t, child(path, "tolerance"), 0.0, kMaxReachTolerance, "m",
                                /*lo_open=*/true);
  }
  if (const json* a = R::optional(v, "approach")) {
    const std::string ap = child(path, "approach");
    const Eigen::Vector3d d = vector3(rd, *a, ap);
    // stableNorm: neither [1e-200, 1e-200, 0] nor [1e308, 1e308, 0] may pass as zero or inf.
    const double n = d.stableNorm();
    if (!(n > 0.0)) rd.fail(ap, "must be a non-zero direction, got [0, 0, 0]");
    task.approach_W = d / n;
    if (!task.approach_W.allFinite()) rd.fail(ap, "cannot be normalised");
    task.has_approach = true;
  }
  return task;
}

}  // namespace mkp::scene
