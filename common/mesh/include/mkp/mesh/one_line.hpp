#pragma once
// One line of text from assimp's messages: the mesh file reader (mesh_file.cpp) and the glTF
// export (mkp::gltf_export) both report what assimp says, and assimp's importer and exporter
// messages sometimes span several lines or end in a newline.

#include <string>

namespace mkp::mesh {

/// `text` with every line break (LF, CR) turned into a space and the trailing spaces dropped.
inline std::string oneLine(std::string text) {
  for (char& c : text) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  while (!text.empty() && text.back() == ' ') text.pop_back();
  return text;
}

}  // namespace mkp::mesh
