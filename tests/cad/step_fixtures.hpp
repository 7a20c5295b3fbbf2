#pragma once
// STEP files for the tests, written by OpenCASCADE itself (STEPCAFControl_Writer on an XCAF
// document), so the reader is checked against what a CAD exporter produces. OCCT stays in the .cpp.

#include <array>
#include <filesystem>
#include <memory>
#include <string>

namespace mkp::testing {

/// Builds an XCAF document of products and assemblies and writes it as STEP (AP214).
/// Lengths are in the file's unit (given to write()). Move-only.
class StepBuilder {
 public:
  using Product = int;
  StepBuilder();
  ~StepBuilder();
  StepBuilder(StepBuilder&&) noexcept;
  StepBuilder& operator=(StepBuilder&&) noexcept;

  /// A box centred on its origin (full edge lengths).
  Product box(const std::string& name, double sx, double sy, double sz);
  /// A cylinder along z, centred on its origin.
  Product cylinder(const std::string& name, double radius, double length);
  /// A product with an open shell only (one square face, side `size`, in the plane z = 0).
  Product sheet(const std::string& name, double size);
  /// A product made of an edge only (no face, no shell, no solid).
  Product wire(const std::string& name, double length);
  /// A product whose only face is bounded by a self-intersecting wire (a bow tie, side `size`):
  /// valid STEP that BRepMesh cannot triangulate.
  Product bowTie(const std::string& name, double size);
  /// A product made of `count` cubes (edge `size`, side by side along x) in one compound.
  Product cubes(const std::string& name, int count, double size);
  /// An empty assembly.
  Product assembly(const std::string& name);
  /// Places `part` in `assembly` at translation xyz after a rotation of yaw_deg about z.
  void place(Product assembly, Product part, std::array<double, 3> xyz, double yaw_deg = 0.0);
  /// Writes the document with its lengths in `unit`, "MM" or "M" (written as millimetres, then
  /// the file's unit is relabelled metre). Throws std::runtime_error on failure.
  void write(const std::filesystem::path& file, const std::string& unit = "MM");

 private:
  friend void writeLowerFuselage(const std::filesystem::path& file);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The shelf_blocks scene's obstacles as a millimetre STEP assembly:
/// shelf_room { shelf_unit, gauge_panel, walls { back_wall, side_wall x 2 (rotated 90 deg) } }.
void writeShelfRoom(const std::filesystem::path& file);

/// The example: bay { rack x 2 { panel, pipe (cylinder r 50 mm) }, floor_plate }, in mm.
/// Racks at y = 1000 and 2000 mm; panel 100 x 200 x 300 mm; pipe r 50, length 400 mm, at x = 500.
void writeBay(const std::filesystem::path& file);

/// A larger mock-up for the cache test and bench_step: hangar { rack_1 .. rack_<racks> on a
/// 5-wide grid, 2 m apart, each { frame, panel (boxes shared by all racks), pipe (r 50 mm, its
/// own length), drum (its own radius 250..340 mm), bolt x 4 (r 6 mm, shared) } }, in mm: 8 parts
/// per rack, named hangar/rack_<k>/<part> (bolts: bolt_<j>).
void writeHangar(const std::filesystem::path& file, int racks);

/// The paper's reference case (Bidault et al., fig. 10) as DMU data, in mm: a 6 m section of an
/// aircraft's lower fuselage (axis along x at z = 3950, skin radius 2000, its underside at z = 1950
/// over the hangar floor z = 0) with a 600 x 500 trap door in the belly, centred on x = y = 0:
///   lower_fuselage {
///     structure { skin (one open face, pierced by the trap opening), frame x 12 (Z profiles
///                 revolved +-66 deg, at x = +-400, +-900 ... +-2900), stringer x 24 and
///                 stringer_cut x 4 (L profiles; the two at y = +-91 stop at x = +-330) }
///     trap { door (a curved 12 mm panel, hinged on the opening's +y edge and swung 120 deg down
///            to +y: its free edge at y = 500, z = 1533), hinge_pin }
///     floor { floor_beam x 12 (I profiles at the frames, top at z = 3200), floor_panel x 18
///             (single faces, open shells, at z = 3200) }
///     bay { rack x 4 (one product: rack_1 at y = 300 and rack_2 at y = -300 over the trap, fronts
///           facing it, rack_3 aft, rack_4 forward; bottom at z = 2270) { post x 4, shelf x 3,
///           8 LRUs (lru_ADIRU ...), connector_J11 .. J34 (cylinders r 12, 25 long, two on each
///           LRU's front), rack_harness x 3 with clamp_P x 12 (300 deg tori, 30 mm) at the back },
///           hyd_line (along y at x = 200, z = 2150, over the trap's +x half: pipe, 2 elbows,
///           2 risers, clamp_P x 5), harness_W1 / harness_W2 (bundles along x at y = -+1200,
///           z = 2600, clamp_P every 250 mm) } }
/// Part names follow the loader's rule (products used once keep their name: "skin", "door";
/// the others get their path: "lower_fuselage/bay/rack_1/connector_J12").
void writeLowerFuselage(const std::filesystem::path& file);

/// Bad files for the error tests, each with the words its one-line error must contain.
enum class BadStep { kNotStep, kTruncated, kNoSolid, kTessellationFails };
inline constexpr BadStep kAllBadSteps[] = {BadStep::kNotStep, BadStep::kTruncated,
                                           BadStep::kNoSolid, BadStep::kTessellationFails};
/// kNotStep: an OBJ file named .step; kTruncated: the bay cut in the middle; kNoSolid: a file
/// with an edge only; kTessellationFails: a cylinder whose CYLINDRICAL_SURFACE radius was set to 0
/// in the text (valid STEP, a surface no mesher can triangulate).
void writeBadStep(BadStep kind, const std::filesystem::path& file);
const char* expectedProblem(BadStep kind);

}  // namespace mkp::testing
