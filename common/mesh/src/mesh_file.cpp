// Mesh file loading through assimp (kept out of the public header).

#include "mkp/mesh/mesh_file.hpp"

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <fmt/format.h>

#include <assimp/Importer.hpp>
#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "mkp/mesh/one_line.hpp"
#include "mkp/mesh/tri_mesh.hpp"

namespace mkp::mesh {
namespace {

using Index = std::uint32_t;

/// Triangles below this area (m^2, after scaling) are degenerate and dropped.
constexpr double kMinTriangleArea = 1e-12;

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& problem) {
  throw MeshError(fmt::format("{}: {}", path.string(), problem));
}

Eigen::Affine3d toEigen(const aiMatrix4x4& m) {
  Eigen::Matrix4d e;
  e << m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4, m.c1, m.c2, m.c3, m.c4, m.d1, m.d2, m.d3,
      m.d4;
  return Eigen::Affine3d(e);
}

/// Reads the file into `importer` and returns its scene; throws MeshError for a file that cannot
/// give any triangle.
const aiScene& readScene(const std::filesystem::path& path, double scale,
                         Assimp::Importer& importer) {
  if (!(std::isfinite(scale) && scale > 0.0)) {
    fail(path, fmt::format("scale must be positive and finite, got {}", scale));
  }
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) fail(path, "mesh file not found");
  if (!std::filesystem::is_regular_file(status)) fail(path, "not a regular file");
  if (std::filesystem::file_size(path, ec) == 0 || ec) fail(path, "mesh file is empty");

  // Points and lines are of no use for collisions; let assimp drop them.
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE,
                              aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  // Coordinates are taken as written (our world is z up); no Collada up-axis rotation.
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  // No aiProcess_JoinIdenticalVertices: the exact-position weld below joins the copies a facet
  // format keeps (and the classification welds within its tolerance), and on a 3 M-triangle glb
  // assimp's joining took 1.3 s and 880 MB of the import's 1.5 s and 1.1 GB.
  const aiScene* scene =
      importer.ReadFile(path.string(), aiProcess_Triangulate | aiProcess_SortByPType);
  if (scene == nullptr) {
    const std::string why = oneLine(importer.GetErrorString());
    // SortByPType removed every point/line mesh: the file holds no surface at all.
    if (why.find("No meshes remaining") != std::string::npos) {
      fail(path, "mesh file contains no triangles");
    }
    fail(path, fmt::format("cannot read mesh: {}", why));
  }
  if (scene->mRootNode == nullptr || scene->mNumMeshes == 0) {
    fail(path, "mesh file contains no triangles");
  }
  return *scene;
}

/// Exact-position welding across faces and sub-meshes: assimp keeps vertices apart when their
/// normals differ (every STL facet carries its own), which would leave a closed solid open. An
/// open-addressing table over the vertices' bits (a tree map spent a large file's load in cache
/// misses); vertices keep the order of their first use.
class VertexWelder {
 public:
  explicit VertexWelder(TriMesh& mesh) : mesh_(mesh) { slots_.assign(1024, kEmpty); }
  Index weld(const Eigen::Vector3d& q) {
    // + 0.0 makes -0 and +0 one position, as comparing them does.
    const Eigen::Vector3d p(q.x() + 0.0, q.y() + 0.0, q.z() + 0.0);
    const std::size_t mask = slots_.size() - 1;
    for (std::size_t i = hash(p) & mask;; i = (i + 1) & mask) {
      const Index v = slots_[i];
      if (v == kEmpty) {
        const auto added = static_cast<Index>(mesh_.vertices.size());
        mesh_.vertices.push_back(p);
        slots_[i] = added;
        if (2 * mesh_.vertices.size() > slots_.size()) grow();
        return added;
      }
      if (mesh_.vertices[v] == p) return v;
    }
  }

 private:
  static constexpr Index kEmpty = std::numeric_limits<Index>::max();
  // Each coordinate's bits go through a full 64-bit mix (splitmix64's finalizer): with a
  // multiply-only hash, grid coordinates (k / n) differed only in bits that never reached the
  // table's index, and the linear probes on a 300 k-triangle grid took 80 % of its load.
  static std::size_t hash(const Eigen::Vector3d& p) {
    std::uint64_t h = 0x9e3779b97f4a7c15ull;
    for (int k = 0; k < 3; ++k) {
      h ^= std::bit_cast<std::uint64_t>(p[k]);
      h = (h ^ (h >> 30)) * 0xbf58476d1ce4e5b9ull;
      h = (h ^ (h >> 27)) * 0x94d049bb133111ebull;
      h ^= h >> 31;
    }
    return static_cast<std::size_t>(h);
  }
  void grow() {
    std::vector<Index> old(slots_.size() * 2, kEmpty);
    old.swap(slots_);
    const std::size_t mask = slots_.size() - 1;
    for (Index v = 0; v < mesh_.vertices.size(); ++v) {
      std::size_t i = hash(mesh_.vertices[v]) & mask;
      while (slots_[i] != kEmpty) i = (i + 1) & mask;
      slots_[i] = v;
    }
  }
  TriMesh& mesh_;
  std::vector<Index> slots_;
};

struct Collected {
  TriMesh mesh;
  std::size_t triangle_faces = 0;  // triangles seen in the file, degenerate or not
  VertexWelder welder{mesh};       // refers to `mesh`: a Collected stays where it was made

  Collected() = default;
  Collected(const Collected&) = delete;
  Collected& operator=(const Collected&) = delete;
  Index weld(const Eigen::Vector3d& p) { return welder.weld(p); }
};

/// The triangles of one node's meshes, placed by X_WN (the node in the file's frame).
void collectNode(const aiScene& scene, const aiNode& node, const Eigen::Affine3d& X_WN,
                 double scale, Collected& out) {
  const bool mirrored = X_WN.linear().determinant() < 0.0;
  for (unsigned k = 0; k < node.mNumMeshes; ++k) {
    const aiMesh& m = *scene.mMeshes[node.mMeshes[k]];
    for (unsigned f = 0; f < m.mNumFaces; ++f) {
      const aiFace& face = m.mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines: not a surface
      ++out.triangle_faces;
      Eigen::Vector3d p[3];
      bool finite = true;
      for (int i = 0; i < 3; ++i) {
        const aiVector3D& v = m.mVertices[face.mIndices[i]];
        p[i] = scale * (X_WN * Eigen::Vector3d(v.x, v.y, v.z));
        finite = finite && p[i].allFinite();
      }
      const double area = 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).norm();
      if (!finite || !(area >= kMinTriangleArea)) continue;
      std::array<Index, 3> tri{};
      for (int i = 0; i < 3; ++i) tri[i] = out.weld(p[i]);
      if (tri[0] == tri[1] || tri[1] == tri[2] || tri[2] == tri[0]) continue;
      if (mirrored) std::swap(tri[1], tri[2]);
      out.mesh.triangles.push_back(tri);
    }
  }
}

void collect(const aiScene& scene, const aiNode& node, const Eigen::Affine3d& X_WParent,
             double scale, Collected& out) {
  const Eigen::Affine3d X_WN = X_WParent * toEigen(node.mTransformation);
  collectNode(scene, node, X_WN, scale, out);
  for (unsigned c = 0; c < node.mNumChildren; ++c) {
    collect(scene, *node.mChildren[c], X_WN, scale, out);
  }
}

void checkNotEmpty(const std::filesystem::path& path, std::size_t triangle_faces, bool any_left) {
  if (triangle_faces == 0) fail(path, "mesh file contains no triangles");
  if (!any_left) {
    fail(path, fmt::format("all {} triangles are degenerate (area < {} m^2 after scaling)",
                           triangle_faces, kMinTriangleArea));
  }
}

// ---- Bodies (loadMeshParts) ----

/// Nodes assimp's FBX importer adds to express pivots and geometric transforms
/// ("panel_$AssimpFbx$_Translation"): not bodies of their own, and not in the paths.
bool isFbxHelper(const aiNode& node) {
  return std::string_view(node.mName.C_Str()).find("_$AssimpFbx$_") != std::string_view::npos;
}

/// Length of the valid UTF-8 sequence at s[i] (RFC 3629: no overlong forms, no surrogates); 0
/// when there is none.
std::size_t utf8Length(std::string_view s, std::size_t i) {
  const auto at = [&](std::size_t k) { return static_cast<unsigned char>(s[i + k]); };
  const unsigned c = at(0);
  if (c < 0x80) return 1;
  std::size_t n = 0;
  unsigned lo = 0x80, hi = 0xBF;  // range of the second byte
  if (c >= 0xC2 && c <= 0xDF) {
    n = 2;
  } else if (c >= 0xE0 && c <= 0xEF) {
    n = 3;
    if (c == 0xE0) lo = 0xA0;
    if (c == 0xED) hi = 0x9F;
  } else if (c >= 0xF0 && c <= 0xF4) {
    n = 4;
    if (c == 0xF0) lo = 0x90;
    if (c == 0xF4) hi = 0x8F;
  } else {
    return 0;
  }
  if (i + n > s.size() || at(1) < lo || at(1) > hi) return 0;
  for (std::size_t k = 2; k < n; ++k) {
    if ((at(k) & 0xC0) != 0x80) return 0;
  }
  return n;
}

/// A node name as a path segment: valid UTF-8 (names end up in JSON), no '/' (the separator)
/// and no control characters, each replaced by '_'; "unnamed" when empty.
std::string segmentOf(const aiString& raw) {
  const std::string_view s(raw.C_Str(), raw.length);
  std::string out;
  for (std::size_t i = 0; i < s.size();) {
    const std::size_t n = utf8Length(s, i);
    const auto c = static_cast<unsigned char>(s[i]);
    if (n == 0 || (n == 1 && (c == '/' || c < 0x20 || c == 0x7F))) {
      out += '_';
      ++i;
    } else {
      out.append(s.substr(i, n));
      i += n;
    }
  }
  return out.empty() ? std::string("unnamed") : out;
}

/// A node of the file's tree with FBX helpers folded away: the meshes of its aiNode (and of
/// helpers directly under it) and its children.
struct TreeNode {
  std::string segment;
  std::vector<std::pair<const aiNode*, Eigen::Affine3d>> nodes;  // with X_WN
  std::size_t triangle_faces = 0;
  bool holds_body = false;  // triangles here or below
  std::vector<TreeNode> children;
};

std::size_t triangleFaces(const aiScene& scene, const aiNode& node) {
  std::size_t n = 0;
  for (unsigned k = 0; k < node.mNumMeshes; ++k) {
    const aiMesh& m = *scene.mMeshes[node.mMeshes[k]];
    for (unsigned f = 0; f < m.mNumFaces; ++f) n += m.mFaces[f].mNumIndices == 3 ? 1 : 0;
  }
  return n;
}

void gather(const aiScene& scene, const aiNode& node, const Eigen::Affine3d& X_WParent,
            TreeNode& into) {
  const Eigen::Affine3d X_WN = X_WParent * toEigen(node.mTransformation);
  if (const std::size_t n = triangleFaces(scene, node); n > 0) {
    into.nodes.emplace_back(&node, X_WN);
    into.triangle_faces += n;
  }
  for (unsigned c = 0; c < node.mNumChildren; ++c) {
    const aiNode& child = *node.mChildren[c];
    if (isFbxHelper(child)) {
      gather(scene, child, X_WN, into);
      continue;
    }
    TreeNode& t = into.children.emplace_back();
    t.segment = segmentOf(child.mName);
    gather(scene, child, X_WN, t);
  }
  into.holds_body = into.triangle_faces > 0;
  for (const TreeNode& t : into.children) into.holds_body = into.holds_body || t.holds_body;
}

struct Body {
  std::string segment, path;
  const TreeNode* node;
};

/// Bodies in file order, parents first; siblings of one name get _1, _2 ... (as STEP products).
void bodies(const TreeNode& t, const std::string& path, std::vector<Body>& out) {
  if (t.triangle_faces > 0) out.push_back({t.segment, path.empty() ? t.segment : path, &t});
  std::map<std::string, int> count, seen;
  for (const TreeNode& c : t.children) {
    if (c.holds_body) ++count[c.segment];
  }
  for (const TreeNode& c : t.children) {
    if (!c.holds_body) continue;
    std::string s = path.empty() ? std::string() : path + '/';
    s += count[c.segment] > 1 ? fmt::format("{}_{}", c.segment, ++seen[c.segment]) : c.segment;
    bodies(c, s, out);
  }
}

}  // namespace

TriMesh loadMeshFile(const std::filesystem::path& path, double scale) {
  Assimp::Importer importer;
  const aiScene& scene = readScene(path, scale, importer);
  Collected out;
  collect(scene, *scene.mRootNode, Eigen::Affine3d::Identity(), scale, out);
  checkNotEmpty(path, out.triangle_faces, !out.mesh.triangles.empty());
  return std::move(out.mesh);
}

std::vector<MeshPart> loadMeshParts(const std::filesystem::path& path, double scale) {
  Assimp::Importer importer;
  const aiScene& scene = readScene(path, scale, importer);
  // The root stands for the file (assimp names it after the file, "ROOT", "RootNode" ...): it
  // is no path segment, and names a body only when it holds triangles itself.
  TreeNode root;
  root.segment = segmentOf(scene.mRootNode->mName);
  gather(scene, *scene.mRootNode, Eigen::Affine3d::Identity(), root);
  std::vector<Body> found;
  bodies(root, "", found);

  struct Raw {
    std::string segment, path;
    TriMesh mesh;
  };
  std::vector<Raw> raw;
  std::size_t triangle_faces = 0;
  for (const Body& b : found) {
    // Welded per body: a body is a solid of its own, whatever touches it.
    Collected c;
    for (const auto& [node, X_WN] : b.node->nodes) collectNode(scene, *node, X_WN, scale, c);
    triangle_faces += c.triangle_faces;
    // A body of degenerate triangles only (a flat label, a marker) is left out, as degenerate
    // triangles among good ones are.
    if (!c.mesh.triangles.empty()) raw.push_back({b.segment, b.path, std::move(c.mesh)});
  }
  checkNotEmpty(path, triangle_faces, !raw.empty());

  // Short names where unique, paths otherwise; a last resort "#k" keeps names unique (as STEP).
  std::map<std::string, int> uses;
  for (const Raw& r : raw) ++uses[r.segment];
  std::set<std::string> taken;
  std::vector<MeshPart> parts;
  parts.reserve(raw.size());
  for (Raw& r : raw) {
    const std::string base = uses[r.segment] == 1 ? r.segment : r.path;
    std::string name = base;
    for (int k = 2; taken.contains(name); ++k) name = fmt::format("{}#{}", base, k);
    taken.insert(name);
    parts.push_back(MeshPart{std::move(name), std::move(r.path), std::move(r.mesh)});
  }
  return parts;
}

}  // namespace mkp::mesh
