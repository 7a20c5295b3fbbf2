// What a scene is, apart from its file: hands, reach objects written back, part names, and the
// solid/surface/hollow classification of obstacles (the agents' side; loading is scene_file.cpp).

#include "mkp/scene/scene.hpp"

#include <fnmatch.h>

#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace mkp::scene {

using json = nlohmann::json;

std::string_view toString(Hand hand) {
  switch (hand) {
    case Hand::kLeft:
      return "left";
    case Hand::kRight:
      return "right";
    case Hand::kEither:
      break;
  }
  return "either";
}

std::optional<Hand> handFromString(std::string_view text) {
  for (Hand h : {Hand::kEither, Hand::kLeft, Hand::kRight}) {
    if (text == toString(h)) return h;
  }
  return std::nullopt;
}

json_reader::json reachJson(const ReachTask& task) {
  json j = {{"xyz", {task.xyz_W.x(), task.xyz_W.y(), task.xyz_W.z()}},
            {"hand", std::string(toString(task.hand))},
            {"tolerance", task.tolerance}};
  if (task.has_approach) {
    j["approach"] = {task.approach_W.x(), task.approach_W.y(), task.approach_W.z()};
  }
  if (!task.part.empty()) j["part"] = task.part;
  return j;
}

std::vector<std::size_t> partsNamed(const std::vector<Obstacle>& obstacles,
                                    const std::string& name) {
  for (std::size_t i = 0; i < obstacles.size(); ++i)
    if (obstacles[i].name == name) return {i};
  std::vector<std::size_t> matched;
  for (std::size_t i = 0; i < obstacles.size(); ++i)
    if (fnmatch(name.c_str(), obstacles[i].name.c_str(), 0) == 0) matched.push_back(i);
  return matched;
}

mesh::ShellClassification shellsOf(const Obstacle& obstacle) {
  return obstacle.solid ? mesh::classifyShellsAs(obstacle.mesh_W, *obstacle.solid)
                        : mesh::classifyShells(obstacle.mesh_W);
}

void classify(Obstacle& obstacle) {
  mesh::ShellClassification c = shellsOf(obstacle);
  obstacle.shell_kind = c.overall();
  obstacle.shells = c.summary();
  obstacle.bounds_solid = std::move(c.bounds_solid);
}

}  // namespace mkp::scene
