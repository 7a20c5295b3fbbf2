#include "step_fixtures.hpp"

#include <BRepBuilderAPI_MakeEdge.hxx>
#include <BRepBuilderAPI_MakeFace.hxx>
#include <BRepBuilderAPI_MakePolygon.hxx>
#include <BRepPrimAPI_MakeBox.hxx>
#include <BRepPrimAPI_MakeCylinder.hxx>
#include <BRep_Builder.hxx>
#include <Interface_Static.hxx>
#include <Message.hxx>
#include <Message_Messenger.hxx>
#include <Message_PrinterOStream.hxx>
#include <STEPCAFControl_Writer.hxx>
#include <TCollection_ExtendedString.hxx>
#include <TDF_Label.hxx>
#include <TDataStd_Name.hxx>
#include <TDocStd_Document.hxx>
#include <TopoDS_Compound.hxx>
#include <TopoDS_Shell.hxx>
#include <XCAFApp_Application.hxx>
#include <XCAFDoc_DocumentTool.hxx>
#include <XCAFDoc_ShapeTool.hxx>
#include <fstream>
#include <gp_Ax2.hxx>
#include <gp_Pln.hxx>
#include <gp_Trsf.hxx>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace mkp::testing {

struct StepBuilder::Impl {
  Handle(XCAFApp_Application) app = XCAFApp_Application::GetApplication();
  Handle(TDocStd_Document) doc;
  Handle(XCAFDoc_ShapeTool) tool;
  std::vector<TDF_Label> labels;

  Impl() {
    Message::DefaultMessenger()->RemovePrinters(STANDARD_TYPE(Message_PrinterOStream));
    app->NewDocument("MDTV-XCAF", doc);
    tool = XCAFDoc_DocumentTool::ShapeTool(doc->Main());
  }
  ~Impl() {
    if (!doc.IsNull() && doc->IsOpened()) app->Close(doc);
  }
  Product add(const TopoDS_Shape& s, const std::string& name) {
    const TDF_Label l = tool->AddShape(s, false);
    TDataStd_Name::Set(l, TCollection_ExtendedString(name.c_str(), true));  // UTF-8
    labels.push_back(l);
    return static_cast<Product>(labels.size() - 1);
  }
};

StepBuilder::StepBuilder() : impl_(std::make_unique<Impl>()) {}
StepBuilder::~StepBuilder() = default;
StepBuilder::StepBuilder(StepBuilder&&) noexcept = default;
StepBuilder& StepBuilder::operator=(StepBuilder&&) noexcept = default;

StepBuilder::Product StepBuilder::box(const std::string& name, double sx, double sy, double sz) {
  return impl_->add(BRepPrimAPI_MakeBox(gp_Pnt(-sx / 2, -sy / 2, -sz / 2), sx, sy, sz).Shape(),
                    name);
}

StepBuilder::Product StepBuilder::cylinder(const std::string& name, double radius, double length) {
  const gp_Ax2 axis(gp_Pnt(0, 0, -length / 2), gp_Dir(0, 0, 1));
  return impl_->add(BRepPrimAPI_MakeCylinder(axis, radius, length).Shape(), name);
}

StepBuilder::Product StepBuilder::sheet(const std::string& name, double size) {
  const double h = size / 2;
  BRepBuilderAPI_MakePolygon poly(gp_Pnt(-h, -h, 0), gp_Pnt(h, -h, 0), gp_Pnt(h, h, 0),
                                  gp_Pnt(-h, h, 0), true);
  const TopoDS_Face face = BRepBuilderAPI_MakeFace(poly.Wire()).Face();
  TopoDS_Shell shell;
  BRep_Builder b;
  b.MakeShell(shell);
  b.Add(shell, face);
  return impl_->add(shell, name);
}

StepBuilder::Product StepBuilder::wire(const std::string& name, double length) {
  return impl_->add(BRepBuilderAPI_MakeEdge(gp_Pnt(0, 0, 0), gp_Pnt(length, 0, 0)).Edge(), name);
}

StepBuilder::Product StepBuilder::bowTie(const std::string& name, double size) {
  const double h = size / 2;
  BRepBuilderAPI_MakePolygon poly(gp_Pnt(-h, -h, 0), gp_Pnt(h, h, 0), gp_Pnt(h, -h, 0),
                                  gp_Pnt(-h, h, 0), true);
  const TopoDS_Face face =
      BRepBuilderAPI_MakeFace(gp_Pln(gp_Pnt(0, 0, 0), gp_Dir(0, 0, 1)), poly.Wire()).Face();
  TopoDS_Shell shell;
  BRep_Builder b;
  b.MakeShell(shell);
  b.Add(shell, face);
  return impl_->add(shell, name);
}

StepBuilder::Product StepBuilder::cubes(const std::string& name, int count, double size) {
  TopoDS_Compound c;
  BRep_Builder b;
  b.MakeCompound(c);
  for (int i = 0; i < count; ++i) {
    b.Add(c, BRepPrimAPI_MakeBox(gp_Pnt(2 * size * i, 0, 0), size, size, size).Shape());
  }
  return impl_->add(c, name);
}

StepBuilder::Product StepBuilder::assembly(const std::string& name) {
  const TDF_Label l = impl_->tool->NewShape();
  TDataStd_Name::Set(l, TCollection_ExtendedString(name.c_str(), true));
  impl_->labels.push_back(l);
  return static_cast<Product>(impl_->labels.size() - 1);
}

void StepBuilder::place(Product assembly, Product part, std::array<double, 3> xyz, double yaw_deg) {
  gp_Trsf rot, move;
  rot.SetRotation(gp_Ax1(gp_Pnt(0, 0, 0), gp_Dir(0, 0, 1)), yaw_deg * M_PI / 180.0);
  move.SetTranslation(gp_Vec(xyz[0], xyz[1], xyz[2]));
  impl_->tool->AddComponent(impl_->labels.at(static_cast<std::size_t>(assembly)),
                            impl_->labels.at(static_cast<std::size_t>(part)),
                            TopLoc_Location(move * rot));
}

void StepBuilder::write(const std::filesystem::path& file, const std::string& unit) {
  if (unit != "MM" && unit != "M") throw std::invalid_argument("StepBuilder: unit MM or M");
  impl_->tool->UpdateAssemblies();
  // OCCT 7.6's writer keeps process-wide unit state between writes (after a metre write, a
  // millimetre one comes out divided by 1000), so every file is written in its default unit,
  // millimetres, with the numbers as given, and a metre file gets its unit relabelled below.
  STEPCAFControl_Writer writer;
  writer.SetNameMode(true);
  Interface_Static::SetCVal("write.step.unit", "MM");
  if (!writer.Transfer(impl_->doc, STEPControl_AsIs)) {
    throw std::runtime_error("STEP writer: transfer failed for " + file.string());
  }
  if (writer.Write(file.string().c_str()) != IFSelect_RetDone) {
    throw std::runtime_error("STEP writer: cannot write " + file.string());
  }
  if (unit == "M") {
    std::ifstream in(file, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    std::string text = ss.str();
    const std::string mm = "SI_UNIT(.MILLI.,.METRE.)";
    std::size_t n = 0;
    for (auto at = text.find(mm); at != std::string::npos; at = text.find(mm, at)) {
      text.replace(at, mm.size(), "SI_UNIT($,.METRE.)");
      ++n;
    }
    if (n == 0) throw std::runtime_error("STEP writer: no millimetre unit in " + file.string());
    std::ofstream(file, std::ios::binary | std::ios::trunc) << text;
  }
}

void writeShelfRoom(const std::filesystem::path& file) {
  StepBuilder b;
  const auto room = b.assembly("shelf_room");
  const auto walls = b.assembly("walls");
  const auto shelf = b.box("shelf_unit", 900, 400, 1900);
  const auto gauge = b.box("gauge_panel", 400, 50, 400);
  const auto back = b.box("back_wall", 6000, 100, 2600);
  const auto side = b.box("side_wall", 5000, 100, 2600);  // turned 90 deg about z when placed
  b.place(room, shelf, {-200, 1600, 950});
  b.place(room, gauge, {0, 3375, 1450});
  b.place(walls, back, {0, 3450, 1300});
  b.place(walls, side, {-3000, 1000, 1300}, 90);
  b.place(walls, side, {3000, 1000, 1300}, 90);
  b.place(room, walls, {0, 0, 0});
  b.write(file, "MM");
}

void writeBay(const std::filesystem::path& file) {
  StepBuilder b;
  const auto bay = b.assembly("bay");
  const auto rack = b.assembly("rack");
  const auto panel = b.box("panel", 100, 200, 300);
  const auto pipe = b.cylinder("pipe", 50, 400);
  const auto plate = b.box("floor_plate", 2000, 3000, 20);
  b.place(rack, panel, {0, 0, 150});
  b.place(rack, pipe, {500, 0, 200});
  b.place(bay, rack, {0, 1000, 0});
  b.place(bay, rack, {0, 2000, 0});
  b.place(bay, plate, {0, 1500, -10});
  b.write(file, "MM");
}

void writeHangar(const std::filesystem::path& file, int racks) {
  StepBuilder b;
  const auto hangar = b.assembly("hangar");
  const auto frame = b.box("frame", 800, 600, 40);
  const auto panel = b.box("panel", 600, 40, 1200);
  const auto bolt = b.cylinder("bolt", 6, 30);
  for (int k = 0; k < racks; ++k) {
    // Each rack its own product, with its own pipe and drum (as a CAD export of distinct
    // equipment would be): every rack is tessellated, not one rack instanced.
    const auto rack = b.assembly("rack_" + std::to_string(k + 1));
    b.place(rack, frame, {0, 0, 20});
    b.place(rack, panel, {0, -280, 640});
    b.place(rack, b.cylinder("pipe", 50, 1200 + 30 * (k % 10)), {-300, 200, 790});
    b.place(rack, b.cylinder("drum", 250 + 10 * (k % 10), 600), {100, 50, 340});
    for (int j = 0; j < 4; ++j) {
      b.place(rack, bolt, {-350.0 + 700.0 * (j % 2), -250.0 + 500.0 * (j / 2), 55});
    }
    b.place(hangar, rack, {2000.0 * (k % 5), 2000.0 * (k / 5), 0});
  }
  b.write(file);
}

namespace {
std::string slurp(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
void spit(const std::filesystem::path& file, const std::string& text) {
  std::ofstream(file, std::ios::binary | std::ios::trunc) << text;
}
}  // namespace

void writeBadStep(BadStep kind, const std::filesystem::path& file) {
  switch (kind) {
    case BadStep::kNotStep:
      spit(file, "# an OBJ file\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
      return;
    case BadStep::kTruncated: {
      writeBay(file);
      const std::string text = slurp(file);
      spit(file, text.substr(0, text.size() / 2));
      return;
    }
    case BadStep::kNoSolid: {
      StepBuilder b;
      b.wire("guide_wire", 100);
      b.write(file);
      return;
    }
    case BadStep::kTessellationFails: {
      StepBuilder b;
      b.cylinder("drum", 50, 100);
      b.write(file);
      const std::regex radius(R"(CYLINDRICAL_SURFACE\('',#(\d+),[-0-9.E+]+\))");
      const std::string text = slurp(file);
      const std::string broken = std::regex_replace(text, radius, "CYLINDRICAL_SURFACE('',#$1,0.)");
      if (broken == text) throw std::runtime_error("no CYLINDRICAL_SURFACE in " + file.string());
      spit(file, broken);
      return;
    }
  }
}

const char* expectedProblem(BadStep kind) {
  switch (kind) {
    case BadStep::kNotStep:
      return "not a STEP file";
    case BadStep::kTruncated:
      return "truncated STEP file";
    case BadStep::kNoSolid:
      return "no solid or shell";
    case BadStep::kTessellationFails:
      return "tessellation failed for part 'drum'";
  }
  return "?";
}

}  // namespace mkp::testing
