// SPDX-License-Identifier: MIT
// Variable-block Jacobi and the two-level preconditioner: block inverses against dense ones, the
// failure reports, symmetry and positive definiteness of both two-level forms (formed densely),
// exactness of the balanced form on its coarse space (M A P = P; M = A^{-1} when P spans
// everything; one CG iteration when the solution lies in range(P)), the Galerkin product, reuse
// of the coarse analysis, thread independence, and the iteration cut on a 1D problem whose slow
// modes a piecewise-linear coarse space holds.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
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
using ctrfe::solvers::BlockStorage;
using ctrfe::solvers::Cg;
using ctrfe::solvers::CsrMatrix;
using ctrfe::solvers::CsrOperator;
using ctrfe::solvers::galerkin_product;
using ctrfe::solvers::Jacobi;
using ctrfe::solvers::KrylovParameters;
using ctrfe::solvers::LinearOperator;
using ctrfe::solvers::packed_block_size;
using ctrfe::solvers::PreconditionerError;
using ctrfe::solvers::TwoLevel;
using ctrfe::solvers::TwoLevelForm;
using ctrfe::solvers::VariableBlockJacobi;
using ctrfe::solvers::Vector;
using ctrfe::test::random_vector;
using ctrfe::test::to_eigen;
using ctrfe::test::to_view;
using Index = Eigen::Index;

class TwoLevelTest : public exec::test::ExecStateTest {};

Eigen::MatrixXd random_spd(Index n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixXd g(n, n);
  for (auto& v : g.reshaped()) v = u(rng);
  return g * g.transpose() + double(n) * Eigen::MatrixXd::Identity(n, n);
}

/// A sparse SPD matrix with a wide spread of eigenvalues: a 1D stiffness chain (tridiagonal, the
/// slow smooth modes) plus random symmetric couplings at distance 1 .. 3 and a diagonal shift.
CsrMatrix chain_matrix(Index n, double shift, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 0.2);
  std::vector<Eigen::Triplet<double>> t;
  auto spring = [&t](Index i, Index j, double c) {  // c (x_i - x_j)^2 / 2: keeps A SPD
    t.emplace_back(int(i), int(i), c);
    t.emplace_back(int(j), int(j), c);
    t.emplace_back(int(i), int(j), -c);
    t.emplace_back(int(j), int(i), -c);
  };
  for (Index i = 0; i < n; ++i) {
    t.emplace_back(int(i), int(i), shift);
    if (i + 1 < n) spring(i, i + 1, 1.0);
    for (Index d = 2; d <= 3 && i + d < n; ++d) spring(i, i + d, u(rng));
  }
  CsrMatrix a(n, n);
  a.setFromTriplets(t.begin(), t.end());
  return a;
}

/// Piecewise-linear hats on stations every `stride` rows (and the last row): the coarse space of
/// a 1D problem, as the rod stations are of a tube.
CsrMatrix hat_prolongation(Index n, Index stride) {
  std::vector<Index> st;
  for (Index k = 0; k < n; k += stride) st.push_back(k);
  if (st.back() != n - 1) st.push_back(n - 1);
  std::vector<Eigen::Triplet<double>> t;
  for (std::size_t i = 0; i + 1 < st.size(); ++i)
    for (Index k = st[i]; k < st[i + 1]; ++k) {
      const double w = double(k - st[i]) / double(st[i + 1] - st[i]);
      t.emplace_back(int(k), int(i), 1.0 - w);
      if (w > 0.0) t.emplace_back(int(k), int(i + 1), w);
    }
  t.emplace_back(int(n - 1), int(st.size() - 1), 1.0);
  CsrMatrix p(n, Index(st.size()));
  p.setFromTriplets(t.begin(), t.end());
  return p;
}

CsrMatrix random_prolongation(Index n, Index nc, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Eigen::Triplet<double>> t;
  for (Index j = 0; j < nc; ++j)
    for (Index i = 0; i < n; ++i)
      if ((i + 3 * j) % 5 == 0 || i == j) t.emplace_back(int(i), int(j), u(rng));
  CsrMatrix p(n, nc);
  p.setFromTriplets(t.begin(), t.end());
  return p;
}

/// The preconditioner as a dense matrix, column j = M e_j.
Eigen::MatrixXd dense_of(const LinearOperator& m) {
  const auto n = Index(m.size());
  Eigen::MatrixXd out(n, n);
  Vector e("e", m.size()), z("z", m.size());
  for (Index j = 0; j < n; ++j) {
    exec::deep_copy(e, 0.0);
    e(std::size_t(j)) = 1.0;
    m.apply(e, z);
    out.col(j) = to_eigen(z);
  }
  return out;
}

// --- VariableBlockJacobi -----------------------------------------------------------------------

TEST_F(TwoLevelTest, VariableBlockJacobiAppliesTheBlockInverses) {
  const std::vector<std::size_t> sizes = {3, 17, 1, 40, 8};
  std::vector<std::size_t> offsets = {0};
  for (std::size_t s : sizes) offsets.push_back(offsets.back() + s);
  const std::size_t n = offsets.back();
  exec::View<double*> values("values", packed_block_size(offsets));
  Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(Index(n), Index(n));
  std::size_t at = 0;
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    const auto s = Index(sizes[k]);
    const Eigen::MatrixXd b = random_spd(s, unsigned(10 + k));
    Eigen::Map<Eigen::MatrixXd>(values.data() + at, s, s) = b;
    dense.block(Index(offsets[k]), Index(offsets[k]), s, s) = b;
    at += sizes[k] * sizes[k];
  }
  const Eigen::VectorXd r = random_vector(n, 3);
  const Eigen::VectorXd expected = dense.llt().solve(r);
  for (BlockStorage storage :
       {BlockStorage::factor, BlockStorage::inverse, BlockStorage::factor_single}) {
    const VariableBlockJacobi<> m(offsets, values, storage);
    EXPECT_EQ(m.size(), n);
    EXPECT_EQ(m.num_blocks(), sizes.size());
    Vector z("z", n);
    m.apply(to_view(r), z);
    // Blocks of condition <= ~4: the double ways agree with a dense solve to a few ulp of the
    // result, the single-precision factor to a few float ulp.
    const double tol = storage == BlockStorage::factor_single ? 1e-6 : 1e-13;
    EXPECT_LE((to_eigen(z) - expected).norm(), tol * expected.norm()) << int(storage);
  }
  // The single-precision factor still gives an exactly symmetric, positive definite M.
  const VariableBlockJacobi<> single(offsets, values, BlockStorage::factor_single);
  const Eigen::MatrixXd ms = dense_of(single);
  EXPECT_LE((ms - ms.transpose()).cwiseAbs().maxCoeff(), 1e-15 * ms.cwiseAbs().maxCoeff());
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(ms).eigenvalues().minCoeff(), 0.0);
}

TEST_F(TwoLevelTest, DeflatedApplyIsTheApplyOfTheDeflatedResidual) {
  // z = S (r - A y) in one pass must be the two-pass result bit for bit (the same arithmetic).
  const Index n = 60, nc = 7;
  const std::vector<std::size_t> offsets = {0, 20, 45, 60};
  exec::View<double*> values("values", packed_block_size(offsets));
  std::size_t at = 0;
  for (std::size_t k = 0; k + 1 < offsets.size(); ++k) {
    const auto s = Index(offsets[k + 1] - offsets[k]);
    Eigen::Map<Eigen::MatrixXd>(values.data() + at, s, s) = random_spd(s, unsigned(20 + k));
    at += std::size_t(s * s);
  }
  const CsrMatrix a = random_prolongation(n, nc, 21);  // any n x nc sparse A
  const ctrfe::solvers::BlockColumns a_dev = ctrfe::solvers::block_columns(a, offsets, "a");
  const Eigen::VectorXd r = random_vector(std::size_t(n), 22),
                        y = random_vector(std::size_t(nc), 23);
  const Eigen::VectorXd deflated = r - Eigen::VectorXd(a * y);
  for (BlockStorage storage : {BlockStorage::factor, BlockStorage::factor_single}) {
    const VariableBlockJacobi<> m(offsets, values, storage);
    ASSERT_TRUE(m.can_deflate());
    Vector one("one", std::size_t(n)), two("two", std::size_t(n));
    Vector slots("slots", a_dev.num_slots());
    m.apply_deflated(to_view(r), a_dev, to_view(y), one, slots);
    m.apply(to_view(deflated), two);
    const Eigen::VectorXd z1 = to_eigen(one), z2 = to_eigen(two);
    for (Index i = 0; i < n; ++i) ASSERT_EQ(z1(i), z2(i)) << int(storage) << " row " << i;
    // The fused restriction is A^T z summed in another order: it agrees with Eigen's to the
    // a-priori bound of a dot product, |error| <= gamma_n |A|^T |z|, gamma_n = n u / (1 - n u),
    // doubled for the two orders.
    const Eigen::VectorXd restricted = to_eigen(slots);
    Eigen::VectorXd summed(nc);
    ctrfe::solvers::sum_slots(a_dev, restricted.data(), summed.data());
    const Eigen::VectorXd expected = a.transpose() * z1;
    const Eigen::VectorXd bound = Eigen::MatrixXd(a).cwiseAbs().transpose() * z1.cwiseAbs();
    const double u = std::numeric_limits<double>::epsilon() / 2, gamma = n * u / (1 - n * u);
    for (Index j = 0; j < nc; ++j)
      EXPECT_LE(std::abs(summed(j) - expected(j)), 2 * gamma * bound(j)) << "column " << j;
    // Without slots, the same z.
    Vector three("three", std::size_t(n));
    m.apply_deflated(to_view(r), a_dev, to_view(y), three);
    for (Index i = 0; i < n; ++i) ASSERT_EQ(to_eigen(three)(i), z1(i)) << "row " << i;
  }
  const VariableBlockJacobi<> inverse(offsets, values, BlockStorage::inverse);
  EXPECT_FALSE(inverse.can_deflate());
  Vector z("z", std::size_t(n));
  EXPECT_THROW(inverse.apply_deflated(to_view(r), a_dev, to_view(y), z), std::invalid_argument);
}

TEST_F(TwoLevelTest, VariableBlockJacobiNamesTheOffendingBlock) {
  const std::vector<std::size_t> offsets = {0, 4, 9, 12};
  exec::View<double*> values("values", packed_block_size(offsets));
  std::size_t at = 0;
  for (std::size_t k = 0; k + 1 < offsets.size(); ++k) {
    const auto s = Index(offsets[k + 1] - offsets[k]);
    Eigen::Map<Eigen::MatrixXd>(values.data() + at, s, s) = random_spd(s, unsigned(k));
    at += std::size_t(s * s);
  }
  VariableBlockJacobi<> m(offsets, values);
  // Block 1 (5 x 5, values 16 .. 40) made indefinite, then block 2 unsymmetric.
  exec::View<double*> bad("bad", values.size());
  exec::deep_copy(bad, values);
  bad(16) = -1e3;  // B_1(0, 0)
  try {
    m.update(bad);
    FAIL() << "indefinite block accepted";
  } catch (const PreconditionerError& e) {
    EXPECT_EQ(e.index(), 1u);
    EXPECT_NE(std::string(e.what()).find("positive definite"), std::string::npos) << e.what();
  }
  exec::deep_copy(bad, values);
  bad(41 + 1) += 0.5;  // B_2(1, 0) only
  try {
    m.update(bad);
    FAIL() << "unsymmetric block accepted";
  } catch (const PreconditionerError& e) {
    EXPECT_EQ(e.index(), 2u);
    EXPECT_NE(std::string(e.what()).find("symmetric"), std::string::npos) << e.what();
  }
  // The failed updates kept the good factors.
  Vector r("r", 12), z("z", 12);
  exec::deep_copy(r, 1.0);
  m.apply(r, z);
  for (std::size_t i = 0; i < 12; ++i) EXPECT_TRUE(std::isfinite(z(i)));
  EXPECT_THROW(VariableBlockJacobi<>({0, 3, 3}, values), std::invalid_argument);
}

// --- TwoLevel ----------------------------------------------------------------------------------

TEST_F(TwoLevelTest, BothFormsAreSymmetricPositiveDefinite) {
  const Index n = 60;
  const CsrMatrix a = chain_matrix(n, 1e-3, 5);
  const CsrOperator<> op(a);
  const Jacobi<> smoother(op.diagonal());
  const CsrMatrix p = random_prolongation(n, 7, 6);
  const CsrMatrix ap = a * p;
  for (TwoLevelForm form : {TwoLevelForm::additive, TwoLevelForm::balanced}) {
    const TwoLevel<> m(smoother, p, ap, form);
    EXPECT_EQ(m.coarse_size(), 7u);
    const Eigen::MatrixXd md = dense_of(m);
    // Symmetric to rounding: M is formed by products in different orders on either side.
    EXPECT_LE((md - md.transpose()).cwiseAbs().maxCoeff(), 1e-12 * md.cwiseAbs().maxCoeff())
        << to_string(form);
    const Eigen::VectorXd eig =
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (md + md.transpose())).eigenvalues();
    EXPECT_GT(eig.minCoeff(), 1e-8 * eig.maxCoeff()) << to_string(form);
  }
  // Balanced is exact on the coarse space: M A P = P (Q A P = P and (I - A Q) A P = 0).
  const TwoLevel<> m(smoother, p, ap);
  const Eigen::MatrixXd mdense = dense_of(m);
  const Eigen::MatrixXd pd = Eigen::MatrixXd(p);
  const Eigen::MatrixXd map = mdense * (Eigen::MatrixXd(a) * pd);
  EXPECT_LE((map - pd).cwiseAbs().maxCoeff(), 1e-9 * pd.cwiseAbs().maxCoeff());
}

TEST_F(TwoLevelTest, BalancedIsTheInverseWhenTheCoarseSpaceSpansEverything) {
  const Index n = 30;
  const Eigen::MatrixXd ad = random_spd(n, 8);
  const CsrMatrix a = ad.sparseView();
  const CsrOperator<> op(a);
  const Jacobi<> smoother(op.diagonal());
  // A dense invertible P: range(P) is the whole space, so Q = A^{-1} and I - A Q = 0.
  const Eigen::MatrixXd pd = random_spd(n, 9);
  const CsrMatrix p = pd.sparseView();
  const TwoLevel<> m(smoother, p, a * p);
  const Eigen::MatrixXd md = dense_of(m);
  const Eigen::MatrixXd inverse = ad.inverse();
  EXPECT_LE((md - inverse).cwiseAbs().maxCoeff(), 1e-10 * inverse.cwiseAbs().maxCoeff());
  // ... and CG is done after one iteration.
  const Eigen::VectorXd b = random_vector(std::size_t(n), 10);
  Vector x("x", std::size_t(n));
  const auto res = Cg<>(KrylovParameters{.relative_tolerance = 1e-10}).solve(op, m, to_view(b), x);
  EXPECT_TRUE(res.converged) << res.reason;
  EXPECT_EQ(res.iterations, 1u);
}

TEST_F(TwoLevelTest, OneCgIterationWhenTheSolutionLiesInTheCoarseSpace) {
  const Index n = 200;
  const CsrMatrix a = chain_matrix(n, 1e-4, 11);
  const CsrOperator<> op(a);
  const Jacobi<> smoother(op.diagonal());
  const CsrMatrix p = hat_prolongation(n, 10);
  const TwoLevel<> m(smoother, p, a * p);
  const Eigen::VectorXd c = random_vector(std::size_t(p.cols()), 12);
  const Eigen::VectorXd x_true = p * c;
  const Eigen::VectorXd b = a * x_true;
  Vector x("x", std::size_t(n));
  // M b = Q b + (I - Q A) S (b - A x*) = x*: the first CG step is the solution.
  const auto res = Cg<>(KrylovParameters{.relative_tolerance = 1e-10}).solve(op, m, to_view(b), x);
  EXPECT_TRUE(res.converged) << res.reason;
  EXPECT_EQ(res.iterations, 1u);
  EXPECT_LE((to_eigen(x) - x_true).norm(), 1e-9 * x_true.norm());
}

TEST_F(TwoLevelTest, CoarseSpaceOfTheSlowModesCutsCgIterations) {
  // A long chain: Jacobi-CG needs O(n) iterations (condition ~ n^2); the hats hold the smooth,
  // slow modes, which leaves the smoother the fast ones.
  const Index n = 2000;
  const CsrMatrix a = chain_matrix(n, 1e-7, 13);
  const CsrOperator<> op(a);
  const Jacobi<> smoother(op.diagonal());
  const CsrMatrix p = hat_prolongation(n, 8);
  const Eigen::VectorXd b = random_vector(std::size_t(n), 14);
  const KrylovParameters params{.relative_tolerance = 1e-8, .max_iterations = 20000};
  Vector x("x", std::size_t(n));
  const auto plain = Cg<>(params).solve(op, smoother, to_view(b), x);
  ASSERT_TRUE(plain.converged) << plain.reason;
  std::size_t its[2] = {0, 0};
  int k = 0;
  for (TwoLevelForm form : {TwoLevelForm::additive, TwoLevelForm::balanced}) {
    const TwoLevel<> m(smoother, p, a * p, form);
    exec::deep_copy(x, 0.0);
    const auto res = Cg<>(params).solve(op, m, to_view(b), x);
    ASSERT_TRUE(res.converged) << res.reason;
    const Eigen::VectorXd r = b - a * to_eigen(x);
    EXPECT_LE(r.norm(), 1.1e-8 * b.norm()) << to_string(form);
    its[k++] = res.iterations;
  }
  std::printf("Jacobi-CG %zu iterations, two-level additive %zu, balanced %zu\n", plain.iterations,
              its[0], its[1]);
  EXPECT_LT(10 * its[0], plain.iterations);
  EXPECT_LT(10 * its[1], plain.iterations);
  EXPECT_LE(its[1], its[0]);
}

TEST_F(TwoLevelTest, GalerkinProductMatchesTheSparseProduct) {
  const Index n = 80;
  const CsrMatrix a = chain_matrix(n, 0.1, 15);
  const CsrMatrix p = random_prolongation(n, 9, 16);
  const CsrMatrix expected = a * p;
  const CsrMatrix ap = galerkin_product(CsrOperator<>(a), p);
  EXPECT_LE((Eigen::MatrixXd(ap) - Eigen::MatrixXd(expected)).cwiseAbs().maxCoeff(),
            1e-14 * Eigen::MatrixXd(expected).cwiseAbs().maxCoeff());
  EXPECT_THROW(galerkin_product(CsrOperator<>(a), random_prolongation(n - 1, 3, 1)),
               std::invalid_argument);
}

TEST_F(TwoLevelTest, UpdateKeepsTheCoarseAnalysisAndFollowsTheValues) {
  const Index n = 120;
  CsrMatrix a = chain_matrix(n, 1e-3, 17);
  const CsrMatrix p = hat_prolongation(n, 6);
  const CsrOperator<> op(a);
  const Jacobi<> smoother(op.diagonal());
  TwoLevel<> m(smoother, p, a * p);
  EXPECT_EQ(m.coarse_analyses(), 1u);
  a *= 3.0;  // same pattern, new values: M must follow (its coarse part scales by 1/3)
  m.update(p, a * p);
  EXPECT_EQ(m.coarse_analyses(), 1u);
  const Eigen::MatrixXd pd(p);
  const Eigen::MatrixXd map = dense_of(m) * (Eigen::MatrixXd(a) * pd);
  EXPECT_LE((map - pd).cwiseAbs().maxCoeff(), 1e-9 * pd.cwiseAbs().maxCoeff());
  EXPECT_THROW(m.update(random_prolongation(n - 1, 3, 1), random_prolongation(n - 1, 3, 1)),
               std::invalid_argument);
  // A column of zeros makes A_c singular.
  Eigen::VectorXd keep = Eigen::VectorXd::Ones(p.cols());
  keep(3) = 0.0;
  const CsrMatrix p0 = p * keep.asDiagonal();
  EXPECT_THROW(m.update(p0, a * p0), PreconditionerError);
}

TEST_F(TwoLevelTest, ApplyDoesNotDependOnTheThreadCount) {
  // Every product gathers by row and the coarse solve runs on one thread: bitwise equal results.
  const Index n = 3000;
  const CsrMatrix a = chain_matrix(n, 1e-4, 18);
  const CsrMatrix p = hat_prolongation(n, 16);
  const Eigen::VectorXd r = random_vector(std::size_t(n), 19);
  std::vector<std::size_t> offsets;
  for (std::size_t o = 0; o < std::size_t(n); o += 30) offsets.push_back(o);
  offsets.push_back(std::size_t(n));
  exec::View<double*> values("values", packed_block_size(offsets));
  const Eigen::MatrixXd ad(a);
  std::size_t at = 0;
  for (std::size_t k = 0; k + 1 < offsets.size(); ++k) {
    const auto s = Index(offsets[k + 1] - offsets[k]);
    Eigen::Map<Eigen::MatrixXd>(values.data() + at, s, s) =
        ad.block(Index(offsets[k]), Index(offsets[k]), s, s);
    at += std::size_t(s * s);
  }
  Eigen::VectorXd z[2];
  for (int threads : {1, 2}) {
    exec::initialize(threads);
    const VariableBlockJacobi<> smoother(offsets, values);
    const TwoLevel<> m(smoother, p, a * p);
    Vector out("z", std::size_t(n));
    m.apply(to_view(r), out);
    z[threads - 1] = to_eigen(out);
  }
  EXPECT_EQ((z[0] - z[1]).cwiseAbs().maxCoeff(), 0.0);
}

}  // namespace
