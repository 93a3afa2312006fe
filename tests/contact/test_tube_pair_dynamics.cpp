// SPDX-License-Identifier: MIT
// Two nested tubes in contact in the time integrators (issue 5, contact/tube_pair_dynamics.hpp):
// the contact damping of eq. (14) and the regularised friction at a prescribed relative velocity
// against their formulas written here, their tangents against finite differences; a free-free
// collision that conserves linear momentum and is made inelastic by the damping; and an inner
// tube dragged along a straight outer one against friction, whose base reaction is mu times the
// normal force. The straight pair of contact/tube_pair_setup.hpp (8 around, MITC4).

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <utility>
#include <vector>

#include "contact/tube_pair_dynamics.hpp"
#include "contact/tube_pair_setup.hpp"
#include "contact/tube_pair_static.hpp"
#include "contact/tube_pair_system.hpp"
#include "core/dynamics/schemes.hpp"
#include "core/dynamics/time_integrator.hpp"
#include "kernels/shell/shell_dynamics.hpp"
#include "kernels/shell/shell_mass.hpp"

namespace ctrfe::contact {
namespace {

using kernels::ShellDynamics;
using kernels::ShellMass;
using kernels::ShellSystem;
using Vec3 = Eigen::Vector3d;
using Vector = dynamics::Vector;
const kernels::mitc4::Material kNitinol{50000.0, 0.3};
constexpr double kRho = 6.45e-9;  // nitinol [t/mm^3]
constexpr int kCirc = 8;

ShellMass lumped_mass(const mesh::ShellMesh& m) {
  return ShellMass(m.x, m.director, m.thickness, m.connectivity, kRho, kernels::MassKind::lumped);
}

/// The straight pair as a second-order system. Nothing fixed unless asked.
struct DynamicPair {
  mesh::ShellMesh mo, mi;
  ShellSystem so, si;
  TubePairSystem pair;
  ShellDynamics dyn_o, dyn_i;
  TubePairDynamics system;
  DynamicPair(double clearance, double shift, bool clamp, const TubePairOptions& contact,
              const ContactDissipationOptions& dissipation)
      : DynamicPair(straight_pair_meshes(clearance, shift, kCirc), clamp, contact, dissipation) {}
  DynamicPair(StraightPairMeshes m, bool clamp, const TubePairOptions& contact,
              const ContactDissipationOptions& dissipation)
      : mo(std::move(m.outer)),
        mi(std::move(m.inner)),
        so(clamped(mo, clamp)),
        si(clamped(mi, clamp)),
        pair(so, mo, si, mi, contact),
        dyn_o(so, lumped_mass(mo)),
        dyn_i(si, lumped_mass(mi)),
        system(pair, dyn_o, dyn_i, dissipation) {}
  static ShellSystem clamped(const mesh::ShellMesh& m, bool clamp) {
    ShellSystem s = make_shell(m, kNitinol);
    if (clamp) clamp_base(s, m);
    return s;
  }
  std::size_t off() const { return pair.inner_offset(); }
};

TubePairOptions contact_options() {
  TubePairOptions o;
  o.eps_N = 1e-5;
  o.broad.search_radius = 0.1;
  return o;
}

/// Presses the clamped inner tube's tip against the bore by a lateral dead load F (+x) over its
/// distal ring (static, as in test_tube_contact_mechanics.cpp's sliding test).
void press(DynamicPair& p, double F) {
  const std::vector<int>& tip = p.mi.node_sets.at("distal");
  auto load = [&](double mu, const TubePairSystem::Vector& f) {
    for (std::size_t k = 0; k < f.size(); ++k) f(k) = 0.0;
    for (int n : tip) f(p.off() + 5 * static_cast<std::size_t>(n)) = mu * F / double(tip.size());
  };
  TubePairStaticOptions opt;
  opt.load_steps = 2;
  opt.max_iterations = 80;
  opt.force_scale = F;
  const TubePairStaticReport rep = solve_tube_pair_static(p.pair, load, {}, opt);
  ASSERT_TRUE(rep.converged) << rep.message;
}

/// The same lateral load as the inner tube's dynamic load.
void hold_lateral_load(DynamicPair& p, double F) {
  const std::vector<int> tip = p.mi.node_sets.at("distal");
  p.dyn_i.set_load([tip, F](double, const ShellSystem&, const Vector& r) {
    for (int n : tip) r(5 * static_cast<std::size_t>(n)) = F / double(tip.size());
  });
}

double norm(const Vector& x) {
  double s = 0.0;
  for (std::size_t k = 0; k < x.size(); ++k) s += x(k) * x(k);
  return std::sqrt(s);
}

// 1. Eq. (14) and the friction law at a prescribed relative velocity. The inner tube pressed
// against the bore (F = 2 N: 20-odd nodes with a contact point, gaps from 1e-5 to the clearance),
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
// curvature scale is eps_T); assemble() and block_diagonal() against apply().
TEST(TubePairDynamics, DissipationIsEquation14PlusCoulombAtAPrescribedVelocity) {
  ContactDissipationOptions d;
  d.damping_normal = 2.0;
  d.damping_tangential = 0.5;
  d.damping_distance = 1e-3;
  d.friction = 0.3;
  d.friction_velocity = 1e-3;
  DynamicPair p(0.005, 1.65, true, contact_options(), d);
  press(p, 2.0);
  ASSERT_TRUE(p.system.evaluate(true)) << p.system.rejection();
  const std::size_t n = p.system.dofs();
  const Vec3 V(0.3, -0.2, 1.0);
  Vector v("v", n), f("d", n);
  for (std::size_t node = 0; node < p.si.nodes(); ++node)
    for (std::size_t k = 0; k < 3; ++k) v(p.off() + 5 * node + k) = V(static_cast<long>(k));
  p.system.damping_force(v, f);
  Vec3 expected = Vec3::Zero();
  int found = 0, damped = 0;
  for (const ContactPoint& c : p.pair.contacts()) {
    if (!c.found) continue;
    ++found;
    const Vec3& nn = c.normal;
    const Vec3 vn = nn.dot(V) * nn, vt = V - vn;
    const double s = p.system.damping_share(c.gap);
    if (s > 0.0) ++damped;
    expected += s * (d.damping_normal * vn + d.damping_tangential * vt) +
                d.friction * c.lambda * vt /
                    std::sqrt(vt.squaredNorm() + d.friction_velocity * d.friction_velocity);
  }
  Vec3 on_inner = Vec3::Zero(), on_outer = Vec3::Zero();
  for (std::size_t node = 0; node < p.si.nodes(); ++node)
    on_inner += Vec3(f(p.off() + 5 * node), f(p.off() + 5 * node + 1), f(p.off() + 5 * node + 2));
  for (std::size_t node = 0; node < p.so.nodes(); ++node)
    on_outer += Vec3(f(5 * node), f(5 * node + 1), f(5 * node + 2));
  std::printf(
      "  %d contact points, %d damped; force on the inner tube (%.6e, %.6e, %.6e) N, expected "
      "(%.6e, %.6e, %.6e), on the outer (%.6e, %.6e, %.6e)\n",
      found, damped, on_inner.x(), on_inner.y(), on_inner.z(), expected.x(), expected.y(),
      expected.z(), on_outer.x(), on_outer.y(), on_outer.z());
  EXPECT_GE(found, 20);
  EXPECT_GE(damped, 4);
  EXPECT_LE((on_inner - expected).norm(), 1e-12 * expected.norm());
  EXPECT_LE((on_outer + expected).norm(), 1e-12 * expected.norm());

  // Tangent of d at v.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const dynamics::SparseMatrix C = p.system.assemble(dynamics::Operator::damping);
  const exec::View<double***> blocks = p.system.block_diagonal(dynamics::Operator::damping);
  for (int trial = 0; trial < 3; ++trial) {
    Vector x("x", n), cx("Cx", n), fp("fp", n), fm("fm", n), vp("vp", n), vm("vm", n);
    for (std::size_t k = 0; k < n; ++k) x(k) = u(rng);
    const double h = 1e-6 * V.norm() / norm(x);
    for (std::size_t k = 0; k < n; ++k) {
      vp(k) = v(k) + h * x(k);
      vm(k) = v(k) - h * x(k);
    }
    p.system.damping_force(vp, fp);
    p.system.damping_force(vm, fm);
    p.system.damping_force(v, f);  // the tangent is that of the last call's velocity
    p.system.apply(dynamics::Operator::damping, x, cx);
    double err = 0.0, err_assembled = 0.0, ref = 0.0;
    Eigen::VectorXd xe(static_cast<long>(n));
    for (std::size_t k = 0; k < n; ++k) xe(static_cast<long>(k)) = x(k);
    const Eigen::VectorXd cxe = C * xe;
    for (std::size_t k = 0; k < n; ++k) {
      const double fd = (fp(k) - fm(k)) / (2.0 * h);
      err = std::max(err, std::abs(fd - cx(k)));
      err_assembled = std::max(err_assembled, std::abs(cxe(static_cast<long>(k)) - cx(k)));
      ref = std::max(ref, std::abs(cx(k)));
    }
    std::printf("  damping tangent: |C x - FD| / |C x| = %.2e, |assembled - applied| %.2e\n",
                err / ref, err_assembled / ref);
    EXPECT_LE(err, 1e-6 * ref);
    EXPECT_LE(err_assembled, 1e-12 * ref);
  }
  double block_err = 0.0;
  for (int k = 0; k < C.outerSize(); ++k)
    for (dynamics::SparseMatrix::InnerIterator it(C, k); it; ++it) {
      const auto i = static_cast<std::size_t>(it.row()), j = static_cast<std::size_t>(it.col());
      if (i / 5 == j / 5) block_err = std::max(block_err, std::abs(blocks(i / 5, i % 5, j % 5) -
                                                                   it.value()));
    }
  EXPECT_LE(block_err, 1e-12 * C.cwiseAbs().sum());
}

/// Sums of the translational components of x over the outer and the inner tube's nodes.
std::pair<Vec3, Vec3> tube_sums(const DynamicPair& p, const Vector& x) {
  Vec3 o = Vec3::Zero(), i = Vec3::Zero();
  for (std::size_t node = 0; node < p.so.nodes(); ++node)
    o += Vec3(x(5 * node), x(5 * node + 1), x(5 * node + 2));
  for (std::size_t node = 0; node < p.si.nodes(); ++node)
    i += Vec3(x(p.off() + 5 * node), x(p.off() + 5 * node + 1), x(p.off() + 5 * node + 2));
  return {o, i};
}

struct Collision {
  double p0 = 0.0, max_momentum_error = 0.0;  // |P(t) - P0| / |P0|, x component and the rest
  double min_gap = 1.0, v_rel_end = 0.0;      // relative x velocity of the tubes' centres
  double energy0 = 0.0, energy_end = 0.0, damping_work = 0.0;
  long cuts = 0, newton = 0;
  bool completed = false;
};

/// Two free tubes (nothing fixed), the inner one thrown sideways (+x) at v0 inside the outer at
/// rest; Bathe steps of 1e-5 s to 4e-4 s (the clearance closes at 1.7e-4 s). eps_N = 1e-8 N mm:
/// the barrier's energy scale n eps_N ln(r_s / g) (~2e-6 N mm over the 72 contactor nodes) well
/// below the inner tube's kinetic energy (3.6e-5 N mm), so that the tubes meet (g ~ 1e-7 mm)
/// rather than being held apart by the barrier's far field (with 1e-5: 2e-3 N mm, the tube turns
/// at g = 3.4e-3 mm). Newton's residual floor (~1e-9 of the scale, positions' rounding against
/// the membrane stiffness) is accepted by floor_tolerance.
Collision collide(double v0, double damping) {
  ContactDissipationOptions d;
  d.damping_normal = d.damping_tangential = damping;
  TubePairOptions co = contact_options();
  co.eps_N = 1e-8;
  DynamicPair p(0.005, 1.25, false, co, d);
  const std::size_t n = p.system.dofs();
  dynamics::DynamicOptions o;
  o.dt = 1e-5;
  o.newton.tolerance = 1e-8;
  o.newton.floor_tolerance = 1e-6;
  o.newton.max_iterations = 30;
  dynamics::TimeIntegrator ti(p.system, dynamics::make_scheme("bathe"), o);
  Vector v("v0", n), mv("Mv", n);
  for (std::size_t node = 0; node < p.si.nodes(); ++node) v(p.off() + 5 * node) = v0;
  Collision c;
  auto momentum = [&] {
    p.system.apply(dynamics::Operator::mass, ti.velocity(), mv);
    return tube_sums(p, mv);
  };
  double m_o = 0.0, m_i = 0.0;
  {
    Vector ones("ones", n), m1("m1", n);
    for (std::size_t k = 0; k < n; k += 5) ones(k) = 1.0;
    p.system.apply(dynamics::Operator::mass, ones, m1);
    const auto [so, si] = tube_sums(p, m1);
    m_o = so.x();
    m_i = si.x();
  }
  Vec3 P0 = Vec3::Zero();
  ti.on_step = [&](const dynamics::StepRecord& r) {
    const auto [po, pi] = momentum();
    const Vec3 P = po + pi;
    if (r.step == 0) P0 = P;
    c.max_momentum_error = std::max(c.max_momentum_error, (P - P0).norm() / P0.norm());
    c.min_gap = std::min(c.min_gap, p.pair.summary(0.0).min_gap);
    c.v_rel_end = pi.x() / m_i - po.x() / m_o;
    const double e = r.kinetic_energy + r.strain_energy + p.system.contact_energy();
    if (r.step == 0) c.energy0 = e;
    c.energy_end = e;
    c.damping_work = r.damping_work;
  };
  ti.initialize(0.0, v);
  c.p0 = P0.norm();
  const dynamics::DynamicReport rep = ti.advance_to(4e-4);
  c.completed = rep.completed;
  EXPECT_TRUE(rep.completed) << rep.message;
  c.cuts = rep.cuts;
  c.newton = rep.newton_iterations;
  std::printf(
      "  v0 %.0f mm/s, C %.0e N s/mm: momentum error %.2e, min gap %.3e mm, relative velocity "
      "after %.3f v0, energy %.4e -> %.4e N mm (damping work %.4e), cuts %ld, Newton %ld\n",
      v0, damping, c.max_momentum_error, c.min_gap, c.v_rel_end / v0, c.energy0, c.energy_end,
      c.damping_work, c.cuts, c.newton);
  return c;
}

// 2. A free-free collision. The contact forces are internal: the contactor's force lambda n and
// the face's -N_a lambda n sum to zero (sum N_a = 1), as do the damping's B^T F, and the shells'
// internal forces are translation invariant (their translational rows of K sum to zero). So each
// Newton iterate after the first satisfies the momentum balance exactly, whatever the residual
// elsewhere, and the total linear momentum sum M v is conserved by Bathe's sub-steps to rounding:
// asserted to 1e-10 of P0 (measured 1.4e-14). No contact point ever reaches g <= 0 (evaluate would
// reject it). Without damping the tubes bounce apart (relative velocity reversed, measured
// -0.52 v0: the rest of the energy is in the shells' vibrations, which Bathe's scheme damps); with
// C_N = C_T = 1e-4 N s/mm (time constant m_red / (C n_contact) ~ 5e-5 s against the encounter's
// ~3e-4 s) the collision is inelastic: relative velocity afterwards below 0.05 v0 (measured
// 1e-3), and the energy (KE + U + the barrier's) lost equals the damping's work to 1 % (measured
// 2e-4: the soft encounter excites little that the scheme would dissipate itself).
TEST(TubePairDynamics, FreeCollisionConservesMomentumAndDampingMakesItInelastic) {
  constexpr double v0 = 30.0;
  const Collision elastic = collide(v0, 0.0);
  const Collision damped = collide(v0, 1e-4);
  for (const Collision* c : {&elastic, &damped}) {
    EXPECT_LE(c->max_momentum_error, 1e-10);
    EXPECT_GT(c->min_gap, 0.0);
  }
  EXPECT_LT(elastic.v_rel_end, -0.3 * v0);
  EXPECT_LT(std::abs(damped.v_rel_end), 0.05 * v0);
  EXPECT_GT(damped.damping_work, 0.0);
  EXPECT_NEAR(damped.energy0 - damped.energy_end, damped.damping_work, 1e-2 * damped.damping_work);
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
// axial share, ~2e-3 N). Penetration none (the constraint function's g > 0).
TEST(TubePairDynamics, DraggedInnerTubeFeelsMuTimesTheNormalForce) {
  constexpr double F = 2.0, V = 1.0, t_start = 0.05, t_end = 0.25, mu = 0.2;
  ContactDissipationOptions d;
  d.friction = mu;
  d.friction_velocity = 1e-3 * V;
  DynamicPair p(0.005, 1.65, true, contact_options(), d);
  press(p, F);
  hold_lateral_load(p, F);
  const std::vector<int> base = p.mi.node_sets.at("base");
  p.dyn_i.prescribe(base, [=](double t) {
    kernels::RigidMotion m;
    const double s = t < t_start ? V * (0.5 * t - t_start / (2.0 * std::numbers::pi) *
                                                      std::sin(std::numbers::pi * t / t_start))
                                 : V * (t - 0.5 * t_start);
    m.shift = Vec3(0.0, 0.0, s);
    return m;
  });
  dynamics::DynamicOptions o;
  o.dt = 0.01;
  o.newton.tolerance = 1e-9;
  o.newton.max_iterations = 40;
  dynamics::TimeIntegrator ti(p.system, dynamics::make_scheme("bathe"), o);
  Vector fi("fi", p.si.dofs());
  double worst_ratio = 0.0, worst_balance = 0.0;
  int sliding_steps = 0;
  ti.on_step = [&](const dynamics::StepRecord& r) {
    if (r.time < t_start + 1e-12) return;
    p.si.internal_force(fi);
    double Rz = 0.0;
    for (int nd : base) Rz += fi(5 * static_cast<std::size_t>(nd) + 2);
    double N = 0.0, friction_z = 0.0;
    for (const ContactPoint& c : p.pair.contacts()) {
      if (!c.found || p.si.is_fixed(5 * static_cast<std::size_t>(c.node))) continue;
      N += c.lambda;
      const Vec3 vt = Vec3(0, 0, V) - c.normal.z() * V * c.normal;
      friction_z += mu * c.lambda * vt.z() / std::hypot(vt.norm(), d.friction_velocity);
    }
    const double ratio = Rz / (mu * N);
    worst_ratio = std::max(worst_ratio, std::abs(ratio - 1.0));
    worst_balance = std::max(worst_balance, std::abs(Rz - friction_z));
    ++sliding_steps;
    std::printf("  t %.3f: R_z %.5f N, mu N %.5f N (N %.4f), R_z / (mu N) %.5f, R_z - friction "
                "%+.2e N, Newton %d, min gap %.2e mm\n",
                r.time, Rz, mu * N, N, ratio, Rz - friction_z, r.newton_iterations,
                p.pair.summary(0.0).min_gap);
  };
  ti.initialize(0.0);
  const dynamics::DynamicReport rep = ti.advance_to(t_end);
  ASSERT_TRUE(rep.completed) << rep.message;
  std::printf("  %d sliding steps, cuts %ld, Newton %ld\n", sliding_steps, rep.cuts,
              rep.newton_iterations);
  EXPECT_GE(sliding_steps, 15);
  EXPECT_LE(worst_ratio, 1e-2);
  EXPECT_LE(worst_balance, 3e-3);
  EXPECT_GT(p.pair.summary(0.0).min_gap, 0.0);
}

}  // namespace
}  // namespace ctrfe::contact
