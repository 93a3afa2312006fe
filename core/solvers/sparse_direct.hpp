// SPDX-License-Identifier: MIT
#pragma once
/// @file sparse_direct.hpp
/// A sparse direct solver for assembled matrices: the reference and fallback beside the
/// matrix-free Krylov path (DESIGN.md 6), and an exact preconditioner in tests. Factor once,
/// then solve any number of right-hand sides; it is also a LinearOperator, y = A^{-1} x.
///
/// Methods:
/// - `cholmod`: CHOLMOD's supernodal L L^T (SuiteSparse, via Eigen::CholmodSupernodalLLT), for
///   SPD A. No pivoting (SPD needs none); fails with "not positive definite" otherwise.
/// - `ldlt`: Eigen::SimplicialLDLT, L D L^T without pivoting, for symmetric A whose leading
///   minors (after the ordering) do not vanish: SPD, and some indefinite matrices such as
///   quasi-definite ones. Fails on a zero pivot; may be unstable on other indefinite matrices.
/// - `lu`: Eigen::SparseLU (supernodal, threshold partial pivoting), any non-singular A: the
///   choice for indefinite or non-symmetric systems.
///
/// Orderings: CHOLMOD chooses its own (AMD, or METIS where it was built with it); ldlt uses AMD;
/// lu uses COLAMD. Memory is that of the
/// factor (fill-in), typically a few to tens of times nnz(A) for shell meshes.
///
/// The symmetric methods read the lower triangle only; they check that A is symmetric (to
/// 1e-12 relative to max |a_ij|) so that an unsymmetric A is an error rather than silently a
/// different matrix.
///
/// Failure: the constructor and refactor() throw FactorizationError with the backend's own
/// diagnosis (CHOLMOD's status and the failing column, Eigen's ComputationInfo, SparseLU's
/// lastErrorMessage()). Not every near-singular matrix is detected: ldlt and lu stop only on an
/// exactly zero pivot, so check the residual when A may be nearly singular.

#include <Eigen/SparseCore>
#include <cstddef>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/exec/view.hpp"
#include "core/solvers/linear_operator.hpp"

namespace ctrfe::solvers {

enum class SparseDirectMethod { cholmod, ldlt, lu };

/// "cholmod", "ldlt", "lu".
const char* to_string(SparseDirectMethod method);

/// A factorisation failed: not positive definite (cholmod), a zero pivot (ldlt), singular (lu),
/// or the backend ran out of memory. what() names the method and the backend's message.
class FactorizationError : public std::runtime_error {
 public:
  FactorizationError(SparseDirectMethod method, const std::string& what)
      : std::runtime_error(what), method_(method) {}
  SparseDirectMethod method() const { return method_; }

 private:
  SparseDirectMethod method_;
};

/// Factor once, solve many: A = L L^T, L D L^T or P A Q = L U.
///
/// Not thread-safe (CHOLMOD keeps its workspace in the object): one object per thread. solve
/// allocates the backend's temporaries per call (Eigen's wrappers do); it is meant for reference
/// and fallback solves, not an inner loop.
class SparseDirect final : public LinearOperator {
 public:
  using Matrix = Eigen::SparseMatrix<double>;  // column-major, 32-bit indices
  using Triplet = Eigen::Triplet<double>;

  /// Factors A.
  /// @param[in] a       square sparse matrix (any storage order converts to column-major)
  /// @param[in] method  cholmod (SPD), ldlt (symmetric) or lu (general)
  /// @throws std::invalid_argument if A is not square, or not symmetric for cholmod/ldlt
  /// @throws FactorizationError if the factorisation fails
  SparseDirect(const Matrix& a, SparseDirectMethod method);
  /// Assembles A from (row, column, value) triplets, duplicates summed (finite-element assembly),
  /// then factors it as above.
  /// @param[in] n         rows = columns
  /// @param[in] triplets  entries; each index in [0, n)
  SparseDirect(std::size_t n, const std::vector<Triplet>& triplets, SparseDirectMethod method);
  ~SparseDirect() override;
  SparseDirect(SparseDirect&&) noexcept;
  SparseDirect& operator=(SparseDirect&&) noexcept;
  SparseDirect(const SparseDirect&) = delete;
  SparseDirect& operator=(const SparseDirect&) = delete;

  /// Refactors new values with the same sparsity pattern, reusing the symbolic analysis (the
  /// ordering and the factor's structure): the cheap path for a Newton fallback whose tangent keeps
  /// its pattern. Throws std::invalid_argument if the size or the number of stored entries
  /// differs, FactorizationError if the numerical factorisation fails (the object is then unusable
  /// until a refactor succeeds).
  void refactor(const Matrix& a);

  std::size_t size() const override;
  SparseDirectMethod method() const;
  /// Nonzeros of the factorised matrix A (as stored: both triangles).
  std::size_t nonzeros() const;

  /// x = A^{-1} b.
  /// @param[in]  b  right-hand side, size() values
  /// @param[out] x  solution, size() values (must not alias b)
  void solve(const Vector& b, const Vector& x) const;
  /// X = A^{-1} B for several right-hand sides at once: B and X are (n, k), column-major
  /// (LayoutLeft), so that each right-hand side is contiguous as the backends need.
  void solve(const exec::View<double**, exec::LayoutLeft>& b,
             const exec::View<double**, exec::LayoutLeft>& x) const;
  /// y = A^{-1} x: the LinearOperator view (an exact preconditioner).
  void apply(const Vector& x, const Vector& y) const override { solve(x, y); }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// x = A^{-1} b by CHOLMOD, or by LU where CHOLMOD fails (A not positive definite past a limit
/// point, or not symmetric): the direct linear solve of the Newton solvers, which must go on
/// where the tangent is indefinite. False, with each method's failure in `why`, when both fail or
/// the solution is not finite.
bool solve_cholmod_or_lu(const SparseDirect::Matrix& a, const Vector& b, const Vector& x,
                         std::string& why);

}  // namespace ctrfe::solvers
