// SPDX-License-Identifier: MIT
#include "core/dynamics/effective_operator.hpp"

#include <stdexcept>
#include <string>
#include <vector>

#include "core/exec/parallel.hpp"
#include "core/solvers/krylov.hpp"

namespace ctrfe::dynamics {

Vector free_mask(const SecondOrderSystem& system) {
  Vector p("dynamics::free", system.dofs());
  for (std::size_t i = 0; i < p.size(); ++i) p(i) = system.is_fixed(i) ? 0.0 : 1.0;
  return p;
}

EffectiveOperator::EffectiveOperator(const SecondOrderSystem& system, EffectiveCoefficients c,
                                     Vector free)
    : system_(system),
      c_(c),
      free_(std::move(free)),
      xf_("keff::xf", free_.size()),
      tmp_("keff::tmp", free_.size()) {
  if (free_.size() != system.dofs())
    throw std::invalid_argument("EffectiveOperator: mask of size " + std::to_string(free_.size()) +
                                " for a system of " + std::to_string(system.dofs()) + " DOFs");
}

void EffectiveOperator::apply(const Vector& x, const Vector& y) const {
  solvers::check_conformant(*this, x, y, "EffectiveOperator::apply");
  const Vector p = free_, xf = xf_, tmp = tmp_;
  const std::size_t n = size();
  exec::parallel_for(
      "keff::mask", exec::RangePolicy<>(0, n),
      CTRFE_LAMBDA(p, x, xf)(std::size_t i) { xf(i) = p(i) * x(i); });
  if (c_.stiffness != 0.0) {
    system_.apply(Operator::stiffness, xf, y);
    if (c_.stiffness != 1.0) solvers::blas::scale<>(c_.stiffness, y, y);
  } else {
    solvers::blas::fill<>(0.0, y);
  }
  if (c_.mass != 0.0) {
    system_.apply(Operator::mass, xf, tmp);
    solvers::blas::axpy<>(c_.mass, tmp, y);
  }
  if (c_.damping != 0.0 && system_.has_damping()) {
    system_.apply(Operator::damping, xf, tmp);
    solvers::blas::axpy<>(c_.damping, tmp, y);
  }
  // Fixed rows: the identity's, so a Krylov solve leaves the zero right-hand side there at zero.
  exec::parallel_for(
      "keff::unmask", exec::RangePolicy<>(0, n),
      CTRFE_LAMBDA(p, x, y)(std::size_t i) { y(i) = p(i) * y(i) + (1.0 - p(i)) * x(i); });
}

SparseMatrix assemble_effective(const SecondOrderSystem& system, const EffectiveCoefficients& c,
                                const Vector& free, const SparseMatrix& mass,
                                const SparseMatrix& damping) {
  const auto n = static_cast<Eigen::Index>(system.dofs());
  SparseMatrix k = system.assemble(Operator::stiffness);
  SparseMatrix sum = c.stiffness * k;
  if (c.mass != 0.0) sum += c.mass * (mass.rows() == n ? mass : system.assemble(Operator::mass));
  if (c.damping != 0.0 && system.has_damping())
    sum += c.damping * (damping.rows() == n ? damping : system.assemble(Operator::damping));
  // Rebuild with the fixed rows and columns dropped and a unit diagonal put there (a fixed DOF
  // with no stored entry still gets its 1).
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(static_cast<std::size_t>(sum.nonZeros()) + system.dofs());
  for (Eigen::Index col = 0; col < sum.outerSize(); ++col)
    for (SparseMatrix::InnerIterator it(sum, col); it; ++it) {
      const auto i = static_cast<std::size_t>(it.row());
      const auto j = static_cast<std::size_t>(it.col());
      if (free(i) != 0.0 && free(j) != 0.0) t.emplace_back(it.row(), it.col(), it.value());
    }
  for (std::size_t i = 0; i < system.dofs(); ++i)
    if (free(i) == 0.0) t.emplace_back(static_cast<int>(i), static_cast<int>(i), 1.0);
  SparseMatrix out(n, n);
  out.setFromTriplets(t.begin(), t.end());
  return out;
}

exec::View<double***> effective_block_diagonal(const SecondOrderSystem& system,
                                               const EffectiveCoefficients& c, const Vector& free,
                                               const exec::View<double***>& mass,
                                               const exec::View<double***>& damping) {
  exec::View<double***> out = system.block_diagonal(Operator::stiffness);
  const std::size_t nb = out.extent(0), b = out.extent(1);
  const auto add = [&](double w, const exec::View<double***>& blocks) {
    for (std::size_t k = 0; k < nb; ++k)
      for (std::size_t i = 0; i < b; ++i)
        for (std::size_t j = 0; j < b; ++j) out(k, i, j) += w * blocks(k, i, j);
  };
  for (std::size_t k = 0; k < nb; ++k)
    for (std::size_t i = 0; i < b; ++i)
      for (std::size_t j = 0; j < b; ++j) out(k, i, j) *= c.stiffness;
  if (c.mass != 0.0)
    add(c.mass, mass.is_allocated() ? mass : system.block_diagonal(Operator::mass));
  if (c.damping != 0.0 && system.has_damping())
    add(c.damping, damping.is_allocated() ? damping : system.block_diagonal(Operator::damping));
  for (std::size_t k = 0; k < nb; ++k)
    for (std::size_t i = 0; i < b; ++i)
      for (std::size_t j = 0; j < b; ++j) {
        const bool fixed_i = free(k * b + i) == 0.0, fixed_j = free(k * b + j) == 0.0;
        if (fixed_i || fixed_j) out(k, i, j) = (i == j) ? 1.0 : 0.0;
      }
  return out;
}

}  // namespace ctrfe::dynamics
