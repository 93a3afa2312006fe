// SPDX-License-Identifier: MIT
// The linear solvers of the tube-pair Newton solve and the penalty law beside the constraint
// function (docs/contact.md, "Solvers: condensed, saddle point, penalty"), on a small version of
// the verification problem of tests/contact/test_tube_pair.cpp: a straight inner tube in a
// pre-curved outer one, 10 mm of overlap (8 + 9 MITC4 rings of 16), clamped at the common base.
// The set-up uses that test's helpers (apps/verification/tube_pair_setup.hpp) on a smaller pair.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "apps/verification/tube_pair_setup.hpp"
#include "contact/tube_pair_static.hpp"
#include "contact/tube_pair_system.hpp"
#include "core/mesh/tube_mesh.hpp"
#include "core/solvers/sparse_direct.hpp"
#include "kernels/shell/shell_system.hpp"

namespace ctrfe::contact {

using namespace ctrfe::verification;  // the set-ups of apps/verification/tube_pair_*
namespace {

using kernels::ShellSystem;
using Vec3 = Eigen::Vector3d;
using Vector = TubePairSystem::Vector;
constexpr double kPi = std::numbers::pi;
const kernels::mitc4::Material kNitinol{50000.0, 0.3};

struct SolverRun {
  TubePairStaticReport report;
  double seconds = 0.0;
  double kappa = 0.0;
  Eigen::VectorXd x;                // current positions, outer nodes then inner, xyz
  std::vector<double> lambda, gap;  // per inner node (0 / +inf without a contact point)
  std::vector<double> k_times_g;    // per inner node: k_i ||G_i||_2 (multiplier sensitivity)
  double sigma_min = 0.0;           // smallest eigenvalue of the final condensed tangent
  double force_scale = 0.0;
};

constexpr double kLength = 10.0, kBendRadius = 150.0, kClearance = 0.005;
constexpr int kCirc = 16;

/// Straight inner (length 10 mm: 8 rings of elements) in a pre-curved outer (12.5 mm, 9), both
/// clamped at s = 0, the outer's precurvature released from the straight state over mu in [0, 1].
/// length = 40 is the verification problem's first case (test_tube_pair.cpp).
SolverRun run(TubePairLinearSolver solver, ContactLaw law, double k_p, bool smallest_eigenvalue,
              SaddlePreconditioner pc = SaddlePreconditioner::schur_diagonal,
              double length = kLength) {
  const double ro = 1.22, to = 0.22, ti = 0.2;
  const double ri = (ro - to / 2) * std::cos(kPi / kCirc) - kClearance - ti / 2;
  const double lo = length + 2.5;
  const auto n_in = static_cast<int>(std::lround(length / 1.25));
  const auto n_out = static_cast<int>(std::lround(lo / 1.25)) - 1;
  const mesh::ShellMesh mo = quad4_tube(ro, to, lo, kBendRadius, kCirc, n_out);
  mesh::ShellMesh mi = quad4_tube(ri, ti, length, 0.0, kCirc, n_in);
  turn_rings(mi, {Segment{SegmentKind::straight, length, 0.0}}, ri, kPi / kCirc);
  ShellSystem so = make_shell(mo, kNitinol);
  ShellSystem si = make_shell(mi, kNitinol);
  clamp_base(so, mo);
  clamp_base(si, mi);
  straighten(so, mo, {Segment{SegmentKind::curved, lo, kBendRadius}});

  TubePairOptions options;
  options.eps_N = 1e-5;
  options.broad.search_radius = 0.1;
  options.law = law;
  options.penalty_stiffness = k_p;
  TubePairSystem pair(so, mo, si, mi, options);
  pair.evaluate(false);
  Vector f0("f0", pair.dofs());
  pair.internal_force(f0);
  for (std::size_t k = 0; k < pair.dofs(); ++k)
    if (pair.is_fixed(k)) f0(k) = 0.0;
  auto load = [&](double mu, const Vector& f) {
    for (std::size_t k = 0; k < f.size(); ++k) f(k) = (1.0 - mu) * f0(k);
  };
  TubePairStaticOptions opt;
  opt.load_steps = 2;
  opt.max_iterations = 60;
  opt.grow_iterations = 60;
  opt.linear_solver = solver;
  opt.penalty_step_limit = 0.002;
  opt.saddle_preconditioner = pc;
  SolverRun out;
  const auto t0 = std::chrono::steady_clock::now();
  out.report = solve_tube_pair_static(pair, load, {}, opt);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.force_scale = out.report.force_scale;

  std::vector<Vec3> centroids;
  for (int k = n_in / 4; k <= 3 * n_in / 4; ++k) {
    Vec3 c = Vec3::Zero();
    for (int j = 0; j < kCirc; ++j) c += si.position(static_cast<std::size_t>(k * kCirc + j));
    centroids.push_back(c / kCirc);
  }
  out.kappa = fitted_curvature(centroids);
  out.x.resize(3 * static_cast<long>(so.nodes() + si.nodes()));
  for (std::size_t n = 0; n < so.nodes(); ++n)
    out.x.segment<3>(3 * static_cast<long>(n)) = so.position(n);
  for (std::size_t n = 0; n < si.nodes(); ++n)
    out.x.segment<3>(3 * static_cast<long>(so.nodes() + n)) = si.position(n);
  for (const ContactPoint& p : pair.contacts()) {
    out.lambda.push_back(p.found ? p.lambda : 0.0);
    out.gap.push_back(p.found ? p.gap : INFINITY);
    double g2 = 0.0;
    for (int k = 0; k < p.count; ++k)
      g2 += p.grad[static_cast<std::size_t>(k)] * p.grad[static_cast<std::size_t>(k)];
    out.k_times_g.push_back(p.found ? p.cf.stiffness() * std::sqrt(g2) : 0.0);
  }
  if (smallest_eigenvalue) {
    // Inverse iteration on the final condensed tangent (SPD): ||K^{-1} v|| -> 1 / sigma_min.
    pair.evaluate(true);
    const solvers::SparseDirect K(pair.assemble(), solvers::SparseDirectMethod::cholmod);
    Vector v("v", pair.dofs()), w("w", pair.dofs());
    for (std::size_t k = 0; k < pair.dofs(); ++k) v(k) = pair.is_fixed(k) ? 0.0 : 1.0;
    double growth = 0.0;
    for (int it = 0; it < 60; ++it) {
      double nv = 0.0;
      for (std::size_t k = 0; k < pair.dofs(); ++k) nv += v(k) * v(k);
      nv = std::sqrt(nv);
      for (std::size_t k = 0; k < pair.dofs(); ++k) v(k) /= nv;
      K.solve(v, w);
      growth = 0.0;
      for (std::size_t k = 0; k < pair.dofs(); ++k) growth += w(k) * w(k);
      growth = std::sqrt(growth);
      for (std::size_t k = 0; k < pair.dofs(); ++k) v(k) = w(k);
    }
    out.sigma_min = 1.0 / growth;
  }
  return out;
}

const char* name(TubePairLinearSolver s) {
  switch (s) {
    case TubePairLinearSolver::direct:
      return "condensed, direct (CHOLMOD)";
    case TubePairLinearSolver::cg_block_jacobi:
      return "condensed, CG + 5x5 block Jacobi";
    case TubePairLinearSolver::saddle_direct:
      return "saddle point, LU";
    case TubePairLinearSolver::saddle_minres:
      return "saddle point, MINRES + block diag.";
  }
  return "?";
}

void print(const char* label, const SolverRun& r) {
  const TubePairStaticReport& rep = r.report;
  std::printf(
      "  %-36s: converged %d, Newton %ld (steps %d, cuts %d), linear solves %d, Krylov %ld "
      "(max %ld per solve), kappa %.7f, min gap %.3e, max lambda %.4f N, %.2f s (linear %.2f "
      "s)\n",
      label, rep.converged ? 1 : 0, rep.iterations, rep.load_steps, rep.cuts, rep.linear_solves,
      rep.krylov_iterations, rep.max_krylov_iterations, r.kappa, rep.contact.min_gap,
      rep.contact.max_lambda, r.seconds, rep.linear_seconds);
}

TEST(TubePairSolvers, CondensedAndSaddlePointDirectAndKrylovReachTheSameState) {
  const SolverRun ref =
      run(TubePairLinearSolver::direct, ContactLaw::constraint_function, 0.0, true);
  print(name(TubePairLinearSolver::direct), ref);
  ASSERT_TRUE(ref.report.converged) << ref.report.message;
  // Two converged states u_a, u_b with residuals of norm <= tol F each differ by
  // du ~ K_T^{-1} (r_a - r_b): ||du||_2 <= 2 tol F / sigma_min(K_T) (to first order; the
  // tangent lacks the geometric contact term, O(g / R) of the contact part). A factor 10 for
  // that and for the inverse iteration's estimate of sigma_min. The multipliers lambda_i =
  // eps_N / g_i then differ by k_i |G_i du| <= k_i ||G_i|| ||du||.
  const double tol_u = 10.0 * 2.0 * 1e-8 * ref.force_scale / ref.sigma_min;
  std::printf("  force scale %.4e, sigma_min(K_T) %.4e -> position tolerance %.3e mm\n",
              ref.force_scale, ref.sigma_min, tol_u);
  for (TubePairLinearSolver s :
       {TubePairLinearSolver::cg_block_jacobi, TubePairLinearSolver::saddle_direct,
        TubePairLinearSolver::saddle_minres}) {
    const SolverRun r = run(s, ContactLaw::constraint_function, 0.0, false);
    print(name(s), r);
    ASSERT_TRUE(r.report.converged) << name(s) << ": " << r.report.message;
    const double du = (r.x - ref.x).norm();
    double dl = 0.0, dl_bound = 0.0, worst = 0.0;
    for (std::size_t i = 0; i < ref.lambda.size(); ++i) {
      const double d = std::abs(r.lambda[i] - ref.lambda[i]);
      const double bound = ref.k_times_g[i] * tol_u + 1e-12 * ref.report.contact.max_lambda;
      dl = std::max(dl, d);
      dl_bound = std::max(dl_bound, bound);
      worst = std::max(worst, d / bound);
      EXPECT_LE(d, bound) << name(s) << ": node " << i;
    }
    std::printf(
        "    vs direct: ||x - x_ref|| = %.3e mm (tol %.3e), max |lambda - lambda_ref| = %.3e N "
        "(largest bound %.3e, worst ratio %.2e)\n",
        du, tol_u, dl, dl_bound, worst);
    EXPECT_LE(du, tol_u) << name(s);
  }
}

// The brief's plain choice for the multiplier rows, 1 / |A_jj| = w_g / w_lambda, against the Schur
// diagonal (the default): at a closed contact A_jj = -w_lambda / w_g ~ -eps_N / lambda^2 ~ -1e-7,
// so the plain scaling over-weights those rows by ~1e7 against G B^{-1} G^T.
TEST(TubePairSolvers, SaddleMinresWithThePlainMultiplierDiagonal) {
  const SolverRun ref =
      run(TubePairLinearSolver::direct, ContactLaw::constraint_function, 0.0, true);
  const double tol_u = 10.0 * 2.0 * 1e-8 * ref.force_scale / ref.sigma_min;  // as above
  const SolverRun r = run(TubePairLinearSolver::saddle_minres, ContactLaw::constraint_function, 0.0,
                          false, SaddlePreconditioner::diagonal);
  print("saddle point, MINRES, 1/|diag| rows", r);
  ASSERT_TRUE(r.report.converged) << r.report.message;
  std::printf("    vs direct: ||x - x_ref|| = %.3e mm (tol %.3e)\n", (r.x - ref.x).norm(), tol_u);
  EXPECT_LE((r.x - ref.x).norm(), tol_u);
}

TEST(TubePairSolvers, PenaltyPenetrationScalesLikeOneOverStiffness) {
  const SolverRun ref =
      run(TubePairLinearSolver::direct, ContactLaw::constraint_function, 0.0, false);
  print("constraint function, direct", ref);
  ASSERT_TRUE(ref.report.converged) << ref.report.message;
  const double k1 = 1e4, k2 = 1e5;
  std::vector<SolverRun> runs;
  for (double k : {k1, k2}) {
    runs.push_back(run(TubePairLinearSolver::direct, ContactLaw::penalty, k, k == k2));
    const SolverRun& r = runs.back();
    char label[64];
    std::snprintf(label, sizeof label, "penalty k_p = %.0e, direct", k);
    print(label, r);
    ASSERT_TRUE(r.report.converged) << label << ": " << r.report.message;
    std::printf("    largest penetration %.4e mm, kappa - kappa_constraint = %+.3e (rel %+.3e)\n",
                r.report.contact.max_penetration, r.kappa - ref.kappa, r.kappa / ref.kappa - 1);
  }
  const double ratio =
      runs[0].report.contact.max_penetration / runs[1].report.contact.max_penetration;
  std::printf("  penetration ratio %.4f for a stiffness ratio %.1f\n", ratio, k2 / k1);
  EXPECT_GT(runs[1].report.contact.max_penetration, 0.0);
  EXPECT_NEAR(ratio / (k2 / k1), 1.0, 0.2);
  EXPECT_LT(std::abs(runs[1].kappa - ref.kappa), std::abs(runs[0].kappa - ref.kappa));
  // The penalty law through the saddle-point form (open nodes: w_g = 0, decoupled rows): the same
  // state as the condensed form, within the tolerance derived in the first test.
  const double tol_u = 10.0 * 2.0 * 1e-8 * runs[1].force_scale / runs[1].sigma_min;
  for (TubePairLinearSolver s :
       {TubePairLinearSolver::saddle_direct, TubePairLinearSolver::saddle_minres}) {
    const SolverRun r = run(s, ContactLaw::penalty, k2, false);
    print(name(s), r);
    ASSERT_TRUE(r.report.converged) << name(s) << ": " << r.report.message;
    std::printf(
        "    vs condensed direct: ||x - x_ref|| = %.3e mm (tol %.3e), penetration %.4e mm\n",
        (r.x - runs[1].x).norm(), tol_u, r.report.contact.max_penetration);
    EXPECT_LE((r.x - runs[1].x).norm(), tol_u) << name(s);
  }
}

// The four linear solvers on the verification problem itself (40 mm, 16 x 32 + 16 x 33 MITC4,
// 5,360 DOFs). Disabled (minutes of CG/MINRES); run with --gtest_also_run_disabled_tests.
TEST(TubePairSolvers, DISABLED_FullVerificationProblem) {
  const SolverRun ref = run(TubePairLinearSolver::direct, ContactLaw::constraint_function, 0.0,
                            false, SaddlePreconditioner::schur_diagonal, 40.0);
  print(name(TubePairLinearSolver::direct), ref);
  ASSERT_TRUE(ref.report.converged) << ref.report.message;
  for (TubePairLinearSolver s :
       {TubePairLinearSolver::cg_block_jacobi, TubePairLinearSolver::saddle_direct,
        TubePairLinearSolver::saddle_minres}) {
    const SolverRun r = run(s, ContactLaw::constraint_function, 0.0, false,
                            SaddlePreconditioner::schur_diagonal, 40.0);
    print(name(s), r);
    EXPECT_TRUE(r.report.converged) << name(s) << ": " << r.report.message;
    double dl = 0.0;
    for (std::size_t i = 0; i < ref.lambda.size(); ++i)
      dl = std::max(dl, std::abs(r.lambda[i] - ref.lambda[i]));
    std::printf("    vs direct: ||x - x_ref|| = %.3e mm, max |lambda - lambda_ref| = %.3e N\n",
                (r.x - ref.x).norm(), dl);
  }
}

}  // namespace
}  // namespace ctrfe::contact
