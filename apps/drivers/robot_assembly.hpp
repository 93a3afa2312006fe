// SPDX-License-Identifier: MIT
#pragma once
/// @file robot_assembly.hpp
/// Tube assembly by alignment-relaxation (paper section 3.1), the first stage of a robot run at
/// the shell fidelity: each tube of a two-tube scene is meshed in its pre-curved, stress-free
/// shape (core/model/shell_mesh_plan.hpp; from its base at s = base_position along +z, curved
/// segments bending toward +x, the rings turned by base_rotation), then
///   1. straightened onto the common axis (x = y = 0), centred, its base ring clamped: the outer
///      tube's at the front plate, the inner tube's at its base behind it (the actuation unit);
///      held there, the straight state is in equilibrium with the holding forces f_int - f_c
///      (the straightening moments at the ends of each curved segment, the barrier's small forces
///      across the clearance);
///   2. released, with contact on, by the tube-pair statics (contact/tube_pair_static.hpp:
///      Newton with the constraint-function contact, step cuts) as mu runs from 0 to 1, to the
///      bent equilibrium of the pair.
/// The release grows each tube's natural curvature, mu kappa (its stress-free reference: the tube
/// meshed with radii R / mu, straight at mu = 0), instead of scaling dead holding forces by
/// (1 - mu). Both start at the same straight state and end at the same equilibrium; they differ
/// in between. Dead holding forces are the straightening couples as fixed nodal forces: as the
/// tips turn, a dead couple at the tip falls by the cosine of the turn while the couple where the
/// inner tube's curve begins does not, and the difference bends the inner tube's straight
/// transmission behind the front plate (robot C at mu = 0.3: 42 N mm, 0.14 mm of lateral motion
/// at the plate, ten times the 0.015 mm clearance), so the tubes press at the bore's mouth and
/// tip and Newton stalls. A grown curvature carries no load: tubes of equal curvature (robots B
/// and C) stay concentric and stress-free all the way.
/// Where the tubes have equal curvatures the result is each tube's own stress-free shape,
/// concentric; where they differ (robot A) the overlap takes the stiffness-weighted curvature of
/// beam theory, (EI_o k_o + EI_i k_i) / (EI_o + EI_i), to within what the clearance lets the
/// tubes keep of their own.

#include <memory>

#include "contact/tube_pair_static.hpp"
#include "contact/tube_pair_system.hpp"
#include "core/mesh/tube_mesh.hpp"
#include "core/model/scene.hpp"
#include "kernels/shell/shell_system.hpp"

namespace ctrfe::drivers {

/// Fixes every DOF of the mesh's base ring ("base" node set): a clamped base.
void clamp_base(kernels::ShellSystem& shell, const mesh::ShellMesh& mesh);

/// Places every node of `shell` (meshed by build_tube_mesh along `segments`, then turned by
/// base_rotation about +z and moved to z = base_z) on the straight tube of the same arc length:
/// the ring at s goes to z = base_z + s, its directors turned with the centreline frame. The
/// reference stays curved, so the state is the straightened, stressed tube.
void straighten(kernels::ShellSystem& shell, const mesh::ShellMesh& mesh,
                const std::vector<Segment>& segments, double base_z = 0.0,
                double base_rotation = 0.0);

/// The contact options of a robot: TubePairOptions' defaults with the fringe beyond the bore's
/// free edges on (ProjectionOptions::free_edge_band 0.05 mm): the inner tube's rings sit at the
/// bore's mouth and tip (the scenes' tubes end level), where a contact that vanishes as a node
/// crosses the edge stops Newton (robot A stalled at mu 0.83 without it); and the barrier's
/// eps_N 1e-4 N mm instead of 1e-5. A turn passes the tubes' bending couple from tube to tube
/// through a few tip-ring nodes (robot C, coarse, at 10 deg: up to 1 N on one node), which at
/// eps_N 1e-5 sit 1e-5 mm from the bore, where a Newton step's second-order error in the gap
/// (sliding delta across a face of curvature 1 / 1.1 mm: delta^2 / 2.2) closes them through it:
/// 17 cuts and 240 Newton iterations over a 10 deg turn of robot C cut to 40 mm, against 3
/// and 75 at 1e-4 (1e-3: none and 23). The price is the barrier's reach into the clearance,
/// g = eps_N / lambda: alpha(L) of robot C at 10 deg moves from 3.385 (1e-5) to 3.375 (1e-4,
/// -0.3 %) and 3.318 deg (1e-3, -2 %).
contact::TubePairOptions robot_contact_options();

struct RobotAssemblyOptions {
  contact::TubePairOptions contact = robot_contact_options();
  /// The residual is judged against the holding forces' norm, the force scale of the bending
  /// (the rounding floor of a straightened shell's forces, membrane stiffness times eps |x|, is
  /// near 1e-6 of it: robot C, coarse, 9.1e-7 to 9.6e-7): 1e-5 is above it.
  contact::TubePairStaticOptions release{
      .load_steps = 8, .tolerance = 1e-5, .max_iterations = 40, .on_step = {}};
};

/// A two-tube robot after assembly: meshes, shells and the pair in their assembled state.
struct AssembledRobot {
  Tube outer_tube, inner_tube;  ///< the scene's tubes
  ShellOptions shell_options;   ///< the scene's [shell]
  mesh::ShellMesh outer_mesh, inner_mesh;
  std::unique_ptr<kernels::ShellSystem> outer, inner;
  std::unique_ptr<contact::TubePairSystem> pair;
  contact::TubePairStaticReport release;  ///< the release's statics
  /// The largest bending strain of straightening, max over tubes and curved segments of
  /// (OD / 2) / radius (robot C: 1.33 / 93 = 1.43 %).
  double straightening_strain = 0.0;
  double straight_energy = 0.0;  ///< strain energy of both tubes held straight [N mm]
  /// ||f_int - f_c|| at the straight state (free DOFs): the holding forces' norm [N], the
  /// release's force scale.
  double holding_force = 0.0;
  double assembled_energy = 0.0;  ///< after the release [N mm]
};

/// The tube's mesh in its stress-free shape at a fraction mu of its natural curvature (radii
/// R / mu; mu = 0 straight), turned by the base rotation and placed at its base position.
mesh::ShellMesh robot_tube_mesh(const Tube& tube, const ShellOptions& options, double mu = 1.0);

/// The radius [mm] of the circle fitted (least squares, Kasa's algebraic fit) to the ring centres
/// of a tube (its rings: the nodes of one arc length) with arc length in [s_from, s_to], in the
/// plane of the tube's base x-z: the assembled curvature radius of an overlap.
double fitted_arc_radius(const kernels::ShellSystem& shell, const mesh::ShellMesh& mesh,
                         double s_from, double s_to);

/// Stage 1: the meshes, the shells clamped and straightened, the pair; straight_energy and
/// holding_force set.
/// @throws std::invalid_argument for a scene without exactly two tubes
AssembledRobot straighten_robot(const Scene& scene, const RobotAssemblyOptions& options = {});
/// Stage 2: grows both tubes' curvature from 0 to their own; release and assembled_energy set.
/// @throws std::runtime_error when the release does not converge (the statics' diagnosis)
void release_robot(AssembledRobot& robot, const RobotAssemblyOptions& options = {});
/// Both stages.
AssembledRobot assemble_robot(const Scene& scene, const RobotAssemblyOptions& options = {});

}  // namespace ctrfe::drivers
