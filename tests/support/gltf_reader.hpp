#pragma once
// Reads a glTF file back with assimp, as a DMU tool would, for the export's tests: every node with
// its parent, its global transform (the root's included) and its triangles' corners in glTF (y up)
// coordinates. Header-only; a test that includes it links assimp::assimp.

#include <assimp/material.h>
#include <assimp/scene.h>

#include <Eigen/Core>
#include <array>
#include <assimp/Importer.hpp>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace mkp::testing {

struct GltfNode {
  std::string name;
  std::string parent;  // "" for the root
  Eigen::Matrix4d global = Eigen::Matrix4d::Identity();
  std::size_t triangles = 0;
  std::vector<Eigen::Vector3d> corners;  // 3 per triangle, the global transform applied
  std::string material;                  // of its first mesh
  std::array<float, 4> color{};          // its base colour
  std::vector<std::string> children;
};

inline Eigen::Matrix4d fromAi(const aiMatrix4x4& m) {
  Eigen::Matrix4d e;
  e << m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4, m.c1, m.c2, m.c3, m.c4, m.d1, m.d2, m.d3,
      m.d4;
  return e;
}

inline void collectGltf(const aiScene& s, const aiNode& n, const std::string& parent,
                        const Eigen::Matrix4d& X_parent, std::vector<GltfNode>& out) {
  GltfNode g;
  g.name = n.mName.C_Str();
  g.parent = parent;
  g.global = X_parent * fromAi(n.mTransformation);
  for (unsigned i = 0; i < n.mNumMeshes; ++i) {
    const aiMesh& m = *s.mMeshes[n.mMeshes[i]];
    if (i == 0) {
      const aiMaterial& mat = *s.mMaterials[m.mMaterialIndex];
      aiString name;
      if (mat.Get(AI_MATKEY_NAME, name) == AI_SUCCESS) g.material = name.C_Str();
      aiColor4D c;
      if (mat.Get(AI_MATKEY_BASE_COLOR, c) == AI_SUCCESS) g.color = {c.r, c.g, c.b, c.a};
    }
    for (unsigned f = 0; f < m.mNumFaces; ++f) {
      if (m.mFaces[f].mNumIndices != 3) continue;
      ++g.triangles;
      for (unsigned k = 0; k < 3; ++k) {
        const aiVector3D& v = m.mVertices[m.mFaces[f].mIndices[k]];
        g.corners.push_back((g.global * Eigen::Vector4d(v.x, v.y, v.z, 1.0)).head<3>());
      }
    }
  }
  for (unsigned c = 0; c < n.mNumChildren; ++c) g.children.push_back(n.mChildren[c]->mName.C_Str());
  const Eigen::Matrix4d X = g.global;
  const std::string name = g.name;
  out.push_back(std::move(g));
  for (unsigned c = 0; c < n.mNumChildren; ++c) collectGltf(s, *n.mChildren[c], name, X, out);
}

/// Every node, parents before children. Throws std::runtime_error when assimp cannot read it.
inline std::vector<GltfNode> readGltf(const std::filesystem::path& file) {
  Assimp::Importer importer;
  const aiScene* s = importer.ReadFile(file.string(), 0);
  if (s == nullptr || s->mRootNode == nullptr)
    throw std::runtime_error(file.string() + ": " + importer.GetErrorString());
  std::vector<GltfNode> out;
  collectGltf(*s, *s->mRootNode, "", Eigen::Matrix4d::Identity(), out);
  return out;
}

/// The node called `name` under a parent called `parent` ("" any); nullptr when there is none.
inline const GltfNode* findGltfNode(const std::vector<GltfNode>& nodes, const std::string& name,
                                    const std::string& parent = "") {
  for (const auto& n : nodes) {
    if (n.name == name && (parent.empty() || n.parent == parent)) return &n;
  }
  return nullptr;
}

}  // namespace mkp::testing
