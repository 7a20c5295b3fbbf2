// The reading proper, through OCCT: parse, refuse what would crash the transfer, transfer the
// assembly, name the parts and tessellate them (see step_file.hpp for the contract).

#include "step_tessellate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <map>
#include <mutex>
#include <unordered_map>
#include <unordered_set>

// OCCT
#include <BRepMesh_IncrementalMesh.hxx>
#include <BRep_Tool.hxx>
#include <IFSelect_WorkLibrary.hxx>
#include <Interface_Check.hxx>
#include <Interface_CheckIterator.hxx>
#include <Interface_EntityIterator.hxx>
#include <Interface_Graph.hxx>
#include <Interface_InterfaceModel.hxx>
#include <Message.hxx>
#include <Message_Messenger.hxx>
#include <Message_PrinterOStream.hxx>
#include <Poly_Triangulation.hxx>
#include <STEPCAFControl_Reader.hxx>
#include <Standard_Failure.hxx>
#include <StepShape_EdgeLoop.hxx>
#include <StepShape_OrientedClosedShell.hxx>
#include <StepShape_OrientedEdge.hxx>
#include <StepShape_OrientedFace.hxx>
#include <StepShape_OrientedOpenShell.hxx>
#include <StepShape_OrientedPath.hxx>
#include <TCollection_AsciiString.hxx>
#include <TCollection_ExtendedString.hxx>
#include <TDF_Label.hxx>
#include <TDF_LabelSequence.hxx>
#include <TDataStd_Name.hxx>
#include <TDocStd_Document.hxx>
#include <TopExp_Explorer.hxx>
#include <TopLoc_Location.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Face.hxx>
#include <TopoDS_Shape.hxx>
#include <XCAFApp_Application.hxx>
#include <XCAFDoc_DocumentTool.hxx>
#include <XCAFDoc_ShapeTool.hxx>
#include <XSControl_WorkSession.hxx>

#include "step_error_line.hpp"

namespace mkp::cad::detail {

namespace fs = std::filesystem;

namespace {

using Index = std::uint32_t;

/// Triangles below this area (m^2) are degenerate and dropped (as in mesh_file.cpp).
constexpr double kMinTriangleArea = 1e-12;
/// Vertices of neighbouring faces closer than this (m) are one vertex: BRepMesh gives each face
/// its own copy of the nodes on a shared edge.
constexpr double kWeldTolerance = 1e-7;

void silenceOcct() {
  static std::once_flag once;
  std::call_once(once, [] {
    // The reader reports statistics through the default messenger's console printer (stdout).
    Message::DefaultMessenger()->RemovePrinters(STANDARD_TYPE(Message_PrinterOStream));
  });
}

std::string nameOf(const TDF_Label& label) {
  Handle(TDataStd_Name) n;
  if (!label.FindAttribute(TDataStd_Name::GetID(), n)) return {};
  // UTF-16 to UTF-8 by hand: OCCT 7.6's own conversions do not give the same bytes in every
  // build (Latin-1 or UTF-8 seen for the same name).
  const TCollection_ExtendedString& w = n->Get();
  std::string s;
  for (int i = 1; i <= w.Length(); ++i) {
    std::uint32_t c = w.Value(i);
    if (c >= 0xD800 && c < 0xDC00 && i < w.Length()) {  // a surrogate pair
      const std::uint32_t lo = w.Value(i + 1);
      if (lo >= 0xDC00 && lo < 0xE000) {
        c = 0x10000 + ((c - 0xD800) << 10) + (lo - 0xDC00);
        ++i;
      }
    }
    if (c >= 0xD800 && c < 0xE000) c = '_';  // a lone surrogate
    if (c < 0x80) {
      s += static_cast<char>(c);
    } else if (c < 0x800) {
      s += static_cast<char>(0xC0 | (c >> 6));
      s += static_cast<char>(0x80 | (c & 0x3F));
    } else if (c < 0x10000) {
      s += static_cast<char>(0xE0 | (c >> 12));
      s += static_cast<char>(0x80 | ((c >> 6) & 0x3F));
      s += static_cast<char>(0x80 | (c & 0x3F));
    } else {
      s += static_cast<char>(0xF0 | (c >> 18));
      s += static_cast<char>(0x80 | ((c >> 12) & 0x3F));
      s += static_cast<char>(0x80 | ((c >> 6) & 0x3F));
      s += static_cast<char>(0x80 | (c & 0x3F));
    }
  }
  std::replace(s.begin(), s.end(), '/', '_');
  for (char& c : s) {
    if (std::iscntrl(static_cast<unsigned char>(c))) c = '_';
  }
  return s.empty() ? std::string("unnamed") : s;
}

/// A leaf occurrence of the assembly tree: its product shape and its placement in the file frame.
struct Leaf {
  std::vector<std::string> path;  // product names with sibling indices, root first
  std::string product;            // the leaf's product name
  TopoDS_Shape shape;             // the product shape (unplaced)
  TopLoc_Location X_FL;           // placement in the file frame
};

void collectLeaves(const Handle(XCAFDoc_ShapeTool) & tool, const TDF_Label& product,
                   std::vector<std::string> path, const TopLoc_Location& X_FP,
                   std::vector<Leaf>& out) {
  if (tool->IsAssembly(product)) {
    TDF_LabelSequence comps;
    tool->GetComponents(product, comps);
    // Siblings of one product get _1, _2 ... in the order of the file.
    std::map<std::string, int> count, seen;
    for (int i = 1; i <= comps.Length(); ++i) {
      TDF_Label ref;
      if (tool->GetReferredShape(comps(i), ref)) ++count[nameOf(ref)];
    }
    for (int i = 1; i <= comps.Length(); ++i) {
      TDF_Label ref;
      if (!tool->GetReferredShape(comps(i), ref)) continue;
      const std::string n = nameOf(ref);
      std::vector<std::string> child = path;
      child.push_back(count[n] > 1 ? fmt::format("{}_{}", n, ++seen[n]) : n);
      collectLeaves(tool, ref, std::move(child), X_FP * tool->GetLocation(comps(i)), out);
    }
    return;
  }
  Leaf leaf;
  leaf.path = std::move(path);
  leaf.product = nameOf(product);
  leaf.shape = tool->GetShape(product);
  leaf.X_FL = X_FP;
  if (!leaf.shape.IsNull()) out.push_back(std::move(leaf));
}

std::string joinPath(const std::vector<std::string>& path) {
  std::string s;
  for (const auto& p : path) s += (s.empty() ? "" : "/") + p;
  return s;
}

/// Vertex welding within a tolerance: a hash grid of cell = tolerance, 27 neighbours searched.
class Welder {
 public:
  explicit Welder(mesh::TriMesh& mesh) : mesh_(mesh) {}
  Index add(const Eigen::Vector3d& p) {
    const std::array<std::int64_t, 3> c = cell(p);
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = grid_.find(keyOf({c[0] + dx, c[1] + dy, c[2] + dz}));
          if (it == grid_.end()) continue;
          for (Index i : it->second) {
            if ((mesh_.vertices[i] - p).norm() <= kWeldTolerance) return i;
          }
        }
      }
    }
    const auto i = static_cast<Index>(mesh_.vertices.size());
    mesh_.vertices.push_back(p);
    grid_[keyOf(c)].push_back(i);
    return i;
  }

 private:
  static std::array<std::int64_t, 3> cell(const Eigen::Vector3d& p) {
    return {static_cast<std::int64_t>(std::floor(p.x() / kWeldTolerance)),
            static_cast<std::int64_t>(std::floor(p.y() / kWeldTolerance)),
            static_cast<std::int64_t>(std::floor(p.z() / kWeldTolerance))};
  }
  static std::uint64_t keyOf(const std::array<std::int64_t, 3>& c) {
    std::uint64_t h = 1469598103934665603ULL;
    for (auto v : c) h = (h ^ static_cast<std::uint64_t>(v)) * 1099511628211ULL;
    return h;
  }
  mesh::TriMesh& mesh_;
  std::unordered_map<std::uint64_t, std::vector<Index>> grid_;
};

struct FaceStats {
  int faces = 0, failed = 0;
};

/// Triangles of every face of `shape` (already placed), in metres.
mesh::TriMesh triangulate(const TopoDS_Shape& shape, double unit_m, FaceStats& stats) {
  mesh::TriMesh out;
  Welder weld(out);
  for (TopExp_Explorer ex(shape, TopAbs_FACE); ex.More(); ex.Next()) {
    const TopoDS_Face& face = TopoDS::Face(ex.Current());
    ++stats.faces;
    TopLoc_Location loc;
    const Handle(Poly_Triangulation) tri = BRep_Tool::Triangulation(face, loc);
    if (tri.IsNull() || tri->NbTriangles() == 0) {
      ++stats.failed;
      continue;
    }
    const gp_Trsf T = loc.Transformation();
    // Triangles follow the face's surface normal; a reversed face (or a mirroring placement)
    // points the other way.
    const bool flip = (face.Orientation() == TopAbs_REVERSED) != T.IsNegative();
    std::vector<Index> index(static_cast<std::size_t>(tri->NbNodes()) + 1, 0);
    std::vector<Eigen::Vector3d> p(index.size());
    for (int i = 1; i <= tri->NbNodes(); ++i) {
      const gp_Pnt q = tri->Node(i).Transformed(T);
      p[static_cast<std::size_t>(i)] = unit_m * Eigen::Vector3d(q.X(), q.Y(), q.Z());
    }
    std::vector<bool> welded(index.size(), false);
    auto vertex = [&](int i) {
      const auto k = static_cast<std::size_t>(i);
      if (!welded[k]) {
        index[k] = weld.add(p[k]);
        welded[k] = true;
      }
      return index[k];
    };
    for (int t = 1; t <= tri->NbTriangles(); ++t) {
      int n1 = 0, n2 = 0, n3 = 0;
      tri->Triangle(t).Get(n1, n2, n3);
      if (flip) std::swap(n2, n3);
      const auto& a = p[static_cast<std::size_t>(n1)];
      const auto& b = p[static_cast<std::size_t>(n2)];
      const auto& c = p[static_cast<std::size_t>(n3)];
      if (!(0.5 * (b - a).cross(c - a).norm() >= kMinTriangleArea)) continue;
      const std::array<Index, 3> tr{vertex(n1), vertex(n2), vertex(n3)};
      if (tr[0] == tr[1] || tr[1] == tr[2] || tr[2] == tr[0]) continue;
      out.triangles.push_back(tr);
    }
  }
  return out;
}

/// Solids, then shells that belong to no solid, of one placed leaf shape.
std::vector<std::pair<std::string, TopoDS_Shape>> piecesOf(const TopoDS_Shape& shape) {
  std::vector<std::pair<std::string, TopoDS_Shape>> out;
  for (TopExp_Explorer ex(shape, TopAbs_SOLID); ex.More(); ex.Next()) {
    out.emplace_back("solid", ex.Current());
  }
  for (TopExp_Explorer ex(shape, TopAbs_SHELL, TopAbs_SOLID); ex.More(); ex.Next()) {
    out.emplace_back("shell", ex.Current());
  }
  return out;
}

/// The entity an ORIENTED_EDGE, _FACE, _CLOSED_SHELL, _OPEN_SHELL or _PATH stands for, with its
/// keyword; null for any other entity.
Handle(Standard_Transient)
    orientedElement(const Handle(Standard_Transient) & e, const char*& keyword) {
  if (const auto x = Handle(StepShape_OrientedEdge)::DownCast(e)) {
    keyword = "ORIENTED_EDGE";
    return x->EdgeElement();
  }
  if (const auto x = Handle(StepShape_OrientedFace)::DownCast(e)) {
    keyword = "ORIENTED_FACE";
    return x->FaceElement();
  }
  if (const auto x = Handle(StepShape_OrientedClosedShell)::DownCast(e)) {
    keyword = "ORIENTED_CLOSED_SHELL";
    return x->ClosedShellElement();
  }
  if (const auto x = Handle(StepShape_OrientedOpenShell)::DownCast(e)) {
    keyword = "ORIENTED_OPEN_SHELL";
    return x->OpenShellElement();
  }
  if (const auto x = Handle(StepShape_OrientedPath)::DownCast(e)) {
    keyword = "ORIENTED_PATH";
    return x->PathElement();
  }
  return {};
}

/// OCCT 7.6's accessors of an oriented entity (its vertices, bounds, faces) ask its element, by
/// recursion: an oriented entity that is, through other oriented ones, its own element overflows
/// the stack in OCCT's semantic check and in the transfer (StepShape_OrientedEdge::EdgeStart;
/// found by fuzz/fuzz_mesh.cpp). Such a cycle is refused first, naming it. Linear in the model:
/// each oriented entity is followed once; the others are only looked at.
void refuseOrientedCycles(const fs::path& file, const Handle(Interface_InterfaceModel) & model) {
  if (model.IsNull()) return;
  enum class Mark : std::uint8_t { none, on_path, done };
  std::unordered_map<const Standard_Transient*, Mark> mark;  // oriented entities only
  std::vector<Handle(Standard_Transient)> path;
  for (int i = 1; i <= model->NbEntities(); ++i) {
    path.clear();
    Handle(Standard_Transient) e = model->Value(i);
    const char* keyword = "";
    for (Handle(Standard_Transient) next; !(next = orientedElement(e, keyword)).IsNull();
         e = next) {
      Mark& m = mark[e.get()];
      if (m == Mark::done) break;
      if (m == Mark::on_path) {
        const auto start = std::find_if(path.begin(), path.end(),
                                        [&](const auto& p) { return p.get() == e.get(); });
        std::string through;
        for (auto it = std::next(start); it != path.end(); ++it) {
          through += model->StringLabel(*it)->ToCString() + std::string(", ");
        }
        through += model->StringLabel(e)->ToCString();
        fail(file, fmt::format("broken STEP file: {} = {} refers to itself through {}",
                               model->StringLabel(e)->ToCString(), keyword, through));
      }
      m = Mark::on_path;
      path.push_back(e);
    }
    for (const auto& p : path) mark[p.get()] = Mark::done;
  }
}

}  // namespace

CachedModel readAndTessellate(const fs::path& file, const StepOptions& opt) {
  silenceOcct();
  Handle(XCAFApp_Application) app = XCAFApp_Application::GetApplication();
  Handle(TDocStd_Document) doc;
  app->NewDocument("MDTV-XCAF", doc);
  struct Closer {
    Handle(XCAFApp_Application) app;
    Handle(TDocStd_Document) doc;
    ~Closer() {
      if (!doc.IsNull() && doc->IsOpened()) app->Close(doc);
    }
  } closer{app, doc};

  STEPCAFControl_Reader reader;
  reader.SetNameMode(true);
  reader.SetColorMode(false);
  reader.SetLayerMode(false);
  // What XSControl_Reader::ReadFile does (parse, set the model, which runs OCCT's semantic check,
  // init the transfer), with our cycle check between the parse and the semantic check: that
  // check already follows oriented entities by recursion.
  const Handle(XSControl_WorkSession) ws = reader.ChangeReader().WS();
  {
    Handle(Interface_InterfaceModel) parsed;
    int parse_status = 1;
    try {
      parse_status = ws->WorkLibrary()->ReadFile(file.string().c_str(), parsed, ws->Protocol());
    } catch (const Standard_Failure&) {
      parse_status = 1;
    }
    if (parse_status != 0) fail(file, "cannot parse the STEP file (syntax error)");
    if (parsed.IsNull() || parsed->NbEntities() == 0) fail(file, "STEP file holds no entities");
    refuseOrientedCycles(file, parsed);
    ws->SetModel(parsed);
    ws->SetLoadedFile(file.string().c_str());
    ws->InitTransferReader(4);
  }
  // OCCT 7.6 dereferences a null entity during the transfer when a referenced entity is broken
  // (a SIGSEGV in StepToGeom::MakeDirection; found by fuzz/fuzz_mesh.cpp). Its reader records
  // such entities as load fails: a file where a broken entity is used by another is refused
  // before the transfer. A broken entity nothing refers to is still skipped, as before.
  {
    const Interface_CheckIterator checks = ws->ModelCheckList(false);
    if (!checks.IsEmpty(true)) {
      const Interface_Graph& graph = ws->Graph();
      const Handle(Interface_InterfaceModel) model = ws->Model();
      int broken = 0;
      std::string first;
      for (checks.Start(); checks.More(); checks.Next()) {
        const Handle(Interface_Check)& c = checks.Value();
        if (c.IsNull() || c->NbFails() == 0) continue;
        const bool used = !c->HasEntity() || graph.Sharings(c->Entity()).NbEntities() > 0;
        if (!used) continue;
        if (++broken == 1) {
          const std::string label = c->HasEntity() && !model.IsNull()
                                        ? model->StringLabel(c->Entity())->ToCString()
                                        : std::string("(file)");
          first = fmt::format("{}: {}", label, c->CFail(1));
        }
      }
      if (broken > 0) {
        fail(file, fmt::format("broken STEP file: {} used entit{} with errors, first {}", broken,
                               broken == 1 ? "y" : "ies", first));
      }
    }
  }
  if (!reader.Transfer(doc)) fail(file, "cannot translate the STEP file into shapes");

  double unit_m = 0.001;  // OCCT's default working unit, when the document does not say
  double u = 0.0;
  if (XCAFDoc_DocumentTool::GetLengthUnit(doc, u) && u > 0.0) unit_m = u;

  const Handle(XCAFDoc_ShapeTool) tool = XCAFDoc_DocumentTool::ShapeTool(doc->Main());
  TDF_LabelSequence roots;
  tool->GetFreeShapes(roots);
  std::vector<Leaf> leaves;
  {
    std::map<std::string, int> count, seen;
    for (int i = 1; i <= roots.Length(); ++i) ++count[nameOf(roots(i))];
    for (int i = 1; i <= roots.Length(); ++i) {
      const std::string n = nameOf(roots(i));
      collectLeaves(tool, roots(i), {count[n] > 1 ? fmt::format("{}_{}", n, ++seen[n]) : n},
                    TopLoc_Location(), leaves);
    }
  }

  // Tessellate each product shape once: its instances share the faces' triangulations.
  // (The triangulations live on the shared faces, whatever the instance's placement.) A face the
  // mesher cannot triangulate is left without one: triangulate() counts those.
  const double lin = opt.linear_deflection / unit_m;
  std::unordered_set<const void*> meshed;
  for (const Leaf& leaf : leaves) {
    if (!meshed.insert(leaf.shape.TShape().get()).second) continue;
    BRepMesh_IncrementalMesh(leaf.shape, lin, false, opt.angular_deflection, false);
  }

  struct Raw {
    std::string product, path, kind;
    mesh::TriMesh mesh;
  };
  std::vector<Raw> raw;
  for (const Leaf& leaf : leaves) {
    const auto pieces = piecesOf(leaf.shape.Moved(leaf.X_FL));
    int si = 0, hi = 0;
    for (const auto& [kind, shape] : pieces) {
      std::string suffix;
      if (kind == "solid" && pieces.size() > 1) suffix = fmt::format("/solid_{}", ++si);
      if (kind == "shell" && pieces.size() > 1) suffix = fmt::format("/shell_{}", ++hi);
      FaceStats stats;
      Raw r{leaf.product + suffix, joinPath(leaf.path) + suffix, kind,
            triangulate(shape, unit_m, stats)};
      if (stats.failed > 0 || r.mesh.triangles.empty()) {
        fail(file, fmt::format("tessellation failed for part '{}': {} of {} faces got no triangles",
                               r.path, stats.failed > 0 ? stats.failed : stats.faces, stats.faces));
      }
      raw.push_back(std::move(r));
    }
  }
  if (raw.empty()) {
    int faces = 0;
    for (const Leaf& leaf : leaves) {
      for (TopExp_Explorer ex(leaf.shape, TopAbs_FACE); ex.More(); ex.Next()) ++faces;
    }
    fail(file, fmt::format("no solid or shell in the STEP file ({} shapes, {} loose faces)",
                           leaves.size(), faces));
  }

  // Short names where unique, paths otherwise; a last resort "#k" keeps names unique.
  std::map<std::string, int> uses;
  for (const Raw& r : raw) ++uses[r.product];
  CachedModel model;
  model.unit_m = unit_m;
  std::map<std::string, int> taken;
  for (Raw& r : raw) {
    std::string name = uses[r.product] == 1 ? r.product : r.path;
    if (taken[name]++ > 0) name = fmt::format("{}#{}", name, taken[name]);
    model.parts.push_back(
        StepPart{std::move(name), std::move(r.path), std::move(r.kind), std::move(r.mesh)});
  }
  return model;
}

}  // namespace mkp::cad::detail
