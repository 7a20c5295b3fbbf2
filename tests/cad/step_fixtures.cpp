#include "step_fixtures.hpp"

#include <BRepBuilderAPI_MakeEdge.hxx>
#include <BRepBuilderAPI_MakeFace.hxx>
#include <BRepBuilderAPI_MakePolygon.hxx>
#include <BRepCheck_Analyzer.hxx>
#include <BRepPrimAPI_MakeBox.hxx>
#include <BRepPrimAPI_MakeCylinder.hxx>
#include <BRepPrimAPI_MakePrism.hxx>
#include <BRepPrimAPI_MakeRevol.hxx>
#include <BRepPrimAPI_MakeTorus.hxx>
#include <BRepTools.hxx>
#include <BRep_Builder.hxx>
#include <Geom_CylindricalSurface.hxx>
#include <Interface_Static.hxx>
#include <Message.hxx>
#include <Message_Messenger.hxx>
#include <Message_PrinterOStream.hxx>
#include <Precision.hxx>
#include <STEPCAFControl_Writer.hxx>
#include <TCollection_ExtendedString.hxx>
#include <TDF_Label.hxx>
#include <TDataStd_Name.hxx>
#include <TDocStd_Document.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Compound.hxx>
#include <TopoDS_Shell.hxx>
#include <TopoDS_Wire.hxx>
#include <XCAFApp_Application.hxx>
#include <XCAFDoc_DocumentTool.hxx>
#include <XCAFDoc_ShapeTool.hxx>
#include <cmath>
#include <fstream>
#include <gp_Ax2.hxx>
#include <gp_Ax3.hxx>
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
  void place(Product assembly, Product part, const gp_Trsf& X) {
    tool->AddComponent(labels.at(static_cast<std::size_t>(assembly)),
                       labels.at(static_cast<std::size_t>(part)), TopLoc_Location(X));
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
  impl_->place(assembly, part, move * rot);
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

// writeLowerFuselage's section, in mm: the fuselage axis runs along x at z = kAxisZ; the skin's
// radius is kSkinR, so its underside is at z = 1950; the trap opening is centred on x = y = 0.
constexpr double kAxisZ = 3950, kSkinR = 2000, kHalfLength = 3000;
constexpr double kTrapHalfX = 300, kTrapHalfY = 250;
constexpr double kDeg = M_PI / 180.0;

gp_Ax1 fuselageAxis() { return {gp_Pnt(0, 0, kAxisZ), gp_Dir(1, 0, 0)}; }

/// The point at station x, radius r from the axis, angle u (rad) from the bottom towards +y.
gp_Pnt onSection(double x, double r, double u) {
  return {x, r * std::sin(u), kAxisZ - r * std::cos(u)};
}

TopoDS_Face polygonFace(const std::vector<gp_Pnt>& points) {
  BRepBuilderAPI_MakePolygon poly;
  for (const gp_Pnt& p : points) poly.Add(p);
  poly.Close();
  BRepBuilderAPI_MakeFace face(poly.Wire(), true);
  if (!face.IsDone()) throw std::runtime_error("lower_fuselage: a profile is not planar");
  return face.Face();
}

/// A section profile given as (x, r) points, revolved about the fuselage axis from u0 to u1 (deg).
TopoDS_Shape revolved(const std::vector<std::array<double, 2>>& xr, double u0_deg, double u1_deg) {
  std::vector<gp_Pnt> points;
  for (const auto& [x, r] : xr) points.push_back(onSection(x, r, u0_deg * kDeg));
  return BRepPrimAPI_MakeRevol(polygonFace(points), fuselageAxis(), (u1_deg - u0_deg) * kDeg)
      .Shape();
}

/// A profile in the plane x = 0, as (y, z) points, extruded along +x.
TopoDS_Shape prismX(const std::vector<std::array<double, 2>>& yz, double length) {
  std::vector<gp_Pnt> points;
  for (const auto& [y, z] : yz) points.emplace_back(0, y, z);
  return BRepPrimAPI_MakePrism(polygonFace(points), gp_Vec(length, 0, 0)).Shape();
}

/// A profile in the plane y = y0, as (x, z) points, extruded along +y.
TopoDS_Shape prismY(const std::vector<std::array<double, 2>>& xz, double y0, double length) {
  std::vector<gp_Pnt> points;
  for (const auto& [x, z] : xz) points.emplace_back(x, y0, z);
  return BRepPrimAPI_MakePrism(polygonFace(points), gp_Vec(0, length, 0)).Shape();
}

TopoDS_Shell shellOf(const TopoDS_Face& face) {
  TopoDS_Shell shell;
  BRep_Builder b;
  b.MakeShell(shell);
  b.Add(shell, face);
  return shell;
}

/// The skin: one face of the cylinder (+-80 deg about the bottom, the section's length) with the
/// trap opening as its inner wire. The opening is a rectangle of the surface's parameters, so its
/// edges are the cylinder's cuts by the planes x = +-300 and y = +-250.
TopoDS_Shell skinShell() {
  const Handle(Geom_CylindricalSurface) cyl = new Geom_CylindricalSurface(
      gp_Ax3(gp_Pnt(0, 0, kAxisZ), gp_Dir(1, 0, 0), gp_Dir(0, 0, -1)), kSkinR);
  const double u_skin = 80 * kDeg, u_trap = std::asin(kTrapHalfY / kSkinR);
  const double tol = Precision::Confusion();
  const TopoDS_Face outer =
      BRepBuilderAPI_MakeFace(cyl, -u_skin, u_skin, -kHalfLength, kHalfLength, tol).Face();
  const TopoDS_Face opening =
      BRepBuilderAPI_MakeFace(cyl, -u_trap, u_trap, -kTrapHalfX, kTrapHalfX, tol).Face();
  BRepBuilderAPI_MakeFace pierced(outer, TopoDS::Wire(BRepTools::OuterWire(opening).Reversed()));
  if (!pierced.IsDone() || !BRepCheck_Analyzer(pierced.Face()).IsValid()) {
    throw std::runtime_error("lower_fuselage: cannot pierce the skin");
  }
  return shellOf(pierced.Face());
}

/// A rectangle in the plane z = 0, centred, as an open shell of one face.
TopoDS_Shell panelShell(double sx, double sy) {
  return shellOf(polygonFace({gp_Pnt(-sx / 2, -sy / 2, 0), gp_Pnt(sx / 2, -sy / 2, 0),
                              gp_Pnt(sx / 2, sy / 2, 0), gp_Pnt(-sx / 2, sy / 2, 0)}));
}

TopoDS_Shape boxAt(double sx, double sy, double sz) {
  return BRepPrimAPI_MakeBox(gp_Pnt(-sx / 2, -sy / 2, -sz / 2), sx, sy, sz).Shape();
}

/// A cylinder from `base` along `dir`.
TopoDS_Shape cylinderAlong(gp_Pnt base, gp_Dir dir, double radius, double length) {
  return BRepPrimAPI_MakeCylinder(gp_Ax2(base, dir), radius, length).Shape();
}

gp_Trsf translation(double x, double y, double z) {
  gp_Trsf t;
  t.SetTranslation(gp_Vec(x, y, z));
  return t;
}

gp_Trsf rotation(const gp_Ax1& axis, double deg) {
  gp_Trsf t;
  t.SetRotation(axis, deg * kDeg);
  return t;
}

gp_Trsf yaw(double x, double y, double z, double deg) {
  return translation(x, y, z) * rotation(gp_Ax1(gp_Pnt(0, 0, 0), gp_Dir(0, 0, 1)), deg);
}

}  // namespace

void writeLowerFuselage(const std::filesystem::path& file) {
  StepBuilder sb;
  StepBuilder::Impl& b = *sb.impl_;
  auto assembly = [&](const std::string& name) { return sb.assembly(name); };
  const auto root = assembly("lower_fuselage");

  // Structure: the skin, frames at the stations, stringers on the skin's inside.
  const auto structure = assembly("structure");
  b.place(root, structure, gp_Trsf());
  b.place(structure, b.add(skinShell(), "skin"), gp_Trsf());
  // Z frame: outer flange 40 x 4 standing 26 mm off the skin (over the stringers), 3 mm web,
  // inner flange 35 x 4 at r = 1850; revolved from -66 to +66 deg (to the floor beams).
  const auto frame = b.add(revolved({{0, 1974},
                                     {40, 1974},
                                     {40, 1970},
                                     {3, 1970},
                                     {3, 1850},
                                     {-35, 1850},
                                     {-35, 1854},
                                     {0, 1854}},
                                    -66, 66),
                           "frame");
  const std::vector<double> stations = {-2900, -2400, -1900, -1400, -900, -400,
                                        400,   900,   1400,  1900,  2400, 2900};
  for (const double x : stations) b.place(structure, frame, translation(x, 0, 0));
  // L stringer drawn at the bottom (u = 0): 25 x 3 base flange on the skin, 20 x 3 leg.
  const std::vector<std::array<double, 2>> l_profile = {
      {-12.5, kAxisZ - 1998}, {12.5, kAxisZ - 1998}, {12.5, kAxisZ - 1995},
      {-9.5, kAxisZ - 1995},  {-9.5, kAxisZ - 1975}, {-12.5, kAxisZ - 1975}};
  const auto stringer = b.add(prismX(l_profile, 2 * kHalfLength), "stringer");
  const double cut_from = kTrapHalfX + 30;  // the two stringers over the opening stop short
  const auto stringer_cut = b.add(prismX(l_profile, kHalfLength - cut_from), "stringer_cut");
  for (int k = 0; k <= 12; ++k) {
    for (const double side : {-1.0, 1.0}) {
      const gp_Trsf turn = rotation(fuselageAxis(), side * (2.6 + 5.16 * k));
      if (k == 0) {
        b.place(structure, stringer_cut, translation(-kHalfLength, 0, 0) * turn);
        b.place(structure, stringer_cut, translation(cut_from, 0, 0) * turn);
      } else {
        b.place(structure, stringer, translation(-kHalfLength, 0, 0) * turn);
      }
    }
  }

  // The trap door: the opening's piece of skin, 12 mm thick and 6 mm smaller all round, hinged
  // on the opening's +y edge and swung 120 deg down towards +y.
  const auto trap = assembly("trap");
  b.place(root, trap, gp_Trsf());
  const double u_trap = std::asin(kTrapHalfY / kSkinR);
  const double u_door = std::asin((kTrapHalfY - 6) / kSkinR) / kDeg;
  const auto door = b.add(revolved({{-kTrapHalfX + 6, kSkinR - 12},
                                    {kTrapHalfX - 6, kSkinR - 12},
                                    {kTrapHalfX - 6, kSkinR},
                                    {-kTrapHalfX + 6, kSkinR}},
                                   -u_door, u_door),
                          "door");
  const gp_Pnt hinge = onSection(0, kSkinR, u_trap);
  b.place(trap, door, rotation(gp_Ax1(hinge, gp_Dir(1, 0, 0)), 120));
  b.place(trap,
          b.add(cylinderAlong(onSection(-kTrapHalfX + 20, kSkinR + 8, u_trap), gp_Dir(1, 0, 0), 8,
                              2 * kTrapHalfX - 40),
                "hinge_pin"),
          gp_Trsf());

  // Floor: I beams at the frames (top at z = 3200, 120 high), panels as single faces on them.
  const auto floor = assembly("floor");
  b.place(root, floor, gp_Trsf());
  const double beam_top = 3200, beam_bottom = 3080, half_span = 1700;
  const auto beam = b.add(prismY({{-30, beam_top},
                                  {30, beam_top},
                                  {30, beam_top - 6},
                                  {2, beam_top - 6},
                                  {2, beam_bottom + 6},
                                  {30, beam_bottom + 6},
                                  {30, beam_bottom},
                                  {-30, beam_bottom},
                                  {-30, beam_bottom + 6},
                                  {-2, beam_bottom + 6},
                                  {-2, beam_top - 6},
                                  {-30, beam_top - 6}},
                                 -half_span, 2 * half_span),
                          "floor_beam");
  for (const double x : stations) b.place(floor, beam, translation(x, 0, 0));
  const double panel_y = 2 * half_span / 3;
  const auto panel = b.add(panelShell(1000, panel_y), "floor_panel");
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 3; ++j) {
      b.place(floor, panel, translation(-2500 + 1000 * i, (j - 1) * panel_y, beam_top));
    }
  }

  // The bay: four racks of one product (two over the trap facing each other, one aft, one
  // forward), a hydraulic line over the trap's +x half, two harness runs along the sides.
  const auto bay = assembly("bay");
  b.place(root, bay, gp_Trsf());
  const auto clamp =
      b.add(BRepPrimAPI_MakeTorus(gp_Ax2(gp_Pnt(0, 0, 0), gp_Dir(1, 0, 0)), 12.5, 2.5, 300 * kDeg)
                .Shape(),
            "clamp_P");  // a P clamp round a bundle or pipe of 20 mm along x: 30 mm across

  // Rack, local frame: front at y = 0 facing -y, 680 wide, 450 deep, posts 810 high.
  const auto rack = assembly("rack");
  const auto post = b.add(boxAt(25, 25, 810), "post");
  for (const double x : {-327.5, 327.5}) {
    for (const double y : {12.5, 437.5}) b.place(rack, post, translation(x, y, 405));
  }
  const auto shelf = b.add(boxAt(680, 450, 12), "shelf");
  const auto harness =
      b.add(cylinderAlong(gp_Pnt(-310, 0, 0), gp_Dir(1, 0, 0), 10, 620), "rack_harness");
  const auto connector_shape = [] {
    return cylinderAlong(gp_Pnt(0, 0, 0), gp_Dir(0, -1, 0), 12, 25);
  };
  struct Lru {
    const char* name;
    double width, height;
  };
  const std::vector<std::vector<Lru>> shelves = {
      {{"lru_ADIRU", 220, 230}, {"lru_FMGC", 180, 230}, {"lru_FCDC", 200, 230}},
      {{"lru_ELAC", 240, 230}, {"lru_SEC", 200, 230}, {"lru_DMC", 160, 230}},
      {{"lru_CFDIU", 300, 200}, {"lru_BSCU", 300, 200}}};
  for (std::size_t s = 0; s < shelves.size(); ++s) {
    const double top = 12 + 270.0 * static_cast<double>(s);
    b.place(rack, shelf, translation(0, 225, top - 6));
    double x = -310;
    int j = 0;
    for (const Lru& lru : shelves[s]) {
      const double cx = x + lru.width / 2;
      b.place(rack, b.add(boxAt(lru.width, 400, lru.height), lru.name),
              translation(cx, 210, top + lru.height / 2));
      for (const double dx : {-lru.width / 4, lru.width / 4}) {
        const std::string name = "connector_J" + std::to_string(s + 1) + std::to_string(++j);
        b.place(rack, b.add(connector_shape(), name),
                translation(cx + dx, 10, top + 0.4 * lru.height));
      }
      x += lru.width + 10;
    }
    b.place(rack, harness, translation(0, 430, top + 25));
    for (const double cx : {-225.0, -75.0, 75.0, 225.0}) {
      b.place(rack, clamp, translation(cx, 430, top + 25));
    }
  }
  const double rack_z = 2270;
  b.place(bay, rack, yaw(0, 300, rack_z, 0));
  b.place(bay, rack, yaw(0, -300, rack_z, 180));
  b.place(bay, rack, yaw(-1600, 300, rack_z, 0));
  b.place(bay, rack, yaw(1600, -300, rack_z, 180));

  // Hydraulic line along y at x = 200, z = 2150 (3/4 in pipe), bent up at both ends by
  // elbows of 60 mm radius into risers to the floor beams; clamps every 250 mm.
  const auto hyd = assembly("hyd_line");
  b.place(bay, hyd, gp_Trsf());
  const double hx = 200, hz = 2150, run = 720, bend = 60, pipe_r = 9.5;
  b.place(hyd,
          b.add(cylinderAlong(gp_Pnt(hx, -run, hz), gp_Dir(0, 1, 0), pipe_r, 2 * run), "hyd_pipe"),
          gp_Trsf());
  const auto elbow =
      b.add(BRepPrimAPI_MakeTorus(gp_Ax2(gp_Pnt(0, 0, 0), gp_Dir(1, 0, 0), gp_Dir(0, 0, -1)), bend,
                                  pipe_r, 90 * kDeg)
                .Shape(),
            "elbow");  // from -z (the pipe's end) to +y (the riser)
  const auto riser = b.add(
      cylinderAlong(gp_Pnt(0, 0, 0), gp_Dir(0, 0, 1), pipe_r, beam_bottom - (hz + bend)), "riser");
  b.place(hyd, elbow, translation(hx, run, hz + bend));
  b.place(
      hyd, elbow,
      translation(hx, -run, hz + bend) * rotation(gp_Ax1(gp_Pnt(0, 0, 0), gp_Dir(0, 0, 1)), 180));
  b.place(hyd, riser, translation(hx, run + bend, hz + bend));
  b.place(hyd, riser, translation(hx, -run - bend, hz + bend));
  for (const double y : {-500.0, -250.0, 0.0, 250.0, 500.0}) {
    b.place(hyd, clamp,
            translation(hx, y, hz) * rotation(gp_Ax1(gp_Pnt(0, 0, 0), gp_Dir(0, 0, 1)), 90));
  }

  // Harness runs along x on both sides of the bay, clamped every 250 mm.
  const auto bundle = b.add(
      cylinderAlong(gp_Pnt(-kHalfLength + 50, 0, 0), gp_Dir(1, 0, 0), 10, 2 * kHalfLength - 100),
      "bundle");
  for (const auto& [name, y] :
       {std::pair{"harness_W1", -1200.0}, std::pair{"harness_W2", 1200.0}}) {
    const auto w = assembly(name);
    b.place(bay, w, translation(0, y, 2600));
    b.place(w, bundle, gp_Trsf());
    for (int i = 0; i < 24; ++i) b.place(w, clamp, translation(-2875 + 250.0 * i, 0, 0));
  }
  sb.write(file, "MM");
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
