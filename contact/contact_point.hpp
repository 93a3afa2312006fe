// SPDX-License-Identifier: MIT
#pragma once
/// @file contact_point.hpp
/// One contactor node's contact state, as the tube-pair system computes it on the host from the
/// narrow phase (tube_pair_system.hpp: the constraint row G_i and the relative motion B_i), and as
/// ContactRows packs it for the contact's kernels.

#include <Eigen/Core>
#include <array>
#include <cstddef>

#include "contact/contact_laws.hpp"
#include "contact/narrow_phase.hpp"

namespace ctrfe::contact {

/// One contactor node's contact state (valid after evaluate / update_contacts).
struct ContactPoint {
  int index = -1;  ///< position in TubePairSystem::contacts()
  /// 0: an inner-tube node against the outer tube's bore faces; 1 (TubePairOptions::symmetric):
  /// an outer-tube bore node against the inner tube's outside faces.
  int role = 0;
  int node = -1;  ///< the contactor node, in its tube (inner for role 0, outer for role 1)
  int face = -1;  ///< the target face, in the other tube (-1: none)
  /// The contactor node's tributary area of its contact surface [mm^2]
  /// (ContactSurface::tributary_area): what it receives of a force per unit area.
  double area = 0.0;
  /// The point's weight (Projection::taper): 1 on the target, in (0, 1) at the fringe beyond its
  /// free edge; the law's eps_N (or k_p) is scaled by it.
  double taper = 1.0;
  bool found = false;
  /// Candidate faces the broad phase gave the node (0: out of the search radius). A node with
  /// candidates but no contact point projects outside every candidate face (off the target's
  /// free edge) or only onto degenerate / unconverged ones: ContactSummary::unprojected.
  int candidates = 0;
  /// Of the contact point; without one, of the closest attempt (outside, degenerate, ...).
  ProjectionStatus status = ProjectionStatus::not_converged;
  double gap = 0.0;     ///< g [mm], > 0 open
  double lambda = 0.0;  ///< multiplier (the node's normal contact force) [N]
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  /// dn / d(relative motion) (Projection::normal_rate): the normal's variation, for the
  /// geometric part of the contact tangent (TubePairDynamics, ContactDissipationOptions).
  Eigen::Matrix3d normal_rate = Eigen::Matrix3d::Zero();
  ConstraintFunction cf;  ///< w and its derivatives at (gap, lambda)
  int count = 0;          ///< entries of the gradient row: 5 (1 + face nodes)
  std::array<std::size_t, 35> dof{};
  std::array<double, 35> grad{};  ///< G_i at dof (fixed DOFs 0)
  /// The relative motion of the contact point, per node block b of the row (dof[5 b .. 5 b + 4]):
  /// the contactor point's velocity minus the target point's is
  ///   v_rel = sum_b weight_b u_dot_b + arm_alpha_b alpha_dot_b + arm_beta_b beta_dot_b,
  /// weight_b = c_b (1, -N_a(xi*)), arm_alpha_b = -c_b (sigma_b t_b / 2) V2_b, arm_beta_b =
  /// c_b (sigma_b t_b / 2) V1_b (the offset point y = x + sigma (t/2) V), fixed DOFs included
  /// (their rates are the integrator's business). G's entries are n . (these): the gap's rate.
  std::array<double, 7> weight{};
  std::array<Eigen::Vector3d, 7> arm_alpha{}, arm_beta{};
};

}  // namespace ctrfe::contact
