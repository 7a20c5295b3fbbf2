#pragma once
// One named, tessellated part of a STEP file: what loadStep returns (step_file.hpp) and what
// the tessellation cache stores. In its own header so that the cache needs nothing of the
// reader's.

#include <string>

#include "mkp/mesh/tri_mesh.hpp"

namespace mkp::cad {

struct StepPart {
  std::string name;      // unique in the file (see step_file.hpp)
  std::string path;      // always the full path from the root, e.g. "bay/rack_2/panel"
  std::string kind;      // "solid" or "shell"
  mesh::TriMesh mesh_F;  // metres, in the file's frame F (assembly placements applied)
};

}  // namespace mkp::cad
