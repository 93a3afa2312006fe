// SPDX-License-Identifier: MIT
// Two nested tubes in contact in the time integrators (contact/tube_pair_dynamics.hpp):
// the contact damping of eq. (14) and the regularised friction at a prescribed relative velocity
// against their formulas written out (not through contact_laws), their tangents against finite
// differences; a free-free collision that conserves linear momentum and is made inelastic by the
// damping; and an inner tube dragged along a straight outer one against friction, whose base
// reaction is mu times the normal force. The set-ups are
// apps/verification/tube_pair_dynamic_cases.hpp's (shared with `ctrfe verify`).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "apps/verification/tube_pair_dynamic_cases.hpp"

namespace ctrfe::contact {

using namespace ctrfe::verification;  // the set-ups of apps/verification/tube_pair_*
namespace {

// 1. Eq. (14) and the friction law at a prescribed relative velocity. The inner tube pressed
// against the bore (F = 2 N: 72 nodes with a contact point, gaps from 1e-5 to the clearance),
// at rest; its rate vector set to a rigid translation V (every inner node, its rotation rates 0),
// the outer tube's to 0, so that every contact point's relative velocity is V. Then on the inner
// tube the dissipative forces total, written here from the paper's eq. (14) and Coulomb's law
// (not through contact_laws):
//   sum_i s(g_i) (C_N (n_i . V) n_i + C_T (V - (n_i . V) n_i)) + mu lambda_i V_T,i / sqrt(|V_T,i|^2
//   + eps_T^2),
// and the outer tube the opposite (the face weights sum to -1). Anisotropic C_N != C_T so that the
// split along n is tested. Asserted to 1e-12 relative (sums of a few dozen terms). The damping
// tangent against central differences of damping_force at that velocity, along random
// directions: 1e-6 relative (the differences' truncation, h = 1e-6 |V|, on a force whose
// curvature scale is eps_T); assemble() and block_diagonal() against apply(), for the damping and
// for the stiffness with the geometric term (geometric_stiffness on) and the normal field's
// rate (normal_rate_stiffness on).
TEST(TubePairDynamics, DissipationIsEquation14PlusCoulombAtAPrescribedVelocity) {
  const DissipationResult r = check_dissipation(DissipationSpec{});
  std::printf(
      "  %d contact points, %d damped; force on the inner tube (%.6e, %.6e, %.6e) N, expected "
      "(%.6e, %.6e, %.6e), on the outer (%.6e, %.6e, %.6e)\n",
      r.found, r.damped, r.on_inner.x(), r.on_inner.y(), r.on_inner.z(), r.expected.x(),
      r.expected.y(), r.expected.z(), r.on_outer.x(), r.on_outer.y(), r.on_outer.z());
  std::printf(
      "  damping tangent: |C x - FD| / |C x| = %.2e, |assembled - applied| %.2e, blocks "
      "%.2e\n",
      r.tangent_error, r.assembled_error, r.block_error);
  EXPECT_GE(r.found, 20);
  EXPECT_GE(r.damped, 4);
  EXPECT_LE((r.on_inner - r.expected).norm(), 1e-12 * r.expected.norm());
  EXPECT_LE((r.on_outer + r.expected).norm(), 1e-12 * r.expected.norm());
  EXPECT_LE(r.tangent_error, 1e-6);
  EXPECT_LE(r.assembled_error, 1e-12);
  EXPECT_LE(r.block_error, 1e-12);
  // The stiffness with the geometric term: assembled, applied and by blocks agree (round-off).
  std::printf("  stiffness: |assembled - applied| %.2e, blocks %.2e\n", r.stiffness_apply_error,
              r.stiffness_block_error);
  EXPECT_LE(r.stiffness_apply_error, 1e-10);
  EXPECT_LE(r.stiffness_block_error, 1e-12);
}

// The contact law's residual at convergence, max_i |lambda_i - eps_N / g_i| relative to the
// largest multiplier (CollisionResult::law_error): the primal-dual iteration converges only when
// ||sum_i (lambda^_i - lambda_i) G_i^T|| is within Newton's tolerance (1e-8 and 1e-9 of the force
// scale here), and the scale (membrane and inertia forces) is within 1e4 of the largest
// multiplier in these set-ups. The barrier iteration satisfies the law at every iterate (0).
constexpr double kLawError = 1e-4;

std::string iteration_name(const ::testing::TestParamInfo<ContactIteration>& p) {
  return p.param == ContactIteration::barrier ? "Barrier" : "PrimalDual";
}

void print(const CollisionSpec& spec, const CollisionResult& c) {
  std::printf(
      "  v0 %.0f mm/s, c %.0e N s/mm^3: momentum error %.2e, min gap %.3e mm, relative velocity "
      "after %.6f v0, energy %.4e -> %.4e N mm (damping work %.4e), law error %.2e, cuts %ld, "
      "Newton %ld\n",
      spec.v0, spec.damping, c.max_momentum_error, c.min_gap, c.relative_velocity_end / spec.v0,
      c.energy0, c.energy_end, c.damping_work, c.law_error, c.report.cuts,
      c.report.newton_iterations);
}

// Contact damping per unit area: the resultant of eq. (14) over an inner tube sliding at V
// inside the bore, every node damped, is c_T V times the contact surface's area, on a coarse and
// a fine mesh alike. The surface is the faceted prism of the mesh, n_circ flats of width
// 2 r sin(pi / n_circ) over the tube's length (a closed form, to round-off); with the per-node
// coefficients eq. (14) had before, the 16-around mesh's resultant would be twice the 8-around
// one's (as many nodes per ring), with this law it is their areas' ratio (1.09 here: the two
// meshes' inner radii differ by the bore's cos(pi / n_circ), which the set-up keeps).
TEST(TubePairDynamics, ContactDampingIsAForcePerUnitAreaOnEveryMesh) {
  for (const int n_circ : {8, 16}) {
    DampingResultantSpec spec;
    spec.n_circ = n_circ;
    const DampingResultant r = damping_resultant(spec);
    ASSERT_EQ(r.found, r.inner_nodes) << n_circ;
    ASSERT_EQ(r.damped, r.inner_nodes) << n_circ;
    const double facets =
        n_circ * 2.0 * r.outside_radius * std::sin(std::numbers::pi / n_circ) * r.inner_length;
    EXPECT_NEAR(r.contactor_area, facets, 1e-12 * facets) << n_circ;
    const double expected = spec.damping * spec.speed * facets;
    EXPECT_NEAR(r.on_inner.z(), expected, 1e-12 * expected) << n_circ;
    EXPECT_NEAR(r.on_inner.x(), 0.0, 1e-12 * expected) << n_circ;
    EXPECT_NEAR(r.on_inner.y(), 0.0, 1e-12 * expected) << n_circ;
  }
}

// 2. A free-free collision. The contact forces are internal: the contactor's force lambda n and
// the face's -N_a lambda n sum to zero (sum N_a = 1), as do the damping's B^T F, and the shells'
// internal forces are translation invariant (their translational rows of K sum to zero). So each
// Newton iterate after the first satisfies the momentum balance exactly, whatever the residual
// elsewhere, and the total linear momentum sum M v is conserved by Bathe's sub-steps to rounding:
// asserted to 1e-10 of P0 (measured 1.4e-14). No contact point ever reaches g <= 0 (evaluate would
// reject it). Without damping the tubes bounce apart (relative velocity reversed, measured
// -0.52 v0: the rest of the energy is in the shells' vibrations, which Bathe's scheme damps); with
// c_N = c_T = 1e-4 N s/mm^3 (C = c A_i ~ 1e-4 N s/mm per node, A_i ~ 0.98 mm^2; time constant m_red
// / (C n_contact) ~ 5e-5 s against the encounter's ~3e-4 s) the collision is inelastic: relative
// velocity afterwards below 0.05 v0 (measured 1e-3), and the energy (KE + U + the barrier's) lost
// equals the damping's work to 1 % (measured 2e-4: the soft encounter excites little that the
// scheme would dissipate itself).
// Both of TubePairDynamics' iterations solve the same equations (the condensed barrier; the
// primal-dual one, whose multipliers satisfy the law only at convergence): each run passes the
// checks above; the primal-dual one satisfies the contact law at every accepted step to kLawError
// (below); and both give the same collision: each step stops within Newton's tolerance (1e-8 of
// the force scale) of the same discrete solution, so over the 40 steps the relative velocity
// after agrees to far below the 1e-4 v0 asserted (measured: identical to 1e-6 v0).
TEST(TubePairDynamics, FreeCollisionConservesMomentumAndDampingMakesItInelastic) {
  CollisionSpec spec;
  const double v0 = spec.v0;
  std::vector<CollisionResult> elastic, damped;
  for (ContactIteration iteration : {ContactIteration::barrier, ContactIteration::primal_dual}) {
    spec.iteration = iteration;
    spec.damping = 0.0;
    elastic.push_back(free_collision(spec));
    print(spec, elastic.back());
    spec.damping = 1e-4;
    damped.push_back(free_collision(spec));
    print(spec, damped.back());
  }
  for (const std::vector<CollisionResult>* runs : {&elastic, &damped})
    for (const CollisionResult& c : *runs) {
      EXPECT_TRUE(c.report.completed) << c.report.message;
      EXPECT_LE(c.max_momentum_error, 1e-10);
      EXPECT_GT(c.min_gap, 0.0);
      EXPECT_LE(c.law_error, kLawError);
    }
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_LT(elastic[k].relative_velocity_end, -0.3 * v0);
    EXPECT_LT(std::abs(damped[k].relative_velocity_end), 0.05 * v0);
    EXPECT_GT(damped[k].damping_work, 0.0);
    EXPECT_NEAR(damped[k].energy0 - damped[k].energy_end, damped[k].damping_work,
                1e-2 * damped[k].damping_work);
  }
  EXPECT_NEAR(elastic[1].relative_velocity_end, elastic[0].relative_velocity_end, 1e-4 * v0);
  EXPECT_NEAR(damped[1].relative_velocity_end, damped[0].relative_velocity_end, 1e-4 * v0);
}

// 3. Coulomb sliding. The inner tube, pressed against the bore by a lateral dead load F = 2 N at
// its tip (N = sum lambda ~ 1.2 N over the free contactor nodes), is dragged out along the axis
// by its clamped base at V = 1 mm/s (after a smooth start over 0.05 s), friction mu = 0.2 with
// eps_T = 1e-3 V. Sliding steadily, the axial pull on the base R_z (the inner shell's internal
// force at the base ring) balances the friction mu sum lambda_i v_T,z / |v_T| plus the axial
// components of the normal forces (the bore's faces tilt under the load: the frictionless slide
// of test_tube_contact_mechanics.cpp measured R_z / N = 1.2-1.4e-3) and the tube's inertia
// (constant velocity: ~0). Asserted: R_z / (mu N) within 1 % of 1 at every step after the start
// (the frictionless share 0.7 % of mu N; the regularisation's 1 - |v_T| / q = 5e-7), and
// R_z - (friction's axial total, from the contact points) within 3e-3 N (the normal forces'
// axial share, ~2e-3 N). Penetration none (the constraint function's g > 0). For both
// iterations, the primal-dual one's contact law to kLawError.
class DraggedInnerTube : public ::testing::TestWithParam<ContactIteration> {};

TEST_P(DraggedInnerTube, FeelsMuTimesTheNormalForce) {
  DragSpec spec;
  spec.iteration = GetParam();
  const DragResult r = drag_against_friction(spec);
  ASSERT_TRUE(r.report.completed) << r.report.message;
  double worst_ratio = 0.0, worst_balance = 0.0;
  for (const DragSample& s : r.sliding) {
    const double ratio = s.base_pull / (spec.friction * s.normal_force);
    worst_ratio = std::max(worst_ratio, std::abs(ratio - 1.0));
    worst_balance = std::max(worst_balance, std::abs(s.base_pull - s.friction_z));
    std::printf(
        "  t %.3f: R_z %.5f N, mu N %.5f N (N %.4f), R_z / (mu N) %.5f, R_z - friction "
        "%+.2e N, Newton %d, min gap %.2e mm\n",
        s.time, s.base_pull, spec.friction * s.normal_force, s.normal_force, ratio,
        s.base_pull - s.friction_z, s.newton, s.min_gap);
  }
  std::printf("  %zu sliding steps, cuts %ld, Newton %ld\n", r.sliding.size(), r.report.cuts,
              r.report.newton_iterations);
  EXPECT_GE(r.sliding.size(), 15u);
  EXPECT_LE(worst_ratio, 1e-2);
  EXPECT_LE(worst_balance, 3e-3);
  EXPECT_GT(r.min_gap_end, 0.0);
  std::printf("  law error %.2e\n", r.law_error);
  EXPECT_LE(r.law_error, kLawError);
}

INSTANTIATE_TEST_SUITE_P(TubePairDynamics, DraggedInnerTube,
                         ::testing::Values(ContactIteration::barrier,
                                           ContactIteration::primal_dual),
                         iteration_name);

// 4. A bad state reported, not passed in silence: the inner tube of test 3 (frictionless here)
// dragged out at 5 mm/s until its distal ring, which carries the largest contact forces (the
// lateral load's reaction at the tip), leaves the bore at the outer tube's free end. The ring's
// nodes then have no contact point (they project outside every bore face, off its free edge):
// TubePairDynamics::last_changes() reports them lost at the step in which their z passes the
// bore's end, with the multiplier they carried, and as unprojected while the broad phase still
// gives them faces. The run goes on (the load moves to the next ring; no penetration).
// Asserted: a step with >= 8 lost points (the ring) whose largest carried multiplier was > 1e-2 N
// and belongs to a distal-ring node, within one step of the exit time (from the prescribed pull),
// unprojected nodes reported, and the run completed without penetration.
TEST(TubePairDynamics, DraggedOutOfTheBoreTheLostContactIsReported) {
  DragSpec spec;
  spec.friction = 0.0;
  spec.speed = 5.0;
  spec.t_end = 0.35;
  const DragResult r = drag_against_friction(spec);
  ASSERT_TRUE(r.report.completed) << r.report.message;
  // The ring's z: tip_start + V (t - t_start / 2) after the smooth start.
  const double t_exit = (r.bore_end - r.tip_start) / spec.speed + 0.5 * spec.t_start;
  const DragSample* exit = nullptr;
  int unprojected_steps = 0;
  for (const DragSample& s : r.sliding) {
    if (s.unprojected > 0) ++unprojected_steps;
    if (s.lost > 0)
      std::printf(
          "  t %.3f: %d contact points lost (largest lambda %.4f N, inner node %d), %d "
          "unprojected; min gap %.2e mm, Newton %d\n",
          s.time, s.lost, s.max_lost_lambda, s.lost_node, s.unprojected, s.min_gap, s.newton);
    if (s.lost >= 8 && (!exit || s.max_lost_lambda > exit->max_lost_lambda)) exit = &s;
  }
  std::printf(
      "  exit expected at t = %.3f s (bore end z %.3f, ring at %.3f); %d steps with "
      "unprojected nodes; cuts %ld\n",
      t_exit, r.bore_end, r.tip_start, unprojected_steps, r.report.cuts);
  ASSERT_NE(exit, nullptr);
  EXPECT_GT(exit->max_lost_lambda, 1e-2);
  EXPECT_NE(std::find(r.tip_ring.begin(), r.tip_ring.end(), exit->lost_node), r.tip_ring.end());
  EXPECT_NEAR(exit->time, t_exit, spec.dt + 1e-9);
  EXPECT_GT(unprojected_steps, 0);
  EXPECT_GT(r.min_gap_end, 0.0);
}

}  // namespace
}  // namespace ctrfe::contact
