// SPDX-License-Identifier: MIT
#pragma once
/// @file contact_rows.hpp
/// The found contact points' rows on the device, for the contact's kernels: per point its
/// multiplier, condensed stiffness k_i = w_g / w_lambda, condensed multiplier lambda_i - w_i /
/// w_lambda,i, gap, tributary area and normal, its
/// constraint row G_i (DOFs and values, up to 35 entries: the contactor node and the face's
/// nodes, 5 DOFs each), the relative-motion weights and arms B_i (contact_point.hpp) and, with the
/// geometric stiffness, the gap's Hessian H_i over the row's DOFs. A structure of arrays, one row
/// per found point in contact-point order.
///
/// **Scatter without races.** Several points share DOFs (neighbouring contactor nodes touch the
/// same face), so a kernel over points cannot add into y directly. Each operation is two kernels:
/// one over points writes every row entry's contribution into a slot (point, entry), one over DOFs
/// gathers its slots, listed by DOF in point order (a CSR built with the rows). The sums are
/// then thread-independent, in the order the serial loops over points added them (bitwise the
/// same results), with no atomics or colouring.
///
/// Packed on the host from the tube-pair system's ContactPoints after each contact search (the
/// narrow phase runs as a kernel, the rows it yields are assembled on the host), uploaded once
/// per search; the Views grow and are then reused.

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "contact/contact_laws.hpp"
#include "contact/contact_point.hpp"
#include "core/exec/kernel.hpp"
#include "core/exec/view.hpp"
#include "core/solvers/linear_operator.hpp"

namespace ctrfe::contact {

/// Contact damping (eq. 14) and regularised friction, the parameters a kernel needs
/// (ContactDissipationOptions, checked where it is made).
struct DissipationLaw {
  static constexpr bool kernel_value = true;
  double damping_normal = 0.0;      ///< c_N per unit contact area [N s / mm^3]
  double damping_tangential = 0.0;  ///< c_T per unit contact area [N s / mm^3]
  double damping_distance = 2e-3;   ///< full damping up to this gap, none beyond twice it
  double friction = 0.0;            ///< mu
  double friction_velocity = 1e-3;  ///< eps_T
};

/// The share of the damping at gap g: 1 up to d, a smoothstep down to 0 at 2 d.
CTRFE_DEVICE_FUNCTION inline double damping_share(double gap, double d) {
  if (gap <= d) return 1.0;
  if (gap >= 2.0 * d) return 0.0;
  const double x = (gap - d) / d;  // 0 .. 1
  return 1.0 - x * x * (3.0 - 2.0 * x);
}

/// dF/dv_rel of a contact point at the relative velocity vr (normal n, multiplier lambda, gap,
/// the contactor node's tributary area): the area times the damping share times eq. (14)'s
/// tangent, minus the regularised friction's along the
/// tangent plane (the friction on the contactor is -(its resisting force), so its derivative
/// enters negated). The kernels' and the host assembly's one definition.
CTRFE_DEVICE_FUNCTION inline Eigen::Matrix3d dissipation_tangent(const DissipationLaw& law,
                                                                 const Eigen::Vector3d& vr,
                                                                 const Eigen::Vector3d& n,
                                                                 double lambda, double gap,
                                                                 double area) {
  Eigen::Matrix3d t =
      area * damping_share(gap, law.damping_distance) *
      detail::damping_law(vr, n, law.damping_normal, law.damping_tangential).dforce_dv;
  if (law.friction > 0.0)
    t -= detail::friction_law(split_velocity(vr, n).tangential, law.friction, lambda,
                              law.friction_velocity)
             .dforce_dv *
         (Eigen::Matrix3d::Identity() - n * n.transpose());
  return t;
}

class ContactRows {
 public:
  static constexpr std::size_t kEntries = 35;  ///< row entries: 7 nodes x 5 DOFs
  static constexpr std::size_t kBlocks = 7;    ///< node blocks of a row
  using Vector = solvers::Vector;

  /// Packs the found points of `points` for a system of `dofs` DOFs; `hessians[p.index]` is
  /// point p's d2g/du2 (count x count, or empty: none) when `hessians` is not empty.
  void assign(const std::vector<ContactPoint>& points, const std::vector<Eigen::MatrixXd>& hessians,
              std::size_t dofs);

  std::size_t rows() const { return rows_; }
  std::size_t dofs() const { return dofs_; }

  /// Which multiplier a force takes per point.
  enum class Multiplier {
    state,      ///< lambda_i
    condensed,  ///< lambda_i - w_i / w_lambda,i: what balances in the condensed Newton system
    mismatch    ///< their difference -w_i / w_lambda,i: the constraint's residual as a force
  };
  /// y += scale sum_i m_i G_i^T, m_i the chosen multiplier (the contact force on the shells:
  /// scale +1; subtracted from an internal force: -1).
  void add_force(double scale, const Vector& y, Multiplier m = Multiplier::state) const;
  /// y += sum_i [k_i G_i^T (G_i x) - lambda_i H_i x]: the condensed contact tangent times x.
  void add_stiffness(const Vector& x, const Vector& y) const;
  /// d += sum_i B_i^T F_i with F_i the damping and friction force of point i at the relative
  /// velocity B_i v (the friction resisting, so entering negated).
  void add_dissipation_force(const DissipationLaw& law, const Vector& v, const Vector& d) const;
  /// y += sum_i B_i^T T_i B_i x, T_i = dF_i/dv_rel at the relative velocity B_i v.
  void add_dissipation_tangent(const DissipationLaw& law, const Vector& v, const Vector& x,
                               const Vector& y) const;
  /// The nodal 5 x 5 diagonal blocks of the two operators above added into blocks (node, 5, 5)
  /// (the system's nodes: DOF 5 n + d), for block-Jacobi preconditioners.
  void add_stiffness_blocks(const exec::View<double***>& blocks) const;
  void add_dissipation_blocks(const DissipationLaw& law, const Vector& v,
                              const exec::View<double***>& blocks) const;

 private:
  /// y(d) (+/-)= its slots, in point order; with `second`, each entry's second slot after its
  /// first.
  void gather(const Vector& y, bool subtract, bool second) const;
  /// blocks(n) += its block slots, in row order.
  void gather_blocks(const exec::View<double***>& blocks) const;

  std::size_t rows_ = 0, dofs_ = 0, capacity_ = 0;
  bool has_hessian_ = false;
  exec::View<int*> count_;        // (row): entries
  exec::View<int**> dof_;         // (row, entry)
  exec::View<double**> grad_;     // (row, entry): G_i
  exec::View<double**> scalars_;  // (row, 6): lambda, k, gap, has a Hessian, area, condensed lambda
  exec::View<double**> normal_;   // (row, xyz)
  exec::View<double**> weight_;   // (row, block)
  exec::View<double***> arm_alpha_, arm_beta_;  // (row, block, xyz)
  exec::View<double***> hessian_;               // (row, entry, entry), when has_hessian_
  exec::View<double**> slot_, slot2_;           // (row, entry): contributions to gather
  exec::View<double***> block_slot_;            // (row, block, 5 x 5): diagonal blocks to gather
  exec::View<int*> gather_ptr_;                 // (dof + 1): where its slots start
  exec::View<int*> gather_slot_;                // row * kEntries + entry, by DOF in row order
};

}  // namespace ctrfe::contact
