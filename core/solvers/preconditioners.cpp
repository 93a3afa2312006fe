// SPDX-License-Identifier: MIT
// Jacobi and block-Jacobi set-up and apply. Kernels cannot throw (an exception leaving an OpenMP
// region terminates), so the set-up kernels write a status per row or block and the host scans
// for the lowest failing index afterwards, which also makes the reported index independent of
// the thread count.
#include "core/solvers/preconditioners.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <limits>
#include <type_traits>
#include <utility>

#include "core/exec/parallel.hpp"
#include "core/solvers/scientific.hpp"

namespace ctrfe::solvers {

namespace {

/// Calls f(std::integral_constant<int, B>{}) for the runtime block size b in 1 .. 8, so that the
/// block kernels see B as a compile-time constant (fixed-size Eigen types, unrolled mat-vecs).
template <class F>
void dispatch_block_size(std::size_t b, F&& f) {
  switch (b) {
    case 1:
      f(std::integral_constant<int, 1>{});
      break;
    case 2:
      f(std::integral_constant<int, 2>{});
      break;
    case 3:
      f(std::integral_constant<int, 3>{});
      break;
    case 4:
      f(std::integral_constant<int, 4>{});
      break;
    case 5:
      f(std::integral_constant<int, 5>{});
      break;
    case 6:
      f(std::integral_constant<int, 6>{});
      break;
    case 7:
      f(std::integral_constant<int, 7>{});
      break;
    case 8:
      f(std::integral_constant<int, 8>{});
      break;
    default:
      throw std::invalid_argument("BlockJacobi: block size " + std::to_string(b) +
                                  " outside 1 .. 8");
  }
}

// Set-up status codes of one block.
enum BlockStatus : int { kOk = 0, kNonFinite, kUnsymmetric, kNotSpd, kSingular };

}  // namespace

// ---------------------------------------------------------------------------------------------
// Jacobi

template <class S>
Jacobi<S>::Jacobi(const Vector& diagonal, DiagonalRequirement requirement)
    : inv_diag_("jacobi::inv_diag", diagonal.size()), requirement_(requirement) {
  update(diagonal);
}

template <class S>
void Jacobi<S>::update(const Vector& diagonal) {
  const std::size_t n = inv_diag_.size();
  if (diagonal.size() != n)
    throw std::invalid_argument("Jacobi::update: diagonal of size " +
                                std::to_string(diagonal.size()) + ", expected " +
                                std::to_string(n));
  // The lowest row that violates the requirement (n if none): a Min reduction over row indices.
  const bool positive = requirement_ == DiagonalRequirement::positive;
  std::size_t bad = n;
  exec::parallel_reduce(
      "jacobi::check", exec::RangePolicy<S>(0, n),
      CTRFE_LAMBDA(diagonal, positive)(std::size_t i, std::size_t & lowest) {
        const double d = diagonal(i);
        const bool ok = std::isfinite(d) && (positive ? d > 0.0 : d != 0.0);
        if (!ok && i < lowest) lowest = i;
      },
      exec::Min<std::size_t>(bad));
  if (bad < n) {
    const auto host_diagonal = exec::create_mirror_view(diagonal);
    exec::deep_copy(host_diagonal, diagonal);
    const double d = host_diagonal(bad);
    const std::string what = !std::isfinite(d) ? "is not finite"
                             : d == 0.0        ? "is zero"
                                               : "is negative (Jacobi for Cg/Minres needs a "
                                                 "positive diagonal: is the operator SPD?)";
    throw PreconditionerError(
        "Jacobi: diagonal entry of row " + std::to_string(bad) + " = " + scientific(d) + " " + what,
        bad);
  }
  const Vector inv = inv_diag_;
  exec::parallel_for(
      "jacobi::invert", exec::RangePolicy<S>(0, n),
      CTRFE_LAMBDA(inv, diagonal)(std::size_t i) { inv(i) = 1.0 / diagonal(i); });
}

template <class S>
void Jacobi<S>::apply(const Vector& r, const Vector& z) const {
  check_conformant(*this, r, z, "Jacobi::apply");
  const Vector inv = inv_diag_;
  exec::parallel_for(
      "jacobi::apply", exec::RangePolicy<S>(0, size()),
      CTRFE_LAMBDA(inv, r, z)(std::size_t i) { z(i) = inv(i) * r(i); });  // z_i = r_i / a_ii
}

// ---------------------------------------------------------------------------------------------
// BlockJacobi

template <class S>
BlockJacobi<S>::BlockJacobi(const exec::View<double***>& blocks,
                            const BlockJacobiParameters& parameters)
    : parameters_(parameters) {
  const std::size_t nb = blocks.extent(0), b = blocks.extent(1);
  if (b != blocks.extent(2))
    throw std::invalid_argument("BlockJacobi: blocks are " + std::to_string(b) + " x " +
                                std::to_string(blocks.extent(2)) + ", not square");
  if (b == 0 || b > max_block_size)
    throw std::invalid_argument("BlockJacobi: block size " + std::to_string(b) + " outside 1 .. " +
                                std::to_string(max_block_size));
  inv_ = exec::View<double***>("block_jacobi::invert", nb, b, b);
  staged_ = exec::View<double***>("block_jacobi::staged", nb, b, b);
  status_ = exec::View<int*>("block_jacobi::status", nb);
  rcond_ = exec::View<double*>("block_jacobi::rcond", nb);
  update(blocks);
}

template <class S>
void BlockJacobi<S>::update(const exec::View<double***>& blocks) {
  const std::size_t nb = num_blocks(), b = block_size();
  if (blocks.extent(0) != nb || blocks.extent(1) != b || blocks.extent(2) != b)
    throw std::invalid_argument(
        "BlockJacobi::update: blocks of shape (" + std::to_string(blocks.extent(0)) + ", " +
        std::to_string(blocks.extent(1)) + ", " + std::to_string(blocks.extent(2)) +
        "), expected (" + std::to_string(nb) + ", " + std::to_string(b) + ", " + std::to_string(b) +
        ")");
  const exec::View<double***> out = staged_;
  const exec::View<int*> status = status_;
  const exec::View<double*> rcond = rcond_;
  const BlockJacobiParameters p = parameters_;

  dispatch_block_size(b, [&](auto block_size) {
    constexpr int B = decltype(block_size)::value;
    using Mat = Eigen::Matrix<double, B, B>;
    exec::parallel_for(
        "block_jacobi::invert", exec::RangePolicy<S>(0, nb),
        CTRFE_LAMBDA(blocks, p, out, status, rcond)(std::size_t k) {
          Mat a;
          double a_max = 0.0;
          bool finite = true;
          for (int i = 0; i < B; ++i)
            for (int j = 0; j < B; ++j) {
              a(i, j) = blocks(k, static_cast<std::size_t>(i), static_cast<std::size_t>(j));
              finite = finite && std::isfinite(a(i, j));
              a_max = std::max(a_max, std::abs(a(i, j)));
            }
          int st = kOk;
          double rc = 0.0;
          Mat inv;
          if (!finite) {
            st = kNonFinite;
          } else if (p.factorization == BlockFactorization::cholesky) {
            // B = L L^T; B^{-1} = L^{-T} L^{-1}
            for (int i = 0; i < B && st == kOk; ++i)
              for (int j = 0; j < i; ++j)
                if (std::abs(a(i, j) - a(j, i)) > p.symmetry_tolerance * a_max) st = kUnsymmetric;
            if (st == kOk) {
              const Eigen::LLT<Mat> llt(a);
              if (llt.info() != Eigen::Success) {
                st = kNotSpd;
              } else {
                inv = llt.solve(Mat::Identity());
              }
            }
          } else {
            // P B = L U; B^{-1} = U^{-1} L^{-1} P
            const Eigen::PartialPivLU<Mat> lu(a);
            inv = lu.inverse();
          }
          // rcond = 1 / (||B||_1 ||B^{-1}||_1), exact (not an estimate) at this size; NaN or 0 when
          // the inverse is not finite.
          if (st == kOk)
            rc = 1.0 / (a.cwiseAbs().colwise().sum().maxCoeff() *
                        inv.cwiseAbs().colwise().sum().maxCoeff());
          if (st == kOk && !(rc >= p.min_rcond && inv.allFinite())) st = kSingular;
          status(k) = st;
          rcond(k) = rc;
          if (st == kOk)
            for (int i = 0; i < B; ++i)
              for (int j = 0; j < B; ++j)
                out(k, static_cast<std::size_t>(i), static_cast<std::size_t>(j)) = inv(i, j);
        });
  });

  const auto host_status = exec::create_mirror_view(status);
  const auto host_rcond = exec::create_mirror_view(rcond);
  exec::deep_copy(host_status, status);
  exec::deep_copy(host_rcond, rcond);
  for (std::size_t k = 0; k < nb; ++k) {
    if (host_status(k) == kOk) continue;
    const std::string where = "BlockJacobi: block " + std::to_string(k) + " (rows " +
                              std::to_string(k * b) + " .. " + std::to_string(k * b + b - 1) + ") ";
    switch (host_status(k)) {
      case kNonFinite:
        throw PreconditionerError(where + "has a NaN or Inf entry", k);
      case kUnsymmetric:
        throw PreconditionerError(where +
                                      "is not symmetric (Cholesky needs symmetric blocks; "
                                      "use BlockFactorization::lu)",
                                  k);
      case kNotSpd:
        throw PreconditionerError(where +
                                      "is not positive definite (Cholesky failed; use "
                                      "BlockFactorization::lu for indefinite blocks)",
                                  k);
      default:
        throw PreconditionerError(where + "is singular to working precision (rcond " +
                                      scientific(host_rcond(k)) + " < " + scientific(p.min_rcond) +
                                      ")",
                                  k);
    }
  }
  std::swap(inv_, staged_);
}

template <class S>
void BlockJacobi<S>::apply(const Vector& r, const Vector& z) const {
  check_conformant(*this, r, z, "BlockJacobi::apply");
  const exec::View<double***> inv = inv_;
  dispatch_block_size(block_size(), [&](auto block_size) {
    constexpr std::size_t B = decltype(block_size)::value;
    exec::parallel_for(
        "block_jacobi::apply", exec::RangePolicy<S>(0, num_blocks()),
        CTRFE_LAMBDA(inv, r, z)(std::size_t k) {
          const std::size_t o = k * B;
          // z_k = B_k^{-1} r_k
          for (std::size_t i = 0; i < B; ++i) {
            double s = 0.0;
            for (std::size_t j = 0; j < B; ++j) s += inv(k, i, j) * r(o + j);
            z(o + i) = s;
          }
        });
  });
}

template class Jacobi<exec::Serial>;
template class Jacobi<exec::OpenMP>;
template class Jacobi<exec::DefaultExecutionSpace>;
template class BlockJacobi<exec::Serial>;
template class BlockJacobi<exec::OpenMP>;
template class BlockJacobi<exec::DefaultExecutionSpace>;

}  // namespace ctrfe::solvers
