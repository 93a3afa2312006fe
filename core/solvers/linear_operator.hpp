// SPDX-License-Identifier: MIT
#pragma once
/// @file linear_operator.hpp
/// The one contract the solvers need from a matrix, `y = A x`, plus three small operators that
/// satisfy it: the identity (the "no preconditioner" preconditioner), a dense matrix and a CSR
/// sparse matrix. The last two exist for tests and as assembled reference operators beside the
/// matrix-free shell operator; the engine itself never forms a global matrix (DESIGN.md 6).
///
/// The contract follows MFEM's `Operator::Mult` and Ginkgo's `LinOp::apply`: an operator is square,
/// of size n, and maps a Vector x to a Vector y = A x; nothing else (no transpose, no entries) is
/// asked of it. Krylov solvers, preconditioners and the sparse direct solver all implement it, so a
/// preconditioner is just another operator, z = M r with M ~ A^{-1}.
///
/// Operators that dispatch kernels are templated on the execution space (Kokkos style); the
/// default, exec::DefaultExecutionSpace, follows whatever exec::initialize chose at run time.

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <cstddef>
#include <stdexcept>
#include <string>

#include "core/exec/execution_space.hpp"
#include "core/exec/parallel.hpp"
#include "core/exec/view.hpp"
#include "core/solvers/csr_view.hpp"

namespace ctrfe::solvers {

/// A solver vector: n doubles, shared-ownership View (copies share data, as in Kokkos).
using Vector = exec::View<double*>;

/// A square linear operator y = A x of size n.
///
/// Contract for implementations:
/// - `apply` overwrites y (it does not add to it) and reads x only;
/// - x and y are distinct Views of size() values each (they must not alias: matrix-free operators
///   gather from x while they scatter into y);
/// - `apply` is const and may be called any number of times; it must be deterministic for a given
///   backend and thread count (the solvers' reproducibility rests on it).
class LinearOperator {
 public:
  virtual ~LinearOperator() = default;
  /// Number of rows (= columns) n.
  virtual std::size_t size() const = 0;
  /// y = A x.
  /// @param[in]  x  input vector, size() values
  /// @param[out] y  output vector, size() values, overwritten
  virtual void apply(const Vector& x, const Vector& y) const = 0;
};

/// Throws std::invalid_argument unless x and y both have op.size() values and do not alias.
/// Every apply() in this module calls it: a size mismatch is a programming error, caught at the
/// API boundary rather than as a silent out-of-bounds read in a kernel.
inline void check_conformant(const LinearOperator& op, const Vector& x, const Vector& y,
                             const char* who) {
  const std::size_t n = op.size();
  if (x.size() != n || y.size() != n)
    throw std::invalid_argument(std::string(who) + ": operator of size " + std::to_string(n) +
                                " applied to x of size " + std::to_string(x.size()) +
                                " into y of size " + std::to_string(y.size()));
  if (n > 0 && x.data() == y.data())
    throw std::invalid_argument(std::string(who) + ": x and y alias (apply needs two vectors)");
}

/// The identity, y = x: the preconditioner of an unpreconditioned solve. Costs one vector copy
/// (n reads, n writes).
template <class ExecSpace = exec::DefaultExecutionSpace>
class IdentityOperator final : public LinearOperator {
 public:
  explicit IdentityOperator(std::size_t n) : n_(n) {}
  std::size_t size() const override { return n_; }
  void apply(const Vector& x, const Vector& y) const override {
    check_conformant(*this, x, y, "IdentityOperator::apply");
    exec::parallel_for(
        "identity::apply", exec::RangePolicy<ExecSpace>(0, n_),
        CTRFE_LAMBDA(x, y)(std::size_t i) { y(i) = x(i); });
  }

 private:
  std::size_t n_;
};

/// A dense square matrix as an operator (tests only: n^2 storage). y_i = sum_j A_ij x_j, one row
/// per parallel iteration, the sum in column order (so the result does not depend on threads).
template <class ExecSpace = exec::DefaultExecutionSpace>
class DenseOperator final : public LinearOperator {
 public:
  /// @param[in] a  a square matrix; copied
  explicit DenseOperator(Eigen::MatrixXd a) : a_(std::move(a)) {
    if (a_.rows() != a_.cols()) throw std::invalid_argument("DenseOperator: matrix is not square");
    const auto n = static_cast<std::size_t>(a_.rows());
    device_ = exec::View<double**>("dense::matrix", n, n);
    const auto host = exec::create_mirror_view(device_);
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < n; ++j)
        host(i, j) = a_(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
    exec::deep_copy(device_, host);
  }
  std::size_t size() const override { return static_cast<std::size_t>(a_.rows()); }
  void apply(const Vector& x, const Vector& y) const override {
    check_conformant(*this, x, y, "DenseOperator::apply");
    const exec::View<double**> a = device_;
    const std::size_t n = size();
    exec::parallel_for(
        "dense::apply", exec::RangePolicy<ExecSpace>(0, n),
        CTRFE_LAMBDA(a, n, x, y)(std::size_t i) {
          double s = 0.0;
          for (std::size_t j = 0; j < n; ++j) s += a(i, j) * x(j);
          y(i) = s;
        });
  }
  const Eigen::MatrixXd& matrix() const { return a_; }

 private:
  Eigen::MatrixXd a_;            // host copy (matrix())
  exec::View<double**> device_;  // what apply reads
};

/// A compressed-sparse-row matrix as an operator: the assembled reference beside a matrix-free
/// operator, and the test matrices of the solver tests.
///
/// apply: one row per parallel iteration, y_i = sum_k val_k x_{col_k} over the row's entries in
/// storage order (deterministic, independent of threads). Memory per apply: 12 bytes per nonzero
/// (value + 32-bit column index) + 4 bytes per row (row pointer) + the gathers of x + 8n written.
template <class ExecSpace = exec::DefaultExecutionSpace>
class CsrOperator final : public LinearOperator {
 public:
  using Matrix = Eigen::SparseMatrix<double, Eigen::RowMajor>;

  /// @param[in] a  a square sparse matrix; copied and compressed
  explicit CsrOperator(Matrix a) : a_(std::move(a)) {
    if (a_.rows() != a_.cols()) throw std::invalid_argument("CsrOperator: matrix is not square");
    a_.makeCompressed();
    device_ = to_device(a_, "csr::matrix");
  }
  std::size_t size() const override { return static_cast<std::size_t>(a_.rows()); }
  void apply(const Vector& x, const Vector& y) const override {
    check_conformant(*this, x, y, "CsrOperator::apply");
    const exec::View<int*> row_ptr = device_.row_ptr, col = device_.col;
    const exec::View<double*> val = device_.val;
    exec::parallel_for(
        "csr::apply", exec::RangePolicy<ExecSpace>(0, size()),
        CTRFE_LAMBDA(row_ptr, col, val, x, y)(std::size_t i) {
          y(i) = row_times(row_ptr, col, val, x, i);
        });
  }

  /// The diagonal a_ii (zero where the row stores none): the input of Jacobi.
  Vector diagonal() const {
    Vector d("csr::diagonal", size());
    const auto host = exec::create_mirror_view(d);
    for (std::size_t i = 0; i < size(); ++i)
      host(i) = a_.coeff(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(i));
    exec::deep_copy(d, host);
    return d;
  }

  /// The b x b diagonal blocks, shaped (block, b, b): block k holds rows and columns
  /// [k b, (k + 1) b). The input of BlockJacobi. Throws std::invalid_argument unless b divides n.
  exec::View<double***> block_diagonal(std::size_t b) const {
    if (b == 0 || size() % b != 0)
      throw std::invalid_argument("CsrOperator::block_diagonal: block size " + std::to_string(b) +
                                  " does not divide n = " + std::to_string(size()));
    exec::View<double***> blocks("csr::block_diagonal", size() / b, b, b);
    const auto host = exec::create_mirror_view(blocks);
    for (Eigen::Index r = 0; r < a_.outerSize(); ++r)
      for (Matrix::InnerIterator it(a_, r); it; ++it) {
        const auto i = static_cast<std::size_t>(it.row());
        const auto j = static_cast<std::size_t>(it.col());
        if (i / b == j / b) host(i / b, i % b, j % b) += it.value();
      }
    exec::deep_copy(blocks, host);
    return blocks;
  }

  const Matrix& matrix() const { return a_; }

 private:
  Matrix a_;        // host copy (matrix(), diagonal(), block_diagonal())
  CsrView device_;  // what apply reads
};

}  // namespace ctrfe::solvers
