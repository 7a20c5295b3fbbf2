// glTF 2.0 through assimp's exporters ("glb2", "gltf2"): the aiScene is built here, assimp only
// serialises it, so the node tree and the names are ours (see the header).

#include "mkp/gltf_export/gltf_export.hpp"

#include <assimp/material.h>
#include <assimp/scene.h>
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <assimp/Exporter.hpp>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <memory>
#include <optional>
#include <system_error>
#include <vector>

#include "mkp/mesh/one_line.hpp"
#include "mkp/mesh/tri_mesh.hpp"
#include "mkp/task/task_model.hpp"

namespace mkp::gltf_export {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void fail(const fs::path& file, const std::string& problem) {
  throw ExportError(fmt::format("cannot write the glTF file {}: {}", file.string(), problem));
}

aiMatrix4x4 toAi(const Eigen::Matrix4d& m) {
  const auto f = [&](int r, int c) { return static_cast<ai_real>(m(r, c)); };
  return aiMatrix4x4(f(0, 0), f(0, 1), f(0, 2), f(0, 3), f(1, 0), f(1, 1), f(1, 2), f(1, 3),
                     f(2, 0), f(2, 1), f(2, 2), f(2, 3), f(3, 0), f(3, 1), f(3, 2), f(3, 3));
}

enum Material : unsigned { kManikinMat = 0, kPartMat, kTargetMat, kConeMat, kReachMat, kMaterials };

aiMaterial* makeMaterial(const char* name, float r, float g, float b, float opacity,
                         bool two_sided) {
  auto* m = new aiMaterial();
  const aiString n(name);
  m->AddProperty(&n, AI_MATKEY_NAME);
  const aiColor4D c(r, g, b, 1.0F);
  // The glTF exporter takes baseColorFactor from the base colour, older readers the diffuse.
  m->AddProperty(&c, 1, AI_MATKEY_BASE_COLOR);
  m->AddProperty(&c, 1, AI_MATKEY_COLOR_DIFFUSE);
  // The exporter multiplies the colour's alpha by the opacity and sets alphaMode BLEND.
  if (opacity < 1.0F) m->AddProperty(&opacity, 1, AI_MATKEY_OPACITY);
  const float metallic = 0.0F, roughness = 0.8F;
  m->AddProperty(&metallic, 1, AI_MATKEY_METALLIC_FACTOR);
  m->AddProperty(&roughness, 1, AI_MATKEY_ROUGHNESS_FACTOR);
  // Parts from surface CAD (sheet metal, open shells) are seen from both sides in a mock-up.
  const int two = two_sided ? 1 : 0;
  m->AddProperty(&two, 1, AI_MATKEY_TWOSIDED);
  return m;
}

/// The scene under construction: aiScene owns (and frees) every mesh, material and node.
struct Builder {
  std::unique_ptr<aiScene> scene = std::make_unique<aiScene>();
  std::vector<aiMesh*> meshes;
  std::size_t nodes = 1, triangles = 0;

  ~Builder() {
    // Meshes not yet handed to the scene (an exception before finish()).
    if (scene->mMeshes == nullptr)
      for (aiMesh* m : meshes) delete m;
  }

  unsigned addMesh(const std::string& name, const mesh::TriMesh& tm, unsigned material) {
    auto* m = new aiMesh();
    meshes.push_back(m);
    m->mName = aiString(name);
    m->mMaterialIndex = material;
    m->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
    m->mNumVertices = static_cast<unsigned>(tm.vertices.size());
    m->mVertices = new aiVector3D[tm.vertices.size()];
    for (std::size_t i = 0; i < tm.vertices.size(); ++i) {
      const auto& v = tm.vertices[i];
      m->mVertices[i] = aiVector3D(static_cast<ai_real>(v.x()), static_cast<ai_real>(v.y()),
                                   static_cast<ai_real>(v.z()));
    }
    m->mNumFaces = static_cast<unsigned>(tm.triangles.size());
    m->mFaces = new aiFace[tm.triangles.size()];
    for (std::size_t i = 0; i < tm.triangles.size(); ++i) {
      aiFace& f = m->mFaces[i];
      f.mNumIndices = 3;
      f.mIndices = new unsigned[3];
      for (int k = 0; k < 3; ++k) f.mIndices[k] = tm.triangles[i][static_cast<std::size_t>(k)];
    }
    triangles += tm.triangles.size();
    return static_cast<unsigned>(meshes.size() - 1);
  }

  /// Room for `n` children, allocated once: aiNode::addChildren copies the array at every call,
  /// quadratic in a STEP mock-up's thousands of parts.
  static void reserveChildren(aiNode* node, std::size_t n) {
    node->mChildren = new aiNode*[n];
    node->mNumChildren = 0;
  }

  /// A child of `parent` (within its reserved room); with a mesh when `tm` has triangles (glTF
  /// forbids empty accessors). `children`: the room to reserve for the new node's own children.
  aiNode* addNode(aiNode* parent, const std::string& name, const Eigen::Matrix4d& X_PN,
                  std::size_t children, const mesh::TriMesh* tm = nullptr, unsigned material = 0) {
    auto* n = new aiNode(name);
    parent->mChildren[parent->mNumChildren++] = n;  // the parent owns it from here
    n->mParent = parent;
    n->mTransformation = toAi(X_PN);
    if (children > 0) reserveChildren(n, children);
    ++nodes;
    if (tm != nullptr && !tm->empty()) {
      n->mNumMeshes = 1;
      n->mMeshes = new unsigned[1];
      n->mMeshes[0] = addMesh(name, *tm, material);
    }
    return n;
  }

  void finish() {
    scene->mNumMeshes = static_cast<unsigned>(meshes.size());
    scene->mMeshes = new aiMesh*[meshes.size()];
    std::copy(meshes.begin(), meshes.end(), scene->mMeshes);
  }
};

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::uintmax_t sizeOr0(const fs::path& p) {
  std::error_code ec;
  const auto n = fs::file_size(p, ec);
  return ec ? 0 : n;
}

}  // namespace

Eigen::Matrix3d yUpFromZUp() {
  // Rx(-90 deg) written out: (x, y, z) -> (x, z, -y), exact (no cos(pi/2) = 6e-17 in the file).
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  return r;
}

Format formatOf(const fs::path& file) {
  const std::string ext = lower(file.extension().string());
  if (ext == ".glb") return Format::kGlb;
  if (ext == ".gltf") return Format::kGltf;
  fail(file, fmt::format("the name must end in .glb (binary) or .gltf (JSON and .bin), not '{}'",
                         file.extension().string()));
}

void checkWritable(const fs::path& file) {
  formatOf(file);
  const fs::path dir = file.has_parent_path() ? file.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) fail(file, fmt::format("no directory {}", dir.string()));
  if (fs::is_directory(file, ec)) fail(file, "it is a directory");
  // An existing file must be writable; a new one needs a writable directory.
  const fs::path probe = fs::exists(file, ec) ? file : dir;
  if (::access(probe.c_str(), W_OK) != 0) fail(file, std::strerror(errno));
}

Written writeGltf(const fs::path& file, const scene::Scene& sc, const Posture& p) {
  const Format format = formatOf(file);
  checkWritable(file);  // its reason beats assimp's "could not open output file"
  Builder b;
  aiScene& s = *b.scene;
  // Our meshes share vertices between triangles: say so, so that the exporter's enforced
  // JoinIdenticalVertices gets the verbose input it needs.
  s.mFlags |= AI_SCENE_FLAGS_NON_VERBOSE_FORMAT;
  s.mNumMaterials = kMaterials;
  s.mMaterials = new aiMaterial*[kMaterials];
  // Colours of the top view (common/report/topview.cpp), so both pictures read alike.
  s.mMaterials[kManikinMat] = makeMaterial("manikin", 1.0F, 0.50F, 0.055F, 1.0F, false);
  s.mMaterials[kPartMat] = makeMaterial("part", 0.53F, 0.53F, 0.53F, 1.0F, true);
  s.mMaterials[kTargetMat] = makeMaterial("target", 0.84F, 0.15F, 0.16F, 1.0F, false);
  s.mMaterials[kConeMat] = makeMaterial("vision_cone", 0.84F, 0.15F, 0.16F, 0.25F, true);
  s.mMaterials[kReachMat] =
      makeMaterial("reach", 0.88F, 0.25F, 0.98F, 1.0F, false);  // the viewer's

  s.mRootNode = new aiNode(sc.name.empty() ? std::string("scene") : sc.name);
  Eigen::Matrix4d root = Eigen::Matrix4d::Identity();
  root.topLeftCorner<3, 3>() = yUpFromZUp();
  s.mRootNode->mTransformation = toAi(root);
  const manikin::Manikin man(sc.manikin.stature);
  // The eye rides on the upper body: a stoop or a squat moves it, and the cone with it. A reach
  // alone asks no view: no gaze target, no cone.
  const std::optional<task::VisionCone> cone =
      p.see_target ? std::optional(task::makeVisionCone(
                         man.p_WE(p.pose, p.head, p.body), p.target_W, p.target_radius,
                         p.cone_half_angle, std::max(sc.cone.facets, 3)))
                   : std::nullopt;
  const bool has_cone = cone && cone->valid;
  Builder::reserveChildren(s.mRootNode,
                           2 + (p.see_target ? 1 : 0) + (has_cone ? 1 : 0) + (p.reach_W ? 1 : 0));

  const Eigen::Matrix4d I = Eigen::Matrix4d::Identity();
  aiNode* parts = b.addNode(s.mRootNode, kPartsNode, I, sc.obstacles.size());
  for (const auto& o : sc.obstacles) b.addNode(parts, o.name, I, 0, &o.mesh_W, kPartMat);

  const Eigen::Isometry3d X_WT = manikin::Manikin::X_WT(p.pose);
  aiNode* body = b.addNode(s.mRootNode, kManikinNode, X_WT.matrix(), man.members().size());
  for (std::size_t i = 0; i < man.members().size(); ++i) {
    const auto& m = man.members()[i];
    const Eigen::Isometry3d X_TM = X_WT.inverse() * man.X_WM(i, p.pose, p.head, p.body);
    b.addNode(body, m.name, X_TM.matrix(), 0, &m.mesh_M, kManikinMat);
  }

  if (p.see_target) {
    Eigen::Matrix4d X_WG = I;
    X_WG.topRightCorner<3, 1>() = p.target_W;
    const auto ball = mesh::makeSphere(std::max(p.target_radius, 1e-3), 2);
    b.addNode(s.mRootNode, kTargetNode, X_WG, 0, &ball, kTargetMat);
  }
  if (has_cone) b.addNode(s.mRootNode, kConeNode, I, 0, &cone->mesh_W, kConeMat);
  if (p.reach_W) {
    Eigen::Matrix4d X_WR = I;
    X_WR.topRightCorner<3, 1>() = *p.reach_W;
    const auto dot = mesh::makeSphere(std::max(p.reach_tolerance, 1e-3), 2);
    b.addNode(s.mRootNode, kReachNode, X_WR, 0, &dot, kReachMat);
  }
  b.finish();

  Assimp::Exporter exporter;
  const char* id = format == Format::kGlb ? "glb2" : "gltf2";
  // assimp's gltf2 writes the buffer beside the file, named after it.
  const fs::path bin = fs::path(file).replace_extension(".bin");
  if (exporter.Export(b.scene.get(), id, file.string()) != aiReturn_SUCCESS) {
    // What assimp left of its own output, never anything else (a directory of that name).
    std::error_code ec;
    if (fs::is_regular_file(file, ec)) fs::remove(file, ec);
    if (format == Format::kGltf && fs::is_regular_file(bin, ec)) fs::remove(bin, ec);
    const std::string why = mesh::oneLine(exporter.GetErrorString());
    fail(file, why.empty() ? std::string("assimp's exporter failed") : why);
  }
  Written w;
  w.nodes = b.nodes;
  w.triangles = b.triangles;
  w.bytes = sizeOr0(file) + (format == Format::kGltf ? sizeOr0(bin) : 0);
  if (sizeOr0(file) == 0) fail(file, "assimp wrote nothing");
  return w;
}

}  // namespace mkp::gltf_export
