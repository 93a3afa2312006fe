// SPDX-License-Identifier: MIT
#pragma once
/// @file robot_assembly.hpp
/// Tube assembly by alignment-relaxation (paper section 3.1), the first stage of a robot run at
/// the shell fidelity: each tube of a two-tube scene is meshed in its pre-curved, stress-free
/// shape (core/model/shell_mesh_plan.hpp; from its base at s = base_position along +z, curved
/// segments bending toward +x, the rings turned by base_rotation), then
///   1. straightened onto the common axis (x = y = 0), centred, its base ring clamped: the outer
///      tube's at the front plate, the inner tube's at its base behind it (the actuation unit);
///   2. held there by the forces that make the straight state an equilibrium with contact on
///      (f_hold = f_int - f_c at the straight state: the straightening moments, the barrier's
///      small forces across the clearance);
///   3. released: the load (1 - mu) f_hold as mu runs from 0 to 1 by the tube-pair statics
///      (contact/tube_pair_static.hpp: Newton with the constraint-function contact, step cuts),
///      to the bent equilibrium of the pair.
/// Where the tubes have equal curvatures (robots B and C) the result is each tube's own
/// stress-free shape, concentric; where they differ (robot A) the overlap takes the stiffness-
/// weighted curvature of beam theory, (EI_o k_o + EI_i k_i) / (EI_o + EI_i), to within what the
/// clearance lets the tubes keep of their own.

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

struct RobotAssemblyOptions {
  contact::TubePairOptions contact;
  /// The residual is judged against the holding forces, whose rounding floor in a straightened
  /// shell (membrane stiffness times eps |x| against bending forces) is near 1e-6 of them
  /// (robot C, coarse: 9.1e-7 to 9.6e-7, where Newton stalls): 1e-5 is above it.
  contact::TubePairStaticOptions release{
      .load_steps = 8, .tolerance = 1e-5, .max_iterations = 40, .on_step = {}};
};

/// A two-tube robot after assembly: meshes, shells and the pair in their assembled state.
struct AssembledRobot {
  mesh::ShellMesh outer_mesh, inner_mesh;
  std::unique_ptr<kernels::ShellSystem> outer, inner;
  std::unique_ptr<contact::TubePairSystem> pair;
  contact::TubePairStaticReport release;  ///< the release's statics
  /// The largest bending strain of straightening, max over tubes and curved segments of
  /// (OD / 2) / radius (robot C: 1.33 / 93 = 1.43 %).
  double straightening_strain = 0.0;
  double straight_energy = 0.0;  ///< strain energy of both tubes held straight [N mm]
  /// f_int - f_c at the straight state, masked: the holding forces (pair DOFs, outer first).
  contact::TubePairSystem::Vector hold;
  double assembled_energy = 0.0;  ///< after the release [N mm]
};

/// Stages 1 and 2: the meshes, the shells clamped and straightened, the pair, the holding
/// forces (`hold`); straight_energy set.
/// @throws std::invalid_argument for a scene without exactly two tubes
AssembledRobot straighten_robot(const Scene& scene, const RobotAssemblyOptions& options = {});
/// Stage 3: releases the holding forces; release and assembled_energy set.
/// @throws std::runtime_error when the release does not converge (the statics' diagnosis)
void release_robot(AssembledRobot& robot, const RobotAssemblyOptions& options = {});
/// All three stages.
AssembledRobot assemble_robot(const Scene& scene, const RobotAssemblyOptions& options = {});

}  // namespace ctrfe::drivers
