// SPDX-License-Identifier: MIT
#pragma once
/// @file shell_mass.hpp
/// The mass of a MITC4 / MITC6 shell mesh from the elements' own kinematics (DESIGN.md 6;
/// docs/dynamics.md, "Shell dynamics"): consistent and lumped, translational mass and the rotary
/// inertia of the directors.
///
/// **Kinetic energy.** With x(r, s, t) = sum_k h_k x_k + t/2 sum_k a_k h_k V_k (mitc4.hpp) and the
/// density rho per reference volume (mass is conserved, so dV0 = det J0 dr ds dt of the reference
/// geometry X, V0 serves at every configuration),
///
///     T = 1/2 int rho |x_dot|^2 dV0,   x_dot = sum_k h_k u_dot_k + t/2 sum_k a_k h_k V_dot_k.
///
/// **Director rates.** ShellSystem::update turns a node's frame by exp([alpha V1 + beta V2]x), so
/// V_dot = omega x V with omega = alpha_dot V1 + beta_dot V2, the part of the angular velocity
/// normal to V (the drilling part moves nothing and carries no inertia here):
///
///     V_dot_k = P_k theta_dot_k,   P_k = [-V2_k, V1_k]   (3 x 2, orthonormal columns),
///
/// the same P_k as in the strain rows of shell_kinematics.hpp. Hence, with three scalar N x N
/// matrices per element that depend on the reference geometry only,
///
///     m_kl = int rho h_k h_l dV0,
///     d_kl = int rho h_k (t a_l / 2) h_l dV0,
///     c_kl = int rho (t a_k / 2)(t a_l / 2) h_k h_l dV0,
///
/// T = 1/2 sum_kl (m_kl u_dot_k.u_dot_l + 2 d_kl u_dot_k.V_dot_l + c_kl V_dot_k.V_dot_l): constant
/// in the spatial rates (u_dot, V_dot), and the 5 x 5 node blocks of M in the DOF rates are
///
///     M_uu(k, l) = m_kl I_3,   M_u theta(k, l) = d_kl P_l,   M_theta u(k, l) = d_lk P_k^T,
///     M_theta theta(k, l) = c_kl P_k^T P_l.
///
/// The configuration enters only through the frames P_k. What that means:
/// - The nodal rotary block c_kk P_k^T P_k = c_kk I_2 is frame-invariant and constant: the
///   director's inertia is isotropic in its tangent plane, whatever (V1, V2) the node carries.
///   For a flat shell (or dV0 taken at the mid-surface) sum_kl c_kl = rho a^3 / 12 * area: the
///   familiar rotary inertia of the 5-DOF formulation.
/// - d_kl is odd in t up to the variation of det J0 through the thickness: zero for a flat
///   shell, O(a / R) of the mass for curvature radius R (it makes the wall's mass sit
///   off the mid-surface: a tube's polar moment is m (R^2 + a^2 / 4), not m (R^2 + a^2 / 12)).
/// - The off-diagonal rotary blocks P_k^T P_l depend on the relative orientation of the
///   neighbours' frames, and the coupling blocks d_kl P_l turn with node l's frame.
///
/// **What is linearised** (the consistent mass is M(q) evaluated at the current frames): the
/// inertia force is taken as M(q) a. Left out: the terms quadratic in the rates (Lagrange's
/// dM/dt v - dT/dq; in x_ddot they are the directors' centripetal accelerations
/// omega x (omega x V) = -|omega|^2 V), and dM/dq a in the effective tangent. For the lumped mass
/// these vanish identically (a node's centripetal term is along V_k, and P_k^T V_k = 0); for
/// the consistent mass they act only through d_kl (O(a / R)) and through P_k^T V_l (O(h_e / R)
/// between neighbours h_e apart).
///
/// **Quadrature**: each element's own in-plane rule (MITC4 2 x 2 Gauss, MITC6 the 7-point degree-5
/// rule) and 2 Gauss points through the thickness. On a flat quad the in-plane integrands (h_k
/// h_l bi-quadratic, det J0 bilinear) are integrated exactly; through the thickness c_kl's t^2
/// det J0 is of degree 4 on curved shells, so c_kl carries a relative error of
/// O((a / 2R)^2) there (2 points give 2/9 for the exact 2/5 of the t^4 term).
///
/// **Lumped mass**: the diagonal of the consistent one scaled element by element so that each
/// element keeps its mass sum_kl m_kl and its director inertia sum_kl c_kl (HRZ: Hinton, Rock &
/// Zienkiewicz, Earthquake Eng. Struct. Dyn. 4 (1976) 245-249; a separate factor for the
/// rotations keeps the inertia even where det J0 varies through the thickness). Nodal blocks
/// m_k I_3 and J_k I_2: constant, frame-invariant, positive. Not the row sum: the row sums of the
/// quadratic triangle vanish at its corners (int h_corner dA = 0), which would leave MITC6's corner
/// nodes massless, and a row sum across the translation-rotation coupling adds unlike units.
/// On MITC4 parallelograms HRZ's translational masses equal the row sums (area / 4 on a
/// rectangle). The coupling d is dropped: a lumped tube spins with m R^2 + J, J ~ m a^2 / 12.
///
/// DOFs as ShellSystem: 5 per node (u_x, u_y, u_z, alpha, beta), global DOF 5 node + d. All
/// operators are unmasked (the integrator masks).

#include <Eigen/SparseCore>
#include <cstddef>
#include <vector>

#include "core/exec/view.hpp"
#include "kernels/shell/shell_system.hpp"

namespace ctrfe::kernels {

enum class MassKind {
  consistent,  ///< M(q) above, evaluated at the current frames
  lumped,      ///< HRZ diagonal: m_k I_3, J_k I_2
};

/// "consistent", "lumped".
const char* to_string(MassKind kind);

/// The mass of a shell mesh (the mesh data ShellSystem is built from).
class ShellMass {
 public:
  using Vector = ShellSystem::Vector;

  /// @param x0, director0, thickness, connectivity  as for ShellSystem (directors need not be
  ///        normalised; MITC4 or MITC6 by the connectivity's width)
  /// @param density  rho [t/mm^3], > 0
  /// @throws std::invalid_argument for a bad width or density
  ShellMass(exec::View<double**> x0, exec::View<double**> director0, exec::View<double*> thickness,
            exec::View<int**> connectivity, double density, MassKind kind);

  MassKind kind() const { return kind_; }
  std::size_t nodes() const { return lumped_mass_.size(); }
  std::size_t dofs() const { return 5 * nodes(); }
  double density() const { return density_; }
  /// The lumped mass is independent of the configuration; the consistent one follows the frames.
  bool constant() const { return kind_ == MassKind::lumped; }

  /// sum over the elements of int rho dV0 (the same for both kinds).
  double total_mass() const { return total_mass_; }
  /// sum over the elements of sum_kl c_kl: the directors' rotary inertia (both kinds).
  double total_rotary_inertia() const { return total_rotary_; }
  /// HRZ nodal masses m_k and director inertias J_k (computed for both kinds).
  const std::vector<double>& lumped_mass() const { return lumped_mass_; }
  const std::vector<double>& lumped_rotary_inertia() const { return lumped_rotary_; }

  /// y = M x at the frames of `system` (the consistent mass reads them; the lumped one does not).
  /// x, y distinct, dofs() values each. Node-parallel (a gather over each node's neighbours: no
  /// colouring, thread-independent sums).
  void apply(const ShellSystem& system, const Vector& x, const Vector& y) const;
  /// M assembled (dofs x dofs) at the frames of `system`.
  Eigen::SparseMatrix<double> assemble(const ShellSystem& system) const;
  /// (node, 5, 5) diagonal blocks of M at the frames of `system`.
  exec::View<double***> block_diagonal(const ShellSystem& system) const;
  /// v . M v / 2.
  double kinetic_energy(const ShellSystem& system, const Vector& v) const;

 private:
  MassKind kind_;
  double density_;
  double total_mass_ = 0.0, total_rotary_ = 0.0;
  std::vector<double> lumped_mass_, lumped_rotary_;
  // The node graph (CSR, each row sorted, the diagonal included) with, per entry (k, l): m_kl,
  // d_kl, d_lk, c_kl summed over the elements.
  std::vector<std::size_t> row_ptr_;
  std::vector<int> col_;
  std::vector<double> m_, d_, dt_, c_;
  // The same on the device, for apply and block_diagonal.
  struct Device {
    exec::View<std::size_t*> row_ptr;
    exec::View<int*> col;
    exec::View<double*> m, d, dt, c, lumped_mass, lumped_rotary;
  } device_;
};

}  // namespace ctrfe::kernels
