#include "mkp/board_scene/board_scene.hpp"

#include <fmt/format.h>

#include <cstring>
#include <memory>
#include <optional>
#include <string>

#include "mkp/blackboard/sync.hpp"
#include "mkp/collision/environment_model.hpp"
#include "mkp/task/task_model.hpp"

namespace mkp::bb {

namespace {
constexpr std::uint8_t kMixedShells = 255;  // ObstacleRecord::shell_kind of mixed components
}  // namespace

// The scene library keeps obstacle names short enough for the record (with its terminator).
static_assert(sizeof(ObstacleRecord::name) > scene::kMaxObstacleNameBytes);

SceneImage sceneImage(const scene::Scene& s) {
  SceneImage image;
  StaticScene& out = image.params;
  copyName(out.name, s.name.c_str());
  copyName(out.source, s.source.string().c_str());
  copyName(out.target_part, s.target_part.c_str());
  out.stature = s.manikin.stature;
  out.start[0] = s.manikin.start_x;
  out.start[1] = s.manikin.start_y;
  out.start[2] = s.manikin.start_theta;
  out.start[3] = s.manikin.start_z;
  const auto& h = s.manikin.head_limits;
  const double limits[6] = {h.alpha_min, h.alpha_max, h.beta_min,
                            h.beta_max,  h.theta_min, h.theta_max};
  std::memcpy(out.head_limits, limits, sizeof(limits));
  out.cone_min = s.cone.min_rad;
  out.cone_max = s.cone.max_rad;
  out.cone_facets = static_cast<std::uint32_t>(s.cone.facets);
  out.standing_distance = s.standing_distance;
  out.viewing_min = s.viewing_min;
  out.viewing_max = s.viewing_max;

  image.obstacles.resize(s.obstacles.size());
  for (std::size_t i = 0; i < s.obstacles.size(); ++i) {
    const auto& o = s.obstacles[i];
    ObstacleRecord& r = image.obstacles[i];
    copyName(r.name, o.name.c_str());
    copyName(r.kind, o.kind.c_str());
    r.first_triangle = image.triangle_count;
    r.triangle_count = o.mesh_W.triangles.size();
    r.first_vertex = image.vertex_count;
    r.vertex_count = o.mesh_W.vertices.size();
    image.vertex_count += r.vertex_count;
    image.triangle_count += r.triangle_count;
    // An obstacle not classified yet (a scene built in code) is classified as the model's
    // inputs classify it (task::TaskModel::environmentInputs).
    std::optional<mesh::ShellKind> shell_kind = o.shell_kind;
    if (o.bounds_solid.size() != o.mesh_W.triangles.size())
      shell_kind = scene::shellsOf(o).overall();
    r.shell_kind = shell_kind ? static_cast<std::uint8_t>(*shell_kind) : kMixedShells;
    r.solid_override = !o.solid ? 0 : (*o.solid ? 1 : 2);
  }
  return image;
}

ModelImage modelImage(const scene::Scene& scene) {
  auto in = task::TaskModel::environmentInputs(scene);
  if (in.mesh_W.triangles.empty()) return {};
  auto build = std::make_shared<collision::ModelBuild>(
      std::move(in.mesh_W), std::move(in.obstacle_of_triangle), in.bounds_solid);
  ModelImage image;
  image.bytes = build->bytes();
  image.hash = build->geometryHash();
  image.write = [build](std::span<std::byte> out) { build->write(out); };
  return image;
}

scene::Scene sceneOf(const SceneView& view, const collision::CollisionEnvironment* meshes) {
  const StaticScene& p = view.params();
  scene::Scene s;
  s.name = std::string(fixedString(p.name));
  s.source = std::string(fixedString(p.source));
  s.target_part = std::string(fixedString(p.target_part));
  s.manikin.stature = p.stature;
  s.manikin.start_x = p.start[0];
  s.manikin.start_y = p.start[1];
  s.manikin.start_theta = p.start[2];
  s.manikin.start_z = p.start[3];
  const double* l = p.head_limits;
  s.manikin.head_limits = scene::HeadLimits{l[0], l[1], l[2], l[3], l[4], l[5]};
  s.cone.min_rad = p.cone_min;
  s.cone.max_rad = p.cone_max;
  s.cone.facets = static_cast<int>(p.cone_facets);
  s.standing_distance = p.standing_distance;
  s.viewing_min = p.viewing_min;
  s.viewing_max = p.viewing_max;
  if (meshes &&
      (meshes->triangleCount() != p.triangle_count || meshes->vertexCount() != p.vertex_count)) {
    throw BlackboardError(
        ErrorCode::kLayoutMismatch,
        fmt::format("the model has {} triangles and {} vertices, the scene {} and {}",
                    meshes->triangleCount(), meshes->vertexCount(), p.triangle_count,
                    p.vertex_count));
  }
  for (const auto& r : view.obstacles()) {
    if (r.first_vertex + r.vertex_count > p.vertex_count ||
        r.first_triangle + r.triangle_count > p.triangle_count) {
      throw BlackboardError(
          ErrorCode::kLayoutMismatch,
          fmt::format("obstacle '{}' lies outside the scene arrays", fixedString(r.name)));
    }
    scene::Obstacle o;
    o.name = std::string(fixedString(r.name));
    o.kind = std::string(fixedString(r.kind));
    if (r.shell_kind <= static_cast<std::uint8_t>(mesh::ShellKind::kHollow))
      o.shell_kind = static_cast<mesh::ShellKind>(r.shell_kind);
    if (r.solid_override != 0) o.solid = r.solid_override == 1;
    if (!meshes) {
      s.obstacles.push_back(std::move(o));
      continue;
    }
    o.mesh_W.vertices.reserve(r.vertex_count);
    for (std::uint64_t v = 0; v < r.vertex_count; ++v)
      o.mesh_W.vertices.push_back(meshes->vertex(r.first_vertex + v));
    o.mesh_W.triangles.reserve(r.triangle_count);
    const auto base = static_cast<std::uint32_t>(r.first_vertex);
    const auto index = static_cast<std::uint32_t>(s.obstacles.size());
    for (std::uint64_t t = 0; t < r.triangle_count; ++t) {
      const std::size_t at = r.first_triangle + t;
      const auto v = meshes->triangle(at);
      if (meshes->obstacleOfTriangle(at) != index || v[0] < base || v[1] < base || v[2] < base ||
          v[0] - base >= r.vertex_count || v[1] - base >= r.vertex_count ||
          v[2] - base >= r.vertex_count) {
        throw BlackboardError(ErrorCode::kLayoutMismatch,
                              fmt::format("obstacle '{}' has a triangle of the model outside it",
                                          fixedString(r.name)));
      }
      o.mesh_W.triangles.push_back({v[0] - base, v[1] - base, v[2] - base});
      o.bounds_solid.push_back(meshes->boundsSolid(at) ? 1 : 0);
    }
    s.obstacles.push_back(std::move(o));
  }
  return s;
}

std::shared_ptr<const collision::CollisionEnvironment> sessionEnvironment(
    const ClientBlackboard& board) {
  const StaticScene& params = board.sceneView().params();
  if (params.model_bytes == 0) return nullptr;
  auto segment = std::make_shared<Segment>(board.openModel());
  const std::span<const std::byte> bytes(static_cast<const std::byte*>(segment->data()),
                                         segment->size());
  try {
    auto env = std::make_shared<const collision::CollisionEnvironment>(
        collision::CollisionEnvironment::view(bytes, segment));
    if (env->geometryHash() != params.model_hash) {
      throw std::invalid_argument("it is the model of another scene");
    }
    return env;
  } catch (const std::invalid_argument& e) {
    throw BlackboardError(ErrorCode::kLayoutMismatch,
                          fmt::format("the collision model {}: {}", segment->where(), e.what()));
  }
}

}  // namespace mkp::bb
