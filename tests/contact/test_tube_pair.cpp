// SPDX-License-Identifier: MIT
// The statics of tube-tube contact (docs/contact.md, "Statics: Newton with contact"): the gap
// gradient through the shells' DOFs (rotations included) and the condensed contact tangent against
// central finite differences, and the verification problem (docs/contact.md, "Verification
// problem: the bent pair"): a straight tube and a pre-curved tube, nested with a small clearance
// and clamped at a common base, settle to the stiffness-weighted curvature of beam theory,
// kappa = (EI_1 k_1 + EI_2 k_2) / (EI_1 + EI_2).

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <utility>
#include <vector>

#include "apps/verification/tube_pair_setup.hpp"
#include "contact/tube_pair_static.hpp"
#include "contact/tube_pair_system.hpp"
#include "core/mesh/tube_mesh.hpp"
#include "kernels/shell/shell_system.hpp"

namespace ctrfe::contact {

using namespace ctrfe::verification;  // the set-ups of apps/verification/tube_pair_*
namespace {

using kernels::ShellSystem;
using Vec3 = Eigen::Vector3d;
using Vector = TubePairSystem::Vector;
constexpr double kPi = std::numbers::pi;
const kernels::mitc4::Material kNitinol{50000.0, 0.3};

ShellSystem shell(const mesh::ShellMesh& m) { return make_shell(m, kNitinol); }

// ---------------------------------------------------------------------------------------------
// Linearisation: G = dg/du through the shells' DOFs, and the condensed contact tangent.

struct SmallPair {
  mesh::ShellMesh mo = quad4_tube(1.22, 0.22, 7.5, 0.0, 8, 6);  // bore 1.11, flats at 1.0255
  mesh::ShellMesh mi = quad4_tube(0.9, 0.2, 5.0, 0.0, 8, 4);    // outside 1.0: gap ~0.025 there
  ShellSystem so = shell(mo), si = shell(mi);
  TubePairOptions options;

  SmallPair() {
    // The closest-point gap, whose linearisation is exact: what these tests check (the normal
    // field's gap and its approximate linearisation: test_narrow_phase.cpp).
    options.projection.normal_field = false;
    options.eps_N = 1e-4;
    options.broad.search_radius = 0.2;
    // The inner nodes to the face centres: half a sector around, half an element plus one along.
    const Eigen::Matrix3d R = Eigen::AngleAxisd(kPi / 8.0, Vec3::UnitZ()).toRotationMatrix();
    for (std::size_t n = 0; n < mi.nodes(); ++n)
      si.move_node(n, R, Vec3::Zero(), Vec3(0.0, 0.0, 1.625));
    // A general state: random increments of both tubes.
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (ShellSystem* s : {&so, &si}) {
      Vector du("du", s->dofs());
      for (std::size_t k = 0; k < s->dofs(); ++k) du(k) = (k % 5 < 3 ? 0.003 : 0.01) * u(rng);
      s->update(du);
    }
  }
};

/// Perturbs global DOF j of the pair by h (a shell update of one component).
void perturb(TubePairSystem& pair, std::size_t j, double h) {
  Vector du("du", pair.dofs());
  du(j) = h;
  pair.update(du);
}

/// Central differences of every contact point's gap against its gradient row, over all DOFs;
/// the relative 2-norm error. The faces must not change under the perturbation.
double gap_gradient_error(TubePairSystem& pair) {
  const std::vector<ContactPoint> c0 = pair.contacts();
  const double h = 1e-6;
  double err = 0.0, ref = 0.0;
  for (std::size_t j = 0; j < pair.dofs(); ++j) {
    const TubePairSystem::State st = pair.save();
    perturb(pair, j, h);
    pair.update_contacts();
    const std::vector<ContactPoint> cp = pair.contacts();
    pair.restore(st);
    perturb(pair, j, -h);
    pair.update_contacts();
    const std::vector<ContactPoint> cm = pair.contacts();
    pair.restore(st);
    for (std::size_t i = 0; i < c0.size(); ++i) {
      EXPECT_EQ(cp[i].face, c0[i].face);
      EXPECT_EQ(cm[i].face, c0[i].face);
      if (!c0[i].found) continue;
      const double fd = (cp[i].gap - cm[i].gap) / (2 * h);
      double an = 0.0;
      for (int k = 0; k < c0[i].count; ++k)
        if (c0[i].dof[static_cast<std::size_t>(k)] == j)
          an += c0[i].grad[static_cast<std::size_t>(k)];
      err += (fd - an) * (fd - an);
      ref += an * an;
    }
  }
  return std::sqrt(err / ref);
}

TEST(TubePair, GapGradientMatchesFiniteDifferencesIncludingRotations) {
  SmallPair P;
  TubePairSystem pair(P.so, P.mo, P.si, P.mi, P.options);
  pair.update_contacts();
  const ContactSummary s0 = pair.summary(0.0);
  ASSERT_EQ(s0.found, static_cast<int>(P.mi.nodes()));  // every inner node inside the bore
  EXPECT_GT(s0.min_gap, 0.015);
  for (const ContactPoint& p : pair.contacts()) EXPECT_EQ(p.status, ProjectionStatus::inside);
  // Truncation (h^2 g''' ~ 1e-12) and round-off (1e-16 / h = 1e-10) against |G| ~ 1.
  EXPECT_LT(gap_gradient_error(pair), 1e-6);
}

// The symmetric option's second pass (the bore's nodes against the inner tube's outside faces):
// its gap rows, whose contactor is the bore (offset -t/2 along the outer tube's director) and
// whose face nodes are the inner tube's (+t/2), against central differences as above; the first
// pass unchanged.
TEST(TubePair, SymmetricPassGapGradientMatchesFiniteDifferences) {
  SmallPair P;
  P.options.symmetric = true;
  TubePairSystem pair(P.so, P.mo, P.si, P.mi, P.options);
  pair.update_contacts();
  int first = 0, second = 0;
  double min_second = 1.0;
  for (const ContactPoint& p : pair.contacts()) {
    if (!p.found) continue;
    (p.role == 0 ? first : second) += 1;
    if (p.role == 1) min_second = std::min(min_second, p.gap);
  }
  std::printf("  first pass %d contact points, second %d (smallest gap %.4f mm)\n", first, second,
              min_second);
  EXPECT_EQ(first, static_cast<int>(P.mi.nodes()));
  EXPECT_GT(second, 0);
  EXPECT_GT(min_second, 0.0);
  EXPECT_LT(gap_gradient_error(pair), 1e-6);
}

/// The contact tangent against central differences of the contact residual: (a) with the gap
/// rows frozen (what k_c G^T G includes), (b) the full derivative. Returns (a)'s and (b)'s relative
/// errors.
std::pair<double, double> contact_tangent_errors(bool geometric) {
  SmallPair P;
  P.options.geometric_stiffness = geometric;
  TubePairSystem pair(P.so, P.mo, P.si, P.mi, P.options);
  pair.update_contacts();
  pair.set_local_multipliers();  // lambda = eps_N / g: on w = 0, so k_c = eps_N / g^2
  const std::vector<ContactPoint> c0 = pair.contacts();
  const Eigen::MatrixXd Kc = Eigen::MatrixXd(pair.contact_tangent());
  const auto n = static_cast<long>(pair.dofs());
  // The contact residual r_c(u) = -sum_i lambda(g_i(u)) G_i^T with the multipliers solved locally.
  // (a) G_i frozen at the base state: what the tangent includes (d r_c = k_c G^T G du).
  // (b) G_i re-evaluated: the full derivative, whose difference from (a) is the geometric term
  //     -lambda dG/du left out of the tangent (reported, not asserted).
  auto frozen = [&](const std::vector<ContactPoint>& c) {
    Eigen::VectorXd r = Eigen::VectorXd::Zero(n);
    for (std::size_t i = 0; i < c0.size(); ++i) {
      const double lambda = P.options.eps_N / c[i].gap;
      for (int k = 0; k < c0[i].count; ++k)
        r(static_cast<long>(c0[i].dof[static_cast<std::size_t>(k)])) -=
            lambda * c0[i].grad[static_cast<std::size_t>(k)];
    }
    return r;
  };
  auto full = [&]() {
    Vector f("fc", pair.dofs());
    pair.local_contact_force(f);
    Eigen::VectorXd r(n);
    for (long k = 0; k < n; ++k) r(k) = -f(static_cast<std::size_t>(k));
    return r;
  };
  const double h = 1e-6;
  Eigen::MatrixXd Ffrozen(n, n), Ffull(n, n);
  for (long j = 0; j < n; ++j) {
    const TubePairSystem::State st = pair.save();
    perturb(pair, static_cast<std::size_t>(j), h);
    pair.update_contacts();
    const Eigen::VectorXd ap = frozen(pair.contacts()), bp = full();
    pair.restore(st);
    perturb(pair, static_cast<std::size_t>(j), -h);
    pair.update_contacts();
    const Eigen::VectorXd am = frozen(pair.contacts()), bm = full();
    pair.restore(st);
    Ffrozen.col(j) = (ap - am) / (2 * h);
    Ffull.col(j) = (bp - bm) / (2 * h);
  }
  const double rel = (Ffrozen - Kc).norm() / Kc.norm();
  const double rel_full = (Ffull - Kc).norm() / Kc.norm();
  std::printf(
      "contact tangent (geometric term %s) vs FD: frozen rows rel %.2e; full derivative "
      "rel %.2e\n",
      geometric ? "on" : "off", rel, rel_full);
  EXPECT_LT((Kc - Kc.transpose()).norm(), 1e-14 * Kc.norm());
  return {rel, rel_full};
}

// Without the geometric term the tangent is the frozen-row derivative to FD accuracy, and the full
// derivative differs by the omitted -lambda dG/du (lambda / R against lambda / g: g / R ~ 0.03
// here, measured 4.9 %); with it (TubePairOptions::geometric_stiffness) the tangent is the full
// derivative: 1e-5 (central differences h = 1e-6 of a residual whose scale is eps_N / g^2).
TEST(TubePair, ContactTangentMatchesFiniteDifferencesOfTheContactResidual) {
  const auto [frozen_off, full_off] = contact_tangent_errors(false);
  EXPECT_LT(frozen_off, 1e-5);
  // The omitted term is small against the retained one but not round-off.
  EXPECT_GT(full_off, 1e-3);
  EXPECT_LT(full_off, 0.2);
  const auto [frozen_on, full_on] = contact_tangent_errors(true);
  EXPECT_LT(full_on, 1e-5);
  EXPECT_GT(frozen_on, 1e-3);
}

// ---------------------------------------------------------------------------------------------
// Verification: a straight and a pre-curved tube, nested, clamped at the common base
// (apps/verification/tube_pair_setup.hpp builds and solves the pair; the suite's contact cases use
// it too).

BentPairResult check_bent_pair(bool outer_curved, bool symmetric = false, bool geometric = false) {
  const double length = 40.0, bend_radius = 150.0, clearance = 0.005, wall = 0.2;
  const auto t0 = std::chrono::steady_clock::now();
  BentPairSpec spec;
  spec.outer_curved = outer_curved;
  spec.length = length;
  spec.bend_radius = bend_radius;
  spec.clearance = clearance;
  spec.material = kNitinol;
  spec.symmetric = symmetric;
  spec.geometric_stiffness = geometric;
  const BentPairResult r = solve_bent_pair(spec);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const TubePairStaticReport& rep = r.report;
  std::printf(
      "%s curved: kappa %.6f 1/mm, beam theory %.6f (rel %+.3e); steps %d, cuts %d, "
      "Newton iterations %ld (",
      outer_curved ? "outer" : "inner", r.kappa_measured, r.kappa_beam,
      r.kappa_measured / r.kappa_beam - 1.0, rep.load_steps, rep.cuts, rep.iterations);
  for (int it : rep.iterations_per_step) std::printf(" %d", it);
  std::printf(
      " ); contact: %d of %d inner nodes found, %d active, min gap %.3e mm, max lambda "
      "%.3e N, max |w| %.1e; %.1f s\n",
      rep.contact.found, rep.contact.contactor_nodes, rep.contact.active, rep.contact.min_gap,
      rep.contact.max_lambda, rep.contact.max_constraint, seconds);
  EXPECT_TRUE(rep.converged) << rep.message;
  if (!rep.converged) return r;
  EXPECT_NEAR(r.kappa_measured / r.kappa_beam, 1.0, 0.03);
  EXPECT_GT(rep.contact.min_gap, -1e-3 * wall);
  // Every inner node off the clamped base ring has a contact point and a multiplier. (Base-ring
  // nodes sit on the outer tube's free base edge; some project outside it by round-off. They and
  // their faces' base nodes are clamped: their G rows vanish.)
  std::printf(
      "  inner nodes without a contact point: %d off the base ring, %d on it; %d nodes "
      "carry lambda > 1e-3 max lambda, %d of them in the middle half\n",
      r.lost_off_base, r.lost_on_base, r.carrying, r.carrying_middle);
  EXPECT_EQ(r.lost_off_base, 0);
  EXPECT_EQ(rep.contact.found - r.swapped_found + r.lost_on_base, r.inner_nodes);
  return r;
}

TEST(TubePair, StraightInnerInPrecurvedOuterTakesTheStiffnessWeightedCurvature) {
  check_bent_pair(true);
}

TEST(TubePair, PrecurvedInnerInStraightOuterTakesTheStiffnessWeightedCurvature) {
  check_bent_pair(false);
}

// The symmetric (two-pass) option: the outer tube's bore nodes against the inner tube's outside
// faces as well. On this mesh the bore's nodes sit at the facets' corners, facing the middle of
// the inner tube's faces 0.047 mm away (the two polygons' radii): they are found (within the
// 0.1 mm search radius) but carry only the barrier's far field, eps_N / g ~ 2e-4 N each, so the
// state is the one-pass state to within that: the curvature asserted within 0.1 % of the one-pass
// run's (and 3 % of beam theory, as above), no penetration in either pass.
TEST(TubePair, SymmetricContactKeepsTheStiffnessWeightedCurvature) {
  const BentPairResult one = check_bent_pair(true);
  const BentPairResult two = check_bent_pair(true, true);
  ASSERT_TRUE(two.report.converged);
  std::printf(
      "  symmetric: %d bore nodes with a contact point, min gap %.3e mm, sum lambda %.4e N; "
      "kappa %.7f vs one-pass %.7f (rel %+.2e)\n",
      two.swapped_found, two.swapped_min_gap, two.swapped_total_lambda, two.kappa_measured,
      one.kappa_measured, two.kappa_measured / one.kappa_measured - 1.0);
  EXPECT_GT(two.swapped_found, 0);
  EXPECT_GT(two.swapped_min_gap, 0.0);
  EXPECT_NEAR(two.kappa_measured / one.kappa_measured, 1.0, 1e-3);
}

// The geometric term (TubePairOptions::geometric_stiffness: the normal's variation, the exact
// tangent) changes the Newton path, not the solution: the pre-curved inner tube's curvature to
// 1e-6 of the first-order tangent's run. Iterations are printed, not asserted: on this problem the
// count is set by the barrier's gap-closing phase, and the first-order tangent already converges
// at the end almost quadratically (the omitted term is g / R ~ 5 % of the retained one). Measured:
// inner curved 77 -> 51 iterations, outer curved 43 -> 48; both end 1e-3 -> 3e-5 -> 3e-8 -> 2e-11
// (first-order) and 1e-3 -> 6e-5 -> 1e-7 -> 4e-11 (exact).
TEST(TubePair, GeometricStiffnessGivesTheSameSolution) {
  const BentPairResult first = check_bent_pair(false);
  const BentPairResult exact = check_bent_pair(false, false, true);
  ASSERT_TRUE(exact.report.converged);
  std::printf(
      "  inner curved: Newton %ld (first-order tangent) vs %ld (with the geometric term); "
      "kappa rel %+.2e\n",
      first.report.iterations, exact.report.iterations,
      exact.kappa_measured / first.kappa_measured - 1.0);
  for (const BentPairResult* r : {&first, &exact}) {
    std::printf("    last step's residuals:");
    for (double x : r->report.last_residuals) std::printf(" %.1e", x);
    std::printf("\n");
  }
  EXPECT_NEAR(exact.kappa_measured / first.kappa_measured, 1.0, 1e-6);
}

}  // namespace
}  // namespace ctrfe::contact
