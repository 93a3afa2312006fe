// SPDX-License-Identifier: MIT
#pragma once
/// @file tube_pair_setup.hpp
/// The verification problem of tube-tube contact (docs/contact.md, "Verification problem: the bent
/// pair"), shared by the tests (tests/contact/test_tube_pair.cpp) and the verification suite
/// (apps/verification/cases/contact.cpp): a straight tube and a pre-curved tube, nested with a
/// small clearance and clamped at a common base, settle to the stiffness-weighted curvature of beam
/// theory, kappa = (EI_1 k_1 + EI_2 k_2) / (EI_1 + EI_2). Plus the pieces it is built from: MITC4
/// tube meshes, the base clamp, the placement of a pre-curved tube's state on the straight tube,
/// the rings' half-sector turn, and the least-squares curvature of the deformed tube.

#include <Eigen/Core>
#include <vector>

#include "contact/tube_pair_static.hpp"
#include "core/mesh/tube_mesh.hpp"
#include "kernels/shell/shell_system.hpp"

namespace ctrfe::verification {

/// A quad4 (MITC4) tube of one segment: straight (bend_radius <= 0) or one arc of bend_radius,
/// n_circ cells around, n_axial along.
mesh::ShellMesh quad4_tube(double mid_radius, double wall, double length, double bend_radius,
                           int n_circ, int n_axial);

/// The shell system of a mesh (its reference state).
kernels::ShellSystem make_shell(const mesh::ShellMesh& m, kernels::mitc4::Material material);

/// Fixes every DOF of the mesh's "base" ring.
void clamp_base(kernels::ShellSystem& s, const mesh::ShellMesh& m);

/// Places every node of a mesh built on `segments` on the straight tube along +z of the same
/// length: the ring at arc length s is turned by the rotation taking its centreline frame
/// (T, N, B) to (z, x, y) and moved to (0, 0, s). The cross-sections keep their reference shape,
/// so the straightened tube carries only the bending strain -k of its precurvature.
void straighten(kernels::ShellSystem& s, const mesh::ShellMesh& m,
                const std::vector<Segment>& segments);

/// Turns every ring of a mesh built on `segments` about its own centreline by delta (phi ->
/// phi + delta), positions and directors: the reference geometry of a tube whose nodes sit at the
/// middle of the other tube's sectors.
void turn_rings(mesh::ShellMesh& m, const std::vector<Segment>& segments, double mid_radius,
                double delta);

/// Algebraic (Kasa) least-squares circle through points in the x-z plane: returns 1 / radius.
double fitted_curvature(const std::vector<Eigen::Vector3d>& points);

/// Second moment of area of the annulus of mid radius r and wall t: pi r t (r^2 + t^2 / 4).
double annulus_second_moment(double r, double t);

/// Robot C's nested tubes (paper sec. 4; scenes/robot_c.toml) as meshes, the broad phase's and
/// the contact benchmark's set-up: outer mid radius 1.22, wall 0.22, one arc of 150 mm on radius
/// 93, n_circ around x n_arc along; inner outer diameter 2.19, wall 0.44 (mid radius 0.875),
/// 18 mm straight (n_arc 18 / 150 + 1 cells) then the same arc, moved by -18 along z so that the
/// arcs coincide: a radial clearance of 0.015 mm between the bore (1.11) and the inner tube's
/// outside (1.095).
struct RobotPairMeshes {
  mesh::ShellMesh outer, inner;
};
/// facing_flats: the inner tube's rings turned by half a sector (its nodes face the bore's flats,
/// not its corners) and its arc one cell finer (its rings off the bore's): the layout in which
/// Newton converges (docs/contact.md, "Findings", robot C's pair and its mesh layout). The turned
/// inner tube clears the flats only where the bore's sag 1.11 (1 - cos(pi / n_circ)) is below the
/// 0.015 mm clearance: n_circ >= 28 for MITC4 (MITC6's faces are curved).
RobotPairMeshes robot_c_meshes(mesh::ElementType type, int n_circ, int n_arc,
                               bool facing_flats = false);

/// Two straight nested MITC4 tubes of n_circ cells around (the contact mechanics tests' set-up,
/// tests/contact/test_tube_contact_mechanics.cpp and test_tube_pair_dynamics.cpp): an outer tube
/// (mid radius 1.22, wall 0.22, 12.5 mm in rings of 1.25 mm) with its rings turned by -pi/n_circ,
/// so that its bore's flats are centred at phi = 2 pi k / n_circ, and an inner tube (wall 0.2,
/// 10 mm in rings of 1.25 mm) with its nodes at those angles (facing the flats' centres: no inner
/// node on a longitudinal edge between two faces), its outside `clearance` inside the flats and
/// its base moved by `shift` along the axis (every inner node strictly inside the outer tube's
/// length for shift in (0, 2.5)). Nothing is fixed.
struct StraightPairMeshes {
  mesh::ShellMesh outer, inner;
  double inner_mid_radius = 0.0;
};
StraightPairMeshes straight_pair_meshes(double clearance, double shift, int n_circ = 8);

/// The nested pair. Outer: mid radius 1.22, wall 0.22 (bore 1.11); inner: wall 0.2, its outside
/// `clearance` below the flats of the faceted bore, (1.22 - 0.11) cos(pi / n_circ), its rings
/// turned by half a sector so that its nodes face the flats. Inner length L (n_circ x
/// round(L / 1.25) MITC4), outer L + 2.5 (its end beyond the inner's: every inner node has a bore
/// face) with one element fewer than 1.25 mm elements would give (the two tubes' rings coincide
/// only at the clamped base, so no inner node sits on an edge between two faces). Both base rings
/// clamped. The curved tube's mesh is its stress-free reference; its state starts straight
/// (straighten) and is held there at load factor 0 by the dead load f_0 = f_int(straight); the
/// load (1 - mu) f_0 is released as mu -> 1 (at mu = 1 no load: the end state does not depend on
/// the path).
struct BentPairSpec {
  bool outer_curved = true;  ///< the outer tube pre-curved (else the inner one)
  double length = 40.0;      ///< inner tube [mm]
  double bend_radius = 150.0;
  double clearance = 0.005;  ///< [mm]
  int n_circ = 16;
  kernels::mitc4::Material material{50000.0, 0.3};
  double eps_N = 1e-5;  ///< lambda ~ 6 N at the tip -> g ~ 2e-6 mm
  int load_steps = 2;
  bool symmetric = false;            ///< TubePairOptions::symmetric (two-pass contact)
  bool geometric_stiffness = false;  ///< TubePairOptions::geometric_stiffness
};

struct BentPairResult {
  /// The Kasa circle's curvature through the inner rings' centroids, s in [L/4, 3L/4] [1/mm].
  double kappa_measured = 0.0;
  double kappa_beam = 0.0;               ///< (EI_o k_o + EI_i k_i) / (EI_o + EI_i)
  double inner_wall = 0.0;               ///< [mm]
  int outer_along = 0, inner_along = 0;  ///< cells along
  std::size_t dofs = 0;                  ///< both shells
  int inner_nodes = 0;
  int lost_off_base = 0, lost_on_base = 0;  ///< inner nodes without a contact point
  int carrying = 0;                         ///< found nodes with lambda > 1e-3 max lambda
  int carrying_middle = 0;                  ///< of which in the middle half (s in [L/4, 3L/4])
  /// symmetric: the outer tube's bore nodes with a contact point on the inner tube's faces, their
  /// smallest gap [mm] (+inf: none) and the sum of their multipliers [N].
  int swapped_found = 0;
  double swapped_min_gap = 0.0, swapped_total_lambda = 0.0;
  contact::TubePairStaticReport report;
};

/// Builds and solves the pair (solve_tube_pair_static with the local multipliers, r_s = 0.1 mm);
/// the result whether or not Newton converged (report.converged).
BentPairResult solve_bent_pair(const BentPairSpec& spec);

}  // namespace ctrfe::verification
