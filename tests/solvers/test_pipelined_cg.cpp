// SPDX-License-Identifier: MIT
// Pipelined CG and single-reduction CG (krylov.hpp): they converge where Cg does, to the same
// tolerance in the true residual, and one iteration is exactly three dispatches (pipelined: M w,
// A m and the fused update) or four (single-reduction: the fused update, M r, A u and the dots)
// when A and M are one dispatch each — counted with exec::dispatch_count(), not timed.
#include <gtest/gtest.h>

#include <Eigen/SparseCore>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <vector>

#include "core/exec/execution_space.hpp"
#include "core/exec/parallel.hpp"
#include "core/exec/view.hpp"
#include "core/solvers/krylov.hpp"
#include "core/solvers/linear_operator.hpp"
#include "core/solvers/preconditioners.hpp"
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

/// A 1D chain of springs of stiffness 1 .. 2 with couplings at distance 2 and a shift 1e-3:
/// SPD with a condition number near 4e3 at n = 600, so CG needs some hundred iterations.
CsrMatrix chain(Index n) {
  std::vector<Eigen::Triplet<double>> t;
  const auto spring = [&t](int i, int j, double c) {
    t.emplace_back(i, i, c);
    t.emplace_back(j, j, c);
    t.emplace_back(i, j, -c);
    t.emplace_back(j, i, -c);
  };
  for (int i = 0; i < int(n); ++i) {
    t.emplace_back(i, i, 1e-3);
    if (i + 1 < n) spring(i, i + 1, 1.0 + double(i % 7) / 7.0);
    if (i + 2 < n) spring(i, i + 2, 0.1);
  }
  CsrMatrix a(n, n);
  a.setFromTriplets(t.begin(), t.end());
  return a;
}

Vector random_view(std::size_t n, unsigned seed) { return to_view(random_vector(n, seed)); }

class PipelinedCgTest : public exec::test::ExecStateTest {
 protected:
  void SetUp() override {
    ExecStateTest::SetUp();
    exec::initialize(2);
  }
};

/// Solver (a CG variant) against Cg on the chain at each tolerance: both converge, the true
/// residual of Solver's answer is within 10 x the tolerance (the recursive residual drifts from
/// the true one, krylov.hpp: a factor 10 allows it at these iteration counts), and the counts
/// agree to rounding (the same Krylov iterates in exact arithmetic; Ghysels & Vanroose report
/// the same counts to within a few percent on their test matrices).
template <class Solver>
void converges_where_cg_does(std::initializer_list<double> tolerances) {
  const CsrMatrix a = chain(600);
  const solvers::CsrOperator<> op(a);
  const solvers::BlockJacobi<> m(op.block_diagonal(3));
  const Vector b = random_view(op.size(), 3);
  for (const double tol : tolerances) {
    SCOPED_TRACE(tol);
    const solvers::KrylovParameters p{.relative_tolerance = tol, .max_iterations = 5000};
    Vector x_cg("x_cg", op.size()), x_v("x_v", op.size());
    const auto cg = solvers::Cg<>(p).solve(op, m, b, x_cg);
    const auto v = Solver(p).solve(op, m, b, x_v);
    ASSERT_TRUE(cg.converged) << cg.reason;
    ASSERT_TRUE(v.converged) << v.reason;
    const Eigen::VectorXd bh = to_eigen(b);
    EXPECT_LE((bh - a * to_eigen(x_v)).norm(), 10.0 * tol * bh.norm());
    EXPECT_LE((bh - a * to_eigen(x_cg)).norm(), 10.0 * tol * bh.norm());
    EXPECT_LE(v.iterations, cg.iterations + cg.iterations / 20 + 2);
    EXPECT_GE(v.iterations + v.iterations / 20 + 2, cg.iterations);
  }
}

TEST_F(PipelinedCgTest, ConvergesWhereCgDoesInTheTrueResidual) {
  converges_where_cg_does<solvers::PipelinedCg<>>({1e-6, 1e-8, 1e-10});
}

TEST_F(PipelinedCgTest, SingleReductionCgConvergesWhereCgDoesInTheTrueResidual) {
  // Carson et al. 2018: its attainable accuracy is Cg's to within a small factor: down to 1e-12.
  converges_where_cg_does<solvers::SingleReductionCg<>>({1e-6, 1e-8, 1e-10, 1e-12});
}

TEST_F(PipelinedCgTest, OneIterationIsThreeDispatches) {
  const CsrMatrix a = chain(600);
  const solvers::CsrOperator<> op(a);                    // apply: one dispatch
  const solvers::BlockJacobi<> m(op.block_diagonal(3));  // apply: one dispatch
  const Vector b = random_view(op.size(), 5);
  const solvers::KrylovParameters p{.relative_tolerance = 1e-8, .max_iterations = 5000};
  Vector x("x", op.size());
  solvers::PipelinedCg<> pcg(p);
  const std::uint64_t before = exec::dispatch_count();
  const auto r = pcg.solve(op, m, b, x);
  const std::uint64_t used = exec::dispatch_count() - before;
  ASSERT_TRUE(r.converged) << r.reason;
  ASSERT_GT(r.iterations, 50u);
  // Set-up: ||b||, A x and b - A x, M r, A u, the three dots = 6.
  EXPECT_EQ(used, 6 + 3 * r.iterations);

  // Cg on the same system, for comparison: A, M and 4 of its own per iteration ((p, A p); x, r
  // and ||r|| fused; (r, z); p), the last iteration stopping after the fused update; set-up
  // ||b||, A x, b - A x, ||r||, M r, (r, z), p = z.
  Vector x_cg("x_cg", op.size());
  const std::uint64_t cg_before = exec::dispatch_count();
  const auto rc = solvers::Cg<>(p).solve(op, m, b, x_cg);
  const std::uint64_t cg_used = exec::dispatch_count() - cg_before;
  ASSERT_TRUE(rc.converged);
  EXPECT_EQ(cg_used, 7 + 6 * (rc.iterations - 1) + 3);
}

TEST_F(PipelinedCgTest, SingleReductionCgIterationIsFourDispatchesTwoOfItsOwn) {
  const CsrMatrix a = chain(600);
  const solvers::CsrOperator<> op(a);                    // apply: one dispatch
  const solvers::BlockJacobi<> m(op.block_diagonal(3));  // apply: one dispatch
  const Vector b = random_view(op.size(), 5);
  const solvers::KrylovParameters p{.relative_tolerance = 1e-8, .max_iterations = 5000};
  Vector x("x", op.size());
  const std::uint64_t before = exec::dispatch_count();
  const auto r = solvers::SingleReductionCg<>(p).solve(op, m, b, x);
  const std::uint64_t used = exec::dispatch_count() - before;
  ASSERT_TRUE(r.converged) << r.reason;
  ASSERT_GT(r.iterations, 50u);
  // Set-up: ||b||, A x, b - A x, ||r||, M r, A u, the dots = 7; each iteration the fused update,
  // then (unless converged) M r, A u and the dots.
  EXPECT_EQ(used, 7 + 4 * (r.iterations - 1) + 1);
}

TEST_F(PipelinedCgTest, SingleReductionCgReportsAnIndefiniteOperatorAndPreconditioner) {
  CsrMatrix a = chain(50);
  a.coeffRef(10, 10) = -5.0;
  const solvers::CsrOperator<> op(a);
  const solvers::IdentityOperator<> identity(op.size());
  Vector x("x", op.size());
  const auto r = solvers::SingleReductionCg<>().solve(op, identity, random_view(op.size(), 9), x);
  EXPECT_FALSE(r.converged);
  EXPECT_NE(r.reason.find("not positive definite"), std::string::npos) << r.reason;
  // M = -I: (r, M r) < 0 at once.
  const CsrMatrix good = chain(50);
  const solvers::CsrOperator<> spd(good);
  CsrMatrix minus(50, 50);
  minus.setIdentity();
  minus *= -1.0;
  const solvers::CsrOperator<> negative(minus);
  Vector y("y", spd.size());
  const auto q = solvers::SingleReductionCg<>().solve(spd, negative, random_view(spd.size(), 4), y);
  EXPECT_FALSE(q.converged);
  EXPECT_FALSE(q.reason.empty());
}

TEST_F(PipelinedCgTest, ReportsAnIndefiniteOperator) {
  CsrMatrix a = chain(50);
  a.coeffRef(10, 10) = -5.0;
  const solvers::CsrOperator<> op(a);
  const solvers::IdentityOperator<> m(op.size());
  Vector x("x", op.size());
  const auto r = solvers::PipelinedCg<>().solve(op, m, random_view(op.size(), 9), x);
  EXPECT_FALSE(r.converged);
  EXPECT_NE(r.reason.find("not positive definite"), std::string::npos) << r.reason;
}

}  // namespace
