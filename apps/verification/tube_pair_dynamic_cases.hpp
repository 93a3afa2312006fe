// SPDX-License-Identifier: MIT
#pragma once
/// @file tube_pair_dynamic_cases.hpp
/// The checks of contact in the dynamics (docs/contact.md, "Dynamics checks"), shared by the tests
/// (tests/contact/test_tube_pair_dynamics.cpp, which assert and explain the tolerances) and the
/// verification suite (apps/verification/cases/contact.cpp, one row per checked quantity). Each
/// runs on the straight pair of tube_pair_setup.hpp (straight_pair_meshes, MITC4, nitinol E
/// 50,000, nu 0.3, rho 6.45e-9 t/mm^3, lumped mass) as a TubePairDynamics.

#include <Eigen/Core>
#include <vector>

#include "contact/tube_pair_dynamics.hpp"
#include "core/dynamics/time_integrator.hpp"

namespace ctrfe::verification {

/// Eq. (14) and the friction law at a prescribed relative velocity: the inner tube pressed
/// against the bore by a lateral dead load F at its tip (both bases clamped, static solve), its
/// rate vector set to a rigid translation V (the outer at rest), so that every contact point's
/// relative velocity is V.
struct DissipationSpec {
  int n_circ = 8;
  double clearance = 0.005, shift = 1.65;                 ///< [mm]
  double force = 2.0;                                     ///< F [N]
  double damping_normal = 2.0, damping_tangential = 0.5;  ///< c_N, c_T [N s/mm^3]
  double damping_distance = 1e-3;                         ///< [mm]
  double friction = 0.3, friction_velocity = 1e-3;        ///< mu, eps_T [mm/s]
  Eigen::Vector3d velocity{0.3, -0.2, 1.0};               ///< V [mm/s]
  int tangent_trials = 3;
  bool geometric_stiffness = true;  ///< TubePairOptions::geometric_stiffness (stiffness checks)
  /// ContactDissipationOptions::normal_rate_stiffness (stiffness checks)
  bool normal_rate_stiffness = true;
};
struct DissipationResult {
  int found = 0, damped = 0;  ///< contact points; of which with s(g) > 0
  /// The dissipative forces summed over each tube's translational DOFs, and the sum over the
  /// contact points of A_i s(g) (c_N v_N + c_T v_T) + mu lambda v_T / sqrt(|v_T|^2 + eps_T^2)
  /// written from eq. (14) and Coulomb's law (not through contact_laws), A_i the contactor
  /// node's tributary area.
  Eigen::Vector3d on_inner = Eigen::Vector3d::Zero(), on_outer = Eigen::Vector3d::Zero();
  Eigen::Vector3d expected = Eigen::Vector3d::Zero();
  /// max over random directions x of max_k |C x - central difference of d|_k / max_k |C x|_k,
  /// h = 1e-6 |V| / |x|.
  double tangent_error = 0.0;
  double assembled_error = 0.0;  ///< |assemble(damping) x - apply(damping) x| / |C x|, max
  double block_error = 0.0;      ///< block_diagonal(damping) vs assemble's blocks / sum |C|
  /// The stiffness operator's three forms on the free DOFs: |assemble(K) x - apply(K) x| / |K x|
  /// (max over the trials, x zero at fixed DOFs) and block_diagonal(K) vs assemble's blocks.
  double stiffness_apply_error = 0.0, stiffness_block_error = 0.0;
};
DissipationResult check_dissipation(const DissipationSpec& spec);

/// Eq. (14)'s damping as a property of the contact surface: the straight pair's inner tube
/// centred in the bore (both bases clamped, unloaded: every node faces a flat at the clearance,
/// within the damping distance), given the uniform rate V along the axis, the outer at rest.
struct DampingResultantSpec {
  int n_circ = 8;
  double clearance = 0.005, shift = 1.65;  ///< [mm]
  double damping = 1e-4;                   ///< c_N = c_T [N s/mm^3]
  double damping_distance = 0.01;          ///< > clearance [mm]
  double speed = 1.0;                      ///< V [mm/s]
};
struct DampingResultant {
  int inner_nodes = 0, found = 0, damped = 0;          ///< damped: found with s(g) = 1
  Eigen::Vector3d on_inner = Eigen::Vector3d::Zero();  ///< the damping force's sum [N]
  double contactor_area = 0.0;  ///< the inner tube's outer surface (ContactSurface::area) [mm^2]
  double outside_radius = 0.0;  ///< of the inner tube's outer surface nodes [mm]
  double inner_length = 0.0;    ///< [mm]
};
DampingResultant damping_resultant(const DampingResultantSpec& spec);

/// Two free tubes (nothing fixed), the inner one thrown sideways (+x) at v0 inside the outer at
/// rest, Bathe steps of dt to t_end, damping c_N = c_T = `damping` (damping_distance 2e-3 mm).
struct CollisionSpec {
  int n_circ = 8;
  double clearance = 0.005, shift = 1.25;
  double v0 = 30.0;                ///< [mm/s]
  double damping = 0.0;            ///< c_N = c_T [N s/mm^3]
  double eps_N = 1e-8;             ///< [N mm]
  double dt = 1e-5, t_end = 4e-4;  ///< [s]
  contact::ContactIteration iteration = contact::ContactIteration::barrier;
};
struct CollisionResult {
  double momentum0 = 0.0;                  ///< |P0| [t mm/s]
  double max_momentum_error = 0.0;         ///< max over steps |P - P0| / |P0|
  double min_gap = 1.0;                    ///< over steps and contact points [mm]
  double relative_velocity_end = 0.0;      ///< x velocity of the inner's centre minus the outer's
  double energy0 = 0.0, energy_end = 0.0;  ///< KE + U + the barrier's [N mm]
  double damping_work = 0.0;
  /// Over the accepted steps: max_i |lambda_i - eps_N / g_i| (the contact law's residual at
  /// each found point) relative to the step's largest multiplier (0 where none carries force).
  double law_error = 0.0;
  dynamics::DynamicReport report;
};
CollisionResult free_collision(const CollisionSpec& spec);

/// The inner tube pressed against the bore by a lateral dead load F at its tip, dragged out
/// along the axis by its clamped base at V (after a smooth start over t_start: velocity V (1 -
/// cos(pi t / t_start)) / 2), friction mu with eps_T = friction_velocity; Bathe steps of dt.
struct DragSpec {
  int n_circ = 8;
  double clearance = 0.005, shift = 1.65;
  double force = 2.0, speed = 1.0;      ///< F [N], V [mm/s]
  double t_start = 0.05, t_end = 0.25;  ///< [s]
  double friction = 0.2, friction_velocity = 1e-3;
  double dt = 0.01;
  contact::ContactIteration iteration = contact::ContactIteration::barrier;
};
struct DragSample {
  double time = 0.0;
  double base_pull = 0.0;     ///< R_z: the inner shell's internal force at its base ring, z [N]
  double normal_force = 0.0;  ///< N = sum lambda over the free contactor nodes [N]
  double friction_z = 0.0;    ///< sum mu lambda v_T,z / sqrt(|v_T|^2 + eps_T^2), v = V z [N]
  double min_gap = 0.0;
  int newton = 0;
  /// The step's contact changes (TubePairDynamics::last_changes): lost contact points, the
  /// largest multiplier among them [N] and its inner node (-1: none), unprojected nodes.
  int lost = 0, lost_node = -1, unprojected = 0;
  double max_lost_lambda = 0.0;
};
struct DragResult {
  std::vector<DragSample> sliding;  ///< the accepted steps after t_start
  std::vector<int> tip_ring;        ///< the inner tube's distal ring (nodes)
  double bore_end = 0.0;            ///< z of the outer tube's distal end [mm]
  double tip_start = 0.0;           ///< z of the inner tube's distal ring at rest [mm]
  double min_gap_end = 0.0;
  double law_error = 0.0;  ///< as CollisionResult's
  dynamics::DynamicReport report;
};
DragResult drag_against_friction(const DragSpec& spec);

}  // namespace ctrfe::verification
