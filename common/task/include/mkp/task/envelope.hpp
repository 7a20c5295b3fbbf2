#pragma once
// The manikin's rotation envelope: the solid of revolution swept by its members as the trunk
// turns about its vertical axis (their greatest radius at every height, 5 cm layers, from the
// support tolerance above the soles to 2 cm above the top of the head, 2 cm beyond the members
// for round-off). At any heading the body lies inside it, so one query of the envelope stands
// for the body at every heading: the navigator's free floor cells and the master's clearance
// (task::Clearance) rest on that. The members are taken with the head at the given angles (the
// navigator: neutral; the clearance: also at the corners of the joint limits).
#include <vector>

#include "mkp/collision/prism_stack.hpp"
#include "mkp/manikin/manikin.hpp"
#include "mkp/mesh/tri_mesh.hpp"

namespace mkp::task {

/// The envelope's radius in every 5 cm layer above z_bottom (trunk frame, soles at z = 0).
struct EnvelopeProfile {
  double z_bottom = 0, z_top = 0;  // m
  std::vector<double> radius;      // m, per layer
};
/// The members at every head pose of `heads` (none: the neutral head).
[[nodiscard]] EnvelopeProfile envelopeProfile(const manikin::Manikin& man,
                                              const std::vector<manikin::HeadAngles>& heads = {});
/// The inradius of envelopeMesh(profile, margin, ...)'s section in every layer of the profile (m):
/// its polygon circumscribes a circle of that radius, the layer's radius widened by `margin` and
/// rounded up to whole centimetres.
[[nodiscard]] std::vector<double> envelopeRadii(const EnvelopeProfile& profile, double margin);
/// Closed mesh of the profile, its radii widened by `margin` and its top raised by `rise` (m).
[[nodiscard]] mesh::TriMesh envelopeMesh(const EnvelopeProfile& profile, double margin,
                                         double rise);
/// The same solid as envelopeMesh(profile, margin, rise), as prisms: one per run of layers of equal
/// radius (collision/prism_stack.hpp tests it faster than the mesh, with the same answers).
[[nodiscard]] collision::PrismStack envelopePrisms(const EnvelopeProfile& profile, double margin,
                                                   double rise);
/// envelopeMesh(envelopeProfile(man), margin, 0).
[[nodiscard]] mesh::TriMesh rotationEnvelope(const manikin::Manikin& man, double margin = 0.0);

}  // namespace mkp::task
