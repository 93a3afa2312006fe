// SPDX-License-Identifier: MIT
#include "apps/verification/tube_pair_dynamic_cases.hpp"

#include <Eigen/Sparse>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <utility>

#include "apps/verification/tube_pair_setup.hpp"
#include "contact/tube_pair_dynamics.hpp"
#include "contact/tube_pair_static.hpp"
#include "core/dynamics/schemes.hpp"
#include "core/exec/execution_space.hpp"
#include "core/solvers/krylov.hpp"
#include "kernels/shell/shell_dynamics.hpp"
#include "kernels/shell/shell_mass.hpp"

namespace ctrfe::verification {

using namespace ctrfe::contact;  // the library these set-ups exercise

namespace {

using kernels::ShellDynamics;
using kernels::ShellSystem;
using Vec3 = Eigen::Vector3d;
using Vector = dynamics::Vector;
const kernels::mitc4::Material kNitinol{50000.0, 0.3};
constexpr double kRho = 6.45e-9;  // nitinol [t/mm^3]

kernels::ShellMass lumped_mass(const mesh::ShellMesh& m) {
  return kernels::ShellMass(m.x, m.director, m.thickness, m.connectivity, kRho,
                            kernels::MassKind::lumped);
}

TubePairOptions contact_options(double eps_N) {
  TubePairOptions o;
  o.eps_N = eps_N;
  o.broad.search_radius = 0.1;
  return o;
}

/// The straight pair as a second-order system; both bases clamped if asked.
struct DynamicPair {
  mesh::ShellMesh mo, mi;
  ShellSystem so, si;
  TubePairSystem pair;
  ShellDynamics dyn_o, dyn_i;
  TubePairDynamics system;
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
  /// Sums of the translational components of x over the outer and the inner tube's nodes.
  std::pair<Vec3, Vec3> tube_sums(const Vector& x) const {
    Vec3 o = Vec3::Zero(), i = Vec3::Zero();
    for (std::size_t n = 0; n < so.nodes(); ++n) o += Vec3(x(5 * n), x(5 * n + 1), x(5 * n + 2));
    for (std::size_t n = 0; n < si.nodes(); ++n)
      i += Vec3(x(off() + 5 * n), x(off() + 5 * n + 1), x(off() + 5 * n + 2));
    return {o, i};
  }
};

/// Presses the clamped inner tube's tip against the bore by the lateral dead load F (+x) over
/// its distal ring (static solve).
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
  if (!rep.converged)
    throw std::runtime_error("pressing the inner tube against the bore failed: " + rep.message);
}

double max_abs(const Vector& x) {
  double m = 0.0;
  for (std::size_t k = 0; k < x.size(); ++k) m = std::max(m, std::abs(x(k)));
  return m;
}

}  // namespace

DissipationResult check_dissipation(const DissipationSpec& spec) {
  ContactDissipationOptions d;
  d.damping_normal = spec.damping_normal;
  d.damping_tangential = spec.damping_tangential;
  d.damping_distance = spec.damping_distance;
  d.friction = spec.friction;
  d.friction_velocity = spec.friction_velocity;
  d.normal_rate_stiffness = spec.normal_rate_stiffness;
  TubePairOptions co = contact_options(1e-5);
  co.geometric_stiffness = spec.geometric_stiffness;
  DynamicPair p(straight_pair_meshes(spec.clearance, spec.shift, spec.n_circ), true, co, d);
  press(p, spec.force);
  if (!p.system.evaluate(true)) throw std::runtime_error(p.system.rejection());
  const std::size_t n = p.system.dofs();
  const Vec3& V = spec.velocity;
  Vector v("v", n), f("d", n);
  for (std::size_t node = 0; node < p.si.nodes(); ++node)
    for (std::size_t k = 0; k < 3; ++k) v(p.off() + 5 * node + k) = V(static_cast<long>(k));
  p.system.damping_force(v, f);
  DissipationResult r;
  for (const ContactPoint& c : p.pair.contacts()) {
    if (!c.found) continue;
    ++r.found;
    const Vec3& nn = c.normal;
    const Vec3 vn = nn.dot(V) * nn, vt = V - vn;
    const double s = p.system.damping_share(c.gap);
    if (s > 0.0) ++r.damped;
    r.expected += c.area * s * (d.damping_normal * vn + d.damping_tangential * vt) +
                  d.friction * c.lambda * vt /
                      std::sqrt(vt.squaredNorm() + d.friction_velocity * d.friction_velocity);
  }
  std::tie(r.on_outer, r.on_inner) = p.tube_sums(f);

  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const dynamics::SparseMatrix C = p.system.assemble(dynamics::Operator::damping);
  const exec::View<double***> blocks = p.system.block_diagonal(dynamics::Operator::damping);
  for (int trial = 0; trial < spec.tangent_trials; ++trial) {
    Vector x("x", n), cx("Cx", n), fp("fp", n), fm("fm", n), vp("vp", n), vm("vm", n);
    for (std::size_t k = 0; k < n; ++k) x(k) = u(rng);
    const double h = 1e-6 * V.norm() / solvers::blas::norm2<exec::Serial>(x);
    for (std::size_t k = 0; k < n; ++k) {
      vp(k) = v(k) + h * x(k);
      vm(k) = v(k) - h * x(k);
    }
    p.system.damping_force(vp, fp);
    p.system.damping_force(vm, fm);
    p.system.damping_force(v, f);  // the tangent is that of the last call's velocity
    p.system.apply(dynamics::Operator::damping, x, cx);
    Eigen::VectorXd xe(static_cast<long>(n));
    for (std::size_t k = 0; k < n; ++k) xe(static_cast<long>(k)) = x(k);
    const Eigen::VectorXd cxe = C * xe;
    double err = 0.0, err_assembled = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      err = std::max(err, std::abs((fp(k) - fm(k)) / (2.0 * h) - cx(k)));
      err_assembled = std::max(err_assembled, std::abs(cxe(static_cast<long>(k)) - cx(k)));
    }
    const double ref = max_abs(cx);
    r.tangent_error = std::max(r.tangent_error, err / ref);
    r.assembled_error = std::max(r.assembled_error, err_assembled / ref);
  }
  double block_err = 0.0;
  for (int k = 0; k < C.outerSize(); ++k)
    for (dynamics::SparseMatrix::InnerIterator it(C, k); it; ++it) {
      const auto i = static_cast<std::size_t>(it.row()), j = static_cast<std::size_t>(it.col());
      if (i / 5 == j / 5)
        block_err = std::max(block_err, std::abs(blocks(i / 5, i % 5, j % 5) - it.value()));
    }
  r.block_error = block_err / C.cwiseAbs().sum();

  // The stiffness (shells + k_c G^T G + the geometric term) assembled, applied and by blocks.
  const dynamics::SparseMatrix K = p.system.assemble(dynamics::Operator::stiffness);
  const exec::View<double***> kblocks = p.system.block_diagonal(dynamics::Operator::stiffness);
  for (int trial = 0; trial < spec.tangent_trials; ++trial) {
    Vector x("x", n), kx("Kx", n);
    Eigen::VectorXd xe = Eigen::VectorXd::Zero(static_cast<long>(n));
    for (std::size_t k = 0; k < n; ++k)
      if (!p.system.is_fixed(k)) xe(static_cast<long>(k)) = x(k) = u(rng);
    p.system.apply(dynamics::Operator::stiffness, x, kx);
    const Eigen::VectorXd kxe = K * xe;
    double err = 0.0, ref = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      if (p.system.is_fixed(k)) continue;
      err = std::max(err, std::abs(kxe(static_cast<long>(k)) - kx(k)));
      ref = std::max(ref, std::abs(kx(k)));
    }
    r.stiffness_apply_error = std::max(r.stiffness_apply_error, err / ref);
  }
  double kblock_err = 0.0, ksum = 0.0;
  for (int k = 0; k < K.outerSize(); ++k)
    for (dynamics::SparseMatrix::InnerIterator it(K, k); it; ++it) {
      const auto i = static_cast<std::size_t>(it.row()), j = static_cast<std::size_t>(it.col());
      if (p.system.is_fixed(i) || p.system.is_fixed(j)) continue;
      ksum += std::abs(it.value());
      if (i / 5 == j / 5)
        kblock_err = std::max(kblock_err, std::abs(kblocks(i / 5, i % 5, j % 5) - it.value()));
    }
  r.stiffness_block_error = kblock_err / ksum;
  return r;
}

DampingResultant damping_resultant(const DampingResultantSpec& spec) {
  ContactDissipationOptions d;
  d.damping_normal = d.damping_tangential = spec.damping;
  d.damping_distance = spec.damping_distance;
  StraightPairMeshes meshes = straight_pair_meshes(spec.clearance, spec.shift, spec.n_circ);
  DampingResultant r;
  r.outside_radius = meshes.inner_mid_radius + 0.5 * meshes.inner.thickness(0);
  r.inner_length = meshes.inner.x(meshes.inner.nodes() - 1, 2) - meshes.inner.x(0, 2);
  DynamicPair p(std::move(meshes), true, contact_options(1e-5), d);
  if (!p.system.evaluate(true)) throw std::runtime_error(p.system.rejection());
  Vector v("v", p.system.dofs()), f("d", p.system.dofs());
  for (std::size_t node = 0; node < p.si.nodes(); ++node) v(p.off() + 5 * node + 2) = spec.speed;
  p.system.damping_force(v, f);
  r.inner_nodes = static_cast<int>(p.si.nodes());
  for (const ContactPoint& c : p.pair.contacts()) {
    if (!c.found) continue;
    ++r.found;
    if (p.system.damping_share(c.gap) == 1.0) ++r.damped;
  }
  r.on_inner = p.tube_sums(f).second;
  r.contactor_area = p.pair.surfaces().inner_outside.area();
  return r;
}

namespace {

/// max_i |lambda_i - eps_N / g_i| / max_i lambda_i over the pair's found contact points.
double contact_law_error(const TubePairSystem& pair) {
  double worst = 0.0, largest = 0.0;
  for (const ContactPoint& c : pair.contacts()) {
    if (!c.found) continue;
    largest = std::max(largest, c.lambda);
    const MultiplierSolve m = solve_multiplier(c.gap, c.taper * pair.options().eps_N);
    worst = std::max(
        worst, m.valid ? std::abs(c.lambda - m.lambda) : std::numeric_limits<double>::infinity());
  }
  return largest > 0.0 ? worst / largest : 0.0;
}

}  // namespace

CollisionResult free_collision(const CollisionSpec& spec) {
  ContactDissipationOptions d;
  d.damping_normal = d.damping_tangential = spec.damping;
  d.iteration = spec.iteration;
  DynamicPair p(straight_pair_meshes(spec.clearance, spec.shift, spec.n_circ), false,
                contact_options(spec.eps_N), d);
  const std::size_t n = p.system.dofs();
  dynamics::DynamicOptions o;
  o.dt = spec.dt;
  // The residual stalls near 1e-9 of the scale (positions' rounding against the membrane
  // stiffness): a tolerance above it, and the stall test as a guard.
  o.newton.tolerance = 1e-8;
  o.newton.floor_tolerance = 1e-6;
  o.newton.max_iterations = 30;
  dynamics::TimeIntegrator ti(p.system, dynamics::make_scheme("bathe"), o);
  Vector v("v0", n), mv("Mv", n);
  for (std::size_t node = 0; node < p.si.nodes(); ++node) v(p.off() + 5 * node) = spec.v0;
  double m_o = 0.0, m_i = 0.0;
  {
    Vector ones("ones", n), m1("m1", n);
    for (std::size_t k = 0; k < n; k += 5) ones(k) = 1.0;
    p.system.apply(dynamics::Operator::mass, ones, m1);
    const auto [so, si] = p.tube_sums(m1);
    m_o = so.x();
    m_i = si.x();
  }
  CollisionResult c;
  Vec3 P0 = Vec3::Zero();
  ti.on_step = [&](const dynamics::StepRecord& rec) {
    p.system.apply(dynamics::Operator::mass, ti.velocity(), mv);
    const auto [po, pi] = p.tube_sums(mv);
    const Vec3 P = po + pi;
    if (rec.step == 0) P0 = P;
    c.max_momentum_error = std::max(c.max_momentum_error, (P - P0).norm() / P0.norm());
    c.min_gap = std::min(c.min_gap, p.pair.summary(0.0).min_gap);
    c.relative_velocity_end = pi.x() / m_i - po.x() / m_o;
    const double e = rec.kinetic_energy + rec.strain_energy + p.system.contact_energy();
    if (rec.step == 0) c.energy0 = e;
    c.energy_end = e;
    c.damping_work = rec.damping_work;
    c.law_error = std::max(c.law_error, contact_law_error(p.pair));
  };
  ti.initialize(0.0, v);
  c.momentum0 = P0.norm();
  c.report = ti.advance_to(spec.t_end);
  return c;
}

DragResult drag_against_friction(const DragSpec& spec) {
  ContactDissipationOptions d;
  d.friction = spec.friction;
  d.friction_velocity = spec.friction_velocity;
  d.iteration = spec.iteration;
  d.iteration = spec.iteration;
  DynamicPair p(straight_pair_meshes(spec.clearance, spec.shift, spec.n_circ), true,
                contact_options(1e-5), d);
  press(p, spec.force);
  const std::vector<int> tip = p.mi.node_sets.at("distal");
  const double F = spec.force;
  p.dyn_i.set_load([tip, F](double, const ShellSystem&, const Vector& r) {
    for (int n : tip) r(5 * static_cast<std::size_t>(n)) = F / double(tip.size());
  });
  const std::vector<int> base = p.mi.node_sets.at("base");
  DragResult r;
  r.tip_ring = tip;
  r.tip_start = p.si.position(static_cast<std::size_t>(tip.front())).z();
  for (std::size_t n = 0; n < p.so.nodes(); ++n)
    r.bore_end = std::max(r.bore_end, p.so.position(n).z());
  const double V = spec.speed, t0 = spec.t_start, pi = std::numbers::pi;
  p.dyn_i.prescribe(base, [=](double t) {
    kernels::RigidMotion m;
    const double s =
        t < t0 ? V * (0.5 * t - t0 / (2.0 * pi) * std::sin(pi * t / t0)) : V * (t - 0.5 * t0);
    m.shift = Vec3(0.0, 0.0, s);
    return m;
  });
  dynamics::DynamicOptions o;
  o.dt = spec.dt;
  o.newton.tolerance = 1e-9;
  o.newton.max_iterations = 40;
  dynamics::TimeIntegrator ti(p.system, dynamics::make_scheme("bathe"), o);
  Vector fi("fi", p.si.dofs());
  ti.on_step = [&](const dynamics::StepRecord& rec) {
    if (rec.time < t0 + 1e-12) return;
    DragSample s;
    s.time = rec.time;
    s.newton = rec.newton_iterations;
    p.si.internal_force(fi);
    for (int nd : base) s.base_pull += fi(5 * static_cast<std::size_t>(nd) + 2);
    for (const ContactPoint& c : p.pair.contacts()) {
      if (c.role != 0 || !c.found || p.si.is_fixed(5 * static_cast<std::size_t>(c.node))) continue;
      s.normal_force += c.lambda;
      const Vec3 vt = Vec3(0, 0, V) - c.normal.z() * V * c.normal;
      s.friction_z +=
          spec.friction * c.lambda * vt.z() / std::hypot(vt.norm(), spec.friction_velocity);
    }
    s.min_gap = p.pair.summary(0.0).min_gap;
    const ContactChanges& ch = p.system.last_changes();
    s.lost = ch.lost;
    s.max_lost_lambda = ch.max_lost_lambda;
    s.lost_node = ch.max_lost_index >= 0
                      ? p.pair.contacts()[static_cast<std::size_t>(ch.max_lost_index)].node
                      : -1;
    s.unprojected = ch.unprojected;
    r.law_error = std::max(r.law_error, contact_law_error(p.pair));
    r.sliding.push_back(s);
  };
  ti.initialize(0.0);
  r.report = ti.advance_to(spec.t_end);
  r.min_gap_end = p.pair.summary(0.0).min_gap;
  return r;
}

}  // namespace ctrfe::verification
