// SPDX-License-Identifier: MIT
// The operators, preconditioners and Krylov solvers with their data in checked device memory
// (memory_space.hpp): a host access to device data outside a dispatch or deep_copy would fault,
// so a solve that finishes proves that these modules reach device data only through kernels and
// mirrors, as a GPU build needs. Each solve is run twice, host memory and checked device, on two
// threads: the answers must be bitwise equal (the same kernels in the same order), and the true
// residual ||b - A x||, computed independently with Eigen on the host, must meet the solver's
// tolerance (a factor 10 over it allows the recursive residual's drift, krylov.hpp).
// The allocation guard (tests/support) is linked in: a kernel that allocates aborts the program.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <cstddef>
#include <functional>
#include <vector>

#include "core/exec/execution_space.hpp"
#include "core/exec/view.hpp"
#include "core/solvers/krylov.hpp"
#include "core/solvers/linear_operator.hpp"
#include "core/solvers/preconditioners.hpp"
#include "core/solvers/two_level.hpp"
#include "tests/core/backend_fixture.hpp"
#include "tests/solvers/vector_helpers.hpp"

namespace {

namespace exec = ctrfe::exec;
namespace solvers = ctrfe::solvers;
using solvers::CsrMatrix;
using solvers::Vector;
using Index = Eigen::Index;
using ctrfe::test::random_vector;
using ctrfe::test::to_eigen;
using ctrfe::test::to_view;

constexpr double kTolerance = 1e-10;

/// A 2D diffusion operator on an m x m grid: a spring of stiffness 1 .. 3 on every grid edge and
/// a small shift, so SPD, n = m^2.
CsrMatrix grid_matrix(Index m) {
  std::vector<Eigen::Triplet<double>> t;
  const auto spring = [&t](int i, int j, double c) {  // c (x_i - x_j)^2 / 2
    t.emplace_back(i, i, c);
    t.emplace_back(j, j, c);
    t.emplace_back(i, j, -c);
    t.emplace_back(j, i, -c);
  };
  const auto id = [m](Index i, Index j) { return int(i * m + j); };
  for (Index i = 0; i < m; ++i)
    for (Index j = 0; j < m; ++j) {
      const double c = 1.0 + 0.5 * double((i * 7 + j * 3) % 5);
      t.emplace_back(id(i, j), id(i, j), 0.01);
      if (i + 1 < m) spring(id(i, j), id(i + 1, j), c);
      if (j + 1 < m) spring(id(i, j), id(i, j + 1), c);
    }
  CsrMatrix a(m * m, m * m);
  a.setFromTriplets(t.begin(), t.end());
  return a;
}

/// Piecewise-constant aggregates of `size` consecutive rows: a coarse space for TwoLevel.
CsrMatrix aggregates(Index n, Index size) {
  std::vector<Eigen::Triplet<double>> t;
  for (Index i = 0; i < n; ++i) t.emplace_back(int(i), int(i / size), 1.0);
  CsrMatrix p(n, (n + size - 1) / size);
  p.setFromTriplets(t.begin(), t.end());
  return p;
}

/// x from solver.solve(op, m, b, x) from x = 0, on the host; the solve must converge.
template <class Solver>
Eigen::VectorXd solved(Solver&& solver, const solvers::LinearOperator& op,
                       const solvers::LinearOperator& m, const Eigen::VectorXd& b) {
  Vector x("x", op.size());
  const auto r = solver.solve(op, m, to_view(b), x);
  EXPECT_TRUE(r.converged) << r.reason;
  return to_eigen(x);
}

/// One solve: builds the operator and preconditioner in the current memory mode, solves, returns
/// x on the host.
using Solve = std::function<Eigen::VectorXd(const CsrMatrix&, const Eigen::VectorXd&)>;

struct Outcome {
  Eigen::VectorXd host, checked;
};

class CheckedDeviceSolvers : public exec::test::ExecStateTest {
 protected:
  void SetUp() override {
    ExecStateTest::SetUp();
    a_ = grid_matrix(20);  // n = 400
    b_ = random_vector(std::size_t(a_.rows()), 7);
  }
  Outcome both(const Solve& solve) {
    Outcome o;
    exec::initialize(2);
    o.host = solve(a_, b_);
    exec::initialize({.threads = 2, .checked_device = true});
    o.checked = solve(a_, b_);
    exec::initialize(2);
    return o;
  }
  void expect_solved(const Outcome& o) {
    ASSERT_EQ(o.host.size(), b_.size());
    ASSERT_EQ(o.checked.size(), b_.size());
    for (Index i = 0; i < b_.size(); ++i) ASSERT_EQ(o.checked(i), o.host(i)) << "row " << i;
    const double r = (b_ - a_ * o.checked).norm();
    EXPECT_LE(r, 10.0 * kTolerance * b_.norm());
  }
  CsrMatrix a_;
  Eigen::VectorXd b_;
};

solvers::KrylovParameters parameters() {
  return {.relative_tolerance = kTolerance, .max_iterations = 2000};
}

TEST_F(CheckedDeviceSolvers, CgWithJacobi) {
  expect_solved(both([](const CsrMatrix& a, const Eigen::VectorXd& b) {
    const solvers::CsrOperator<> op(a);
    const solvers::Jacobi<> m(op.diagonal());
    return solved(solvers::Cg<>(parameters()), op, m, b);
  }));
}

TEST_F(CheckedDeviceSolvers, PipelinedCgWithBlockJacobi) {
  expect_solved(both([](const CsrMatrix& a, const Eigen::VectorXd& b) {
    const solvers::CsrOperator<> op(a);
    const solvers::BlockJacobi<> m(op.block_diagonal(4));
    return solved(solvers::PipelinedCg<>(parameters()), op, m, b);
  }));
}

TEST_F(CheckedDeviceSolvers, MinresWithBlockJacobi) {
  expect_solved(both([](const CsrMatrix& a, const Eigen::VectorXd& b) {
    const solvers::CsrOperator<> op(a);
    const solvers::BlockJacobi<> m(op.block_diagonal(4));
    return solved(solvers::Minres<>(parameters()), op, m, b);
  }));
}

TEST_F(CheckedDeviceSolvers, GmresWithLuBlockJacobiOnADenseOperator) {
  expect_solved(both([](const CsrMatrix& a, const Eigen::VectorXd& b) {
    const solvers::DenseOperator<> op{Eigen::MatrixXd(a)};
    const solvers::CsrOperator<> csr(a);
    const solvers::BlockJacobi<> m(
        csr.block_diagonal(5),
        solvers::BlockJacobiParameters{.factorization = solvers::BlockFactorization::lu});
    // A short restart: every live device allocation is re-protected per dispatch (a test
    // mode's cost), and GMRES(m) holds m + 2 vectors.
    solvers::KrylovParameters p = parameters();
    p.restart = 15;
    return solved(solvers::Gmres<>(p), op, m, b);
  }));
}

/// The variable blocks: rows [offsets[k], offsets[k+1]) of A, packed block after block.
exec::View<double*> packed_blocks(const CsrMatrix& a, const std::vector<std::size_t>& offsets) {
  exec::View<double*> values("values", solvers::packed_block_size(offsets));
  const auto h = exec::create_mirror_view(values);
  const Eigen::MatrixXd dense(a);
  std::size_t at = 0;
  for (std::size_t k = 0; k + 1 < offsets.size(); ++k) {
    const auto s = Index(offsets[k + 1] - offsets[k]);
    Eigen::Map<Eigen::MatrixXd>(h.data() + at, s, s) =
        dense.block(Index(offsets[k]), Index(offsets[k]), s, s);
    at += std::size_t(s * s);
  }
  exec::deep_copy(values, h);
  return values;
}

TEST_F(CheckedDeviceSolvers, CgWithTwoLevelOverVariableBlocksInEveryStorage) {
  for (const auto storage : {solvers::BlockStorage::factor, solvers::BlockStorage::factor_single,
                             solvers::BlockStorage::inverse})
    for (const auto form : {solvers::TwoLevelForm::balanced, solvers::TwoLevelForm::additive}) {
      SCOPED_TRACE(int(storage) * 10 + int(form));
      expect_solved(both([=](const CsrMatrix& a, const Eigen::VectorXd& b) {
        const solvers::CsrOperator<> op(a);
        std::vector<std::size_t> offsets{0};
        for (std::size_t s = 7; offsets.back() < op.size(); s = s % 13 + 5)
          offsets.push_back(std::min(op.size(), offsets.back() + s));
        const solvers::VariableBlockJacobi<> smoother(offsets, packed_blocks(a, offsets), storage);
        const CsrMatrix p = aggregates(a.rows(), 20);
        solvers::TwoLevel<> m(smoother, p, a * p, form);
        m.update(p, CsrMatrix(1.0 * (a * p)));  // the refill path: device gathers and A_c
        return solved(solvers::Cg<>(parameters()), op, m, b);
      }));
    }
}

TEST_F(CheckedDeviceSolvers, GalerkinProductMatchesTheSparseProduct) {
  // galerkin_product applies the operator to P's columns through mirrors.
  const CsrMatrix p = aggregates(a_.rows(), 25);
  exec::initialize({.threads = 2, .checked_device = true});
  const CsrMatrix ap = solvers::galerkin_product(solvers::CsrOperator<>(a_), p);
  exec::initialize(2);
  const Eigen::MatrixXd expected = Eigen::MatrixXd(a_ * p);
  EXPECT_LE((Eigen::MatrixXd(ap) - expected).cwiseAbs().maxCoeff(),
            1e-14 * expected.cwiseAbs().maxCoeff());
}

}  // namespace
