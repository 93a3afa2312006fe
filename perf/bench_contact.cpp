// SPDX-License-Identifier: MIT
/// @file bench_contact.cpp
/// Tube-tube contact search cost on robot C's nested tubes (paper sec. 4: outer tube mid radius
/// 1.22, wall 0.22, one arc of 150 mm on radius 93; inner tube mid radius 0.875, wall 0.44, 18 mm
/// straight then the same arc, placed so that the arcs coincide: a radial clearance of 0.015 mm;
/// verification::robot_c_meshes), search radius 0.05 mm, face margin 0.01 mm, inner tube's outer
/// surface (contactor nodes) against the outer tube's bore (target faces). Meshes (the mesh
/// argument):
///   0: MITC4 16 around x 120 along the arc (outer 1,920 faces; inner 2,176 nodes);
///   1: MITC4 32 x 240 (outer 7,680 faces; inner 8,640 nodes), the finer pair;
///   2: MITC6 16 x 80 (outer 2,560 tri6 faces; inner 5,792 nodes), close to the paper's MITC6
///   sizes.
/// Each iteration moves the inner tube (alternating between its reference placement and a shift of
/// 0.003 mm toward +x, a Newton-step-sized motion that keeps the candidate set about the same),
/// updates the contactor surface (O(nodes), part of the timing), then:
/// - BM_BroadPhaseFcl: BroadPhase::update (FCL objects moved, trees refitted, two-manager collide,
///   exact predicate, sort);
/// - BM_BroadPhaseBrute: brute_force_candidates (every node against every face box);
/// - BM_NarrowPhase: closest_faces over the candidate list (one projection per pair).
/// Counters: pairs (candidates per update), pairs_per_s, fcl_overlaps (AABB overlaps FCL reported,
/// before the exact predicate); for the narrow phase s_per_pair and nodes_found (nodes with a
/// contact point, inside a face or at an edge/corner).
/// - BM_NewtonIterationContact: one Newton iteration's contact work in TubePairSystem (search,
///   forces, tangent) against both shells' element kernels, evaluate(true), as a ratio; FCL and
///   brute force at the same state (see its comment).
///
///   build/perf/bench_contact --benchmark_min_time=0.5
///
/// - BM_ContactDynamicStep: robot C's pair assembled, then time steps of its inner tube's base
///   turned (see its comment).
///
/// (numbers and machine: docs/contact.md).

#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/Sparse>
#include <algorithm>
#include <chrono>
#include <memory>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "apps/verification/tube_pair_setup.hpp"
#include "contact/broad_phase.hpp"
#include "contact/contact_surface.hpp"
#include "contact/narrow_phase.hpp"
#include "contact/tube_pair_dynamics.hpp"
#include "contact/tube_pair_static.hpp"
#include "contact/tube_pair_system.hpp"
#include "core/dynamics/schemes.hpp"
#include "core/dynamics/time_integrator.hpp"
#include "core/exec/execution_space.hpp"
#include "core/mesh/tube_mesh.hpp"
#include "kernels/shell/shell_dynamics.hpp"
#include "kernels/shell/shell_mass.hpp"
#include "kernels/shell/shell_system.hpp"

namespace {

using namespace ctrfe;
using mesh::ElementType;

constexpr contact::BroadPhaseOptions kOptions{0.05, 0.01};

/// The nested pair, its surfaces, and the inner tube's two placements (x, V) to alternate between.
struct Robot {
  mesh::ShellMesh outer, inner;
  std::unique_ptr<contact::TubePairSurfaces> surfaces;
  exec::View<double**> x[2], v[2];
  int placement = 0;

  Robot(ElementType type, int n_circ, int n_arc) {
    verification::RobotPairMeshes m = verification::robot_c_meshes(type, n_circ, n_arc);
    outer = std::move(m.outer);
    inner = std::move(m.inner);
    for (int k = 0; k < 2; ++k) {
      x[k] = exec::View<double**>("x", inner.nodes(), 3);
      v[k] = exec::View<double**>("v", inner.nodes(), 3);
      for (std::size_t i = 0; i < inner.nodes(); ++i) {
        Eigen::Vector3d p(inner.x(i, 0), inner.x(i, 1), inner.x(i, 2));
        const Eigen::Vector3d d(inner.director(i, 0), inner.director(i, 1), inner.director(i, 2));
        if (k == 1) p[0] += 0.003;
        for (std::size_t c = 0; c < 3; ++c) {
          x[k](i, c) = p[static_cast<Eigen::Index>(c)];
          v[k](i, c) = d[static_cast<Eigen::Index>(c)];
        }
      }
    }
    surfaces = std::make_unique<contact::TubePairSurfaces>(outer, inner, false);
    surfaces->inner_outside.update(x[0], v[0]);
  }
  void move() {
    placement ^= 1;
    surfaces->inner_outside.update(x[placement], v[placement]);
  }
};

Robot make_robot(int which) {
  switch (which) {
    case 0:
      return Robot(ElementType::quad4, 16, 120);
    case 1:
      return Robot(ElementType::quad4, 32, 240);
    default:
      return Robot(ElementType::tri6, 16, 80);
  }
}

void set_counters(benchmark::State& state, double pairs) {
  state.counters["pairs"] = pairs;
  state.counters["pairs_per_s"] =
      benchmark::Counter(pairs * double(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_BroadPhaseFcl(benchmark::State& state) {
  Robot r = make_robot(static_cast<int>(state.range(0)));
  contact::BroadPhase bp(r.surfaces->inner_outside, r.surfaces->outer_bore, kOptions);
  double pairs = 0.0;
  for (auto _ : state) {
    r.move();
    bp.update();
    pairs = double(bp.candidate_pairs().size());
    benchmark::DoNotOptimize(bp.candidate_pairs().data());
  }
  set_counters(state, pairs);
  state.counters["fcl_overlaps"] = double(bp.fcl_overlaps());
}

void BM_BroadPhaseBrute(benchmark::State& state) {
  Robot r = make_robot(static_cast<int>(state.range(0)));
  double pairs = 0.0;
  for (auto _ : state) {
    r.move();
    const auto p = contact::brute_force_candidates(r.surfaces->inner_outside,
                                                   r.surfaces->outer_bore, kOptions);
    pairs = double(p.size());
    benchmark::DoNotOptimize(p.data());
  }
  set_counters(state, pairs);
}

void BM_NarrowPhase(benchmark::State& state) {
  Robot r = make_robot(static_cast<int>(state.range(0)));
  contact::BroadPhase bp(r.surfaces->inner_outside, r.surfaces->outer_bore, kOptions);
  const std::vector<contact::CandidatePair> pairs = bp.candidate_pairs();
  std::size_t found = 0;
  for (auto _ : state) {
    const auto nc =
        contact::closest_faces(r.surfaces->inner_outside, r.surfaces->outer_bore, pairs);
    found = 0;
    for (const auto& c : nc) found += c.found();
    benchmark::DoNotOptimize(nc.data());
  }
  set_counters(state, double(pairs.size()));
  state.counters["s_per_pair"] =
      benchmark::Counter(double(pairs.size()) * double(state.iterations()),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["nodes_found"] = double(found);
}

/// One Newton iteration's contact work in TubePairSystem against the shell kernels' work, on
/// robot C's pair (Robot's meshes; both tubes MITC4/MITC6 ShellSystems, E 48,870, nu 0.3, nothing
/// fixed; TubePairOptions' defaults: r_s = 0.1 mm, m = 0.01 mm, eps_N = 1e-5, local
/// multipliers). Each iteration moves the inner tube by +-0.003 mm along x through its shell's
/// update (not timed), then times
/// - kernels: outer.evaluate(true) + inner.evaluate(true), the element kernels (force and
///   tangent) of both tubes;
/// - contact = search + forces + tangent: update_contacts() (surfaces rebuilt from the shells'
///   x and V, FCL refit + collide, closest_faces, the G rows and w), contact_force() (lambda G^T)
///   and contact_tangent() (sum k_c G^T G as a sparse matrix: the contact share of assemble()).
/// Outside the contact timing, on surfaces updated from the same shell state: the FCL broad phase
/// alone (BroadPhase::update) and the brute-force search; for scale, the two shells' assemble()
/// and the pair's assemble() (shells plus contact triplets). Counters: *_ms per iteration;
/// ratio = contact / kernels; ratio_search = (search + forces) / kernels, the tangent left out;
/// ratio_brute = ratio with the brute-force search in place of FCL's; assembly_contact_ms = pair
/// assembly - shells' assembly (an upper bound of the contact triplets' cost inside assemble(),
/// whose triplet list is reused; contact_tangent() builds a fresh one) and ratio_assembled =
/// (search + forces + assembly_contact) / kernels.
/// Args: mesh (as above), threads (the kernels' OpenMP threads; the contact code is serial).
void BM_NewtonIterationContact(benchmark::State& state) {
  // The threads asked for, busy machine or not (solo mode would hide the scaling measured).
  exec::initialize({.threads = static_cast<int>(state.range(1)), .yield_to_neighbours = false});
  Robot r = make_robot(static_cast<int>(state.range(0)));
  const kernels::mitc4::Material nitinol{48870.0, 0.3};
  kernels::ShellSystem so = verification::make_shell(r.outer, nitinol),
                       si = verification::make_shell(r.inner, nitinol);
  contact::TubePairSystem pair(so, r.outer, si, r.inner, contact::TubePairOptions{});
  const contact::BroadPhaseOptions options = pair.options().broad;
  contact::TubePairSurfaces surfaces(r.outer, r.inner, false);
  contact::BroadPhase fcl(surfaces.inner_outside, surfaces.outer_bore, options);
  exec::View<double**> xi("xi", r.inner.nodes(), 3), vi("vi", r.inner.nodes(), 3);
  kernels::ShellSystem::Vector du("du", si.dofs()), fc("fc", pair.dofs());
  double sign = 1.0;
  using Clock = std::chrono::steady_clock;
  auto seconds = [](Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
  };
  double t_kernels = 0, t_search = 0, t_forces = 0, t_tangent = 0, t_fcl = 0, t_brute = 0;
  double t_shells_assembly = 0, t_pair_assembly = 0;
  std::size_t found = 0, nonzeros = 0, pairs = 0;
  for (auto _ : state) {
    state.PauseTiming();
    for (std::size_t n = 0; n < si.nodes(); ++n) du(5 * n) = sign * 0.003;
    si.update(du);
    sign = -sign;
    state.ResumeTiming();
    const auto t0 = Clock::now();
    so.evaluate(true);
    si.evaluate(true);
    const auto t1 = Clock::now();
    pair.update_contacts();
    const auto t2 = Clock::now();
    pair.contact_force(fc);
    const auto t3 = Clock::now();
    const Eigen::SparseMatrix<double> Kc = pair.contact_tangent();
    const auto t4 = Clock::now();
    benchmark::DoNotOptimize(Kc.nonZeros());
    nonzeros = static_cast<std::size_t>(Kc.nonZeros());
    // The two searches on their own, at the same state (not part of the iteration's time).
    state.PauseTiming();
    for (std::size_t n = 0; n < si.nodes(); ++n) {
      const Eigen::Vector3d x = si.position(n), v = si.director(n);
      for (std::size_t c = 0; c < 3; ++c) {
        xi(n, c) = x[static_cast<Eigen::Index>(c)];
        vi(n, c) = v[static_cast<Eigen::Index>(c)];
      }
    }
    surfaces.inner_outside.update(xi, vi);
    const auto t5 = Clock::now();
    fcl.update();
    const auto t6 = Clock::now();
    const auto brute =
        contact::brute_force_candidates(surfaces.inner_outside, surfaces.outer_bore, options);
    const auto t7 = Clock::now();
    benchmark::DoNotOptimize(brute.data());
    pairs = fcl.candidate_pairs().size();
    if (brute != fcl.candidate_pairs()) state.SkipWithError("FCL and brute-force pairs differ");
    // For scale: the shells' own assembly and the pair's (shells and contact triplets, one
    // setFromTriplets), which the Newton iteration factorises.
    const auto t8 = Clock::now();
    benchmark::DoNotOptimize(so.assemble().nonZeros() + si.assemble().nonZeros());
    const auto t9 = Clock::now();
    benchmark::DoNotOptimize(pair.assemble().nonZeros());
    const auto t10 = Clock::now();
    state.ResumeTiming();
    t_kernels += seconds(t0, t1);
    t_search += seconds(t1, t2);
    t_forces += seconds(t2, t3);
    t_tangent += seconds(t3, t4);
    t_fcl += seconds(t5, t6);
    t_brute += seconds(t6, t7);
    t_shells_assembly += seconds(t8, t9);
    t_pair_assembly += seconds(t9, t10);
  }
  found = 0;
  for (const auto& c : pair.contacts()) found += c.found;
  const double n = std::max(1.0, double(state.iterations()));
  const double contact = t_search + t_forces + t_tangent;
  state.counters["kernels_ms"] = 1e3 * t_kernels / n;
  state.counters["contact_ms"] = 1e3 * contact / n;
  state.counters["search_ms"] = 1e3 * t_search / n;
  state.counters["forces_ms"] = 1e3 * t_forces / n;
  state.counters["tangent_ms"] = 1e3 * t_tangent / n;
  state.counters["fcl_ms"] = 1e3 * t_fcl / n;
  state.counters["brute_ms"] = 1e3 * t_brute / n;
  state.counters["ratio"] = contact / t_kernels;
  state.counters["ratio_brute"] = (contact - t_fcl + t_brute) / t_kernels;
  state.counters["ratio_search"] = (t_search + t_forces) / t_kernels;
  state.counters["shells_assembly_ms"] = 1e3 * t_shells_assembly / n;
  state.counters["pair_assembly_ms"] = 1e3 * t_pair_assembly / n;
  // The contact's share of the pair's assembly, bounded above by the difference (which also holds
  // the shells' K copied into the pair's triplets), and the ratio with it for the tangent.
  const double assembled = t_pair_assembly - t_shells_assembly;
  state.counters["assembly_contact_ms"] = 1e3 * assembled / n;
  state.counters["ratio_assembled"] = (t_search + t_forces + assembled) / t_kernels;
  state.counters["pairs"] = double(pairs);
  state.counters["nodes_found"] = double(found);
  state.counters["tangent_nnz"] = double(nonzeros);
}

/// - BM_ContactDynamicStep: robot C's pair in the layout in which Newton converges
///   (robot_c_meshes(quad4, 32, 60, facing_flats): the inner tube's nodes facing the bore's flats,
///   its rings off the bore's; 21,000-odd DOF) as a TubePairDynamics: lumped nitinol mass (rho
///   6.45e-9 t/mm^3), eq. (14) damping C_N = C_T = 1e-3 N s/mm, frictionless, eps_N 1e-5. First the
///   assembly step (paper sec. 3: the nested tubes' static equilibrium, both bases clamped, no
///   load; tolerance 1e-6 N, above the ~1e-7 N rounding floor of this mesh), then the inner tube's
///   base ring turned about the axis at 36 deg/s in Bathe steps of 1/36 s (1 deg per step, the tube
///   turn's rate), the direct solver. One benchmark iteration = one accepted time step, the run
///   going on from the previous iteration's state. Counters: newton (iterations per step, both
///   sub-steps), cuts, found (contact points), max_lambda [N], base_deg (input angle reached),
///   assembly_newton.
/// Args: threads.
void BM_ContactDynamicStep(benchmark::State& state) {
  // The threads asked for, busy machine or not (solo mode would hide the scaling measured).
  exec::initialize({.threads = static_cast<int>(state.range(0)), .yield_to_neighbours = false});
  verification::RobotPairMeshes m = verification::robot_c_meshes(ElementType::quad4, 32, 60, true);
  const kernels::mitc4::Material nitinol{48870.0, 0.3};
  kernels::ShellSystem so = verification::make_shell(m.outer, nitinol),
                       si = verification::make_shell(m.inner, nitinol);
  verification::clamp_base(so, m.outer);
  verification::clamp_base(si, m.inner);
  contact::TubePairSystem pair(so, m.outer, si, m.inner, contact::TubePairOptions{});
  contact::TubePairStaticOptions assembly;
  assembly.load_steps = 1;
  assembly.force_scale = 1.0;
  assembly.tolerance = 1e-6;
  const contact::TubePairStaticReport rep = contact::solve_tube_pair_static(
      pair,
      [](double, const contact::TubePairSystem::Vector& f) {
        for (std::size_t k = 0; k < f.size(); ++k) f(k) = 0.0;
      },
      {}, assembly);
  if (!rep.converged) {
    state.SkipWithError(("assembly: " + rep.message).c_str());
    return;
  }
  constexpr double kRho = 6.45e-9;
  auto mass = [&](const mesh::ShellMesh& t) {
    return kernels::ShellMass(t.x, t.director, t.thickness, t.connectivity, kRho,
                              kernels::MassKind::lumped);
  };
  kernels::ShellDynamics dyn_o(so, mass(m.outer)), dyn_i(si, mass(m.inner));
  const double omega = 36.0 * std::numbers::pi / 180.0;  // [rad/s]
  dyn_i.prescribe(m.inner.node_sets.at("base"), [omega](double t) {
    kernels::RigidMotion r;
    r.rotation = Eigen::AngleAxisd(omega * t, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    return r;
  });
  contact::ContactDissipationOptions d;
  d.damping_normal = d.damping_tangential = 1e-3;
  contact::TubePairDynamics system(pair, dyn_o, dyn_i, d);
  dynamics::DynamicOptions o;
  o.dt = 1.0 / 36.0;
  o.newton.tolerance = 1e-8;
  o.newton.floor_tolerance = 1e-6;
  o.newton.max_iterations = 30;
  dynamics::TimeIntegrator ti(system, dynamics::make_scheme("bathe"), o);
  ti.initialize(0.0);
  long newton = 0, cuts = 0, steps = 0;
  for (auto _ : state) {
    const dynamics::DynamicReport r = ti.advance_to(ti.time() + o.dt);
    if (!r.completed) {
      state.SkipWithError(r.message.c_str());
      break;
    }
    newton += r.newton_iterations;
    cuts += r.cuts;
    steps += r.steps;
  }
  const contact::ContactSummary s = pair.summary(0.0);
  const double n = std::max(1.0, double(steps));
  state.counters["newton"] = double(newton) / n;
  state.counters["cuts"] = double(cuts);
  state.counters["found"] = double(s.found);
  state.counters["max_lambda"] = s.max_lambda;
  state.counters["base_deg"] = ti.time() * 36.0;
  state.counters["dofs"] = double(system.dofs());
  state.counters["assembly_newton"] = double(rep.iterations);
}

void meshes(benchmark::internal::Benchmark* b) {
  b->ArgNames({"mesh"});
  for (int m : {0, 1, 2}) b->Arg(m);
  b->Unit(benchmark::kMillisecond);
}

}  // namespace

BENCHMARK(BM_BroadPhaseFcl)->Apply(meshes);
BENCHMARK(BM_BroadPhaseBrute)->Apply(meshes);
BENCHMARK(BM_NarrowPhase)->Apply(meshes);
BENCHMARK(BM_NewtonIterationContact)
    ->ArgNames({"mesh", "threads"})
    ->Args({0, 1})
    ->Args({0, 2})
    ->Args({1, 1})
    ->Args({2, 1})
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ContactDynamicStep)
    ->ArgNames({"threads"})
    ->Arg(1)
    ->Arg(2)
    ->Iterations(3)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
