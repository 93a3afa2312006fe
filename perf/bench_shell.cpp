// SPDX-License-Identifier: MIT
/// @file bench_shell.cpp
/// MITC4 / MITC6 kernel throughput, and the Newton cost on the peer-benchmark mesh: robot C's outer
/// tube alone (mid-surface radius 1.22, wall 0.22, arc length 150 on radius 93, base ring clamped),
/// 16 around x 120 along, 1,920 elements, 9,680 DOF at 5 per node (11,616 at 6).
///
///   build/perf/bench_shell --benchmark_min_time=0.5
///
/// Kernel benchmarks, on the same tube meshed four ways (the mesh argument, kKernelMeshes):
/// 0 the peer mesh (MITC4 16 x 120), 1 MITC4 32 x 160 (5,120 elements, 25,760 DOF) and 2 MITC6
/// 16 x 80 (2,560 tri6 elements, 25,760 DOF), the robot-sized tubes, and 3 MITC4 64 x 512 (32,768
/// elements, 105 MB of element matrices: the apply from DRAM), each on 1 and 2 threads:
/// - BM_ShellTangent / BM_ShellResidual: one evaluation of every element (force and tangent, or
///   force only).
/// - BM_ApplyTangent: y = K x with the stored element tangents (partial assembly).
/// - BM_ApplyTangentOnTheFly: the same product recomputing each element tangent (no storage).
/// Counters: elements_per_s, flop_per_s (kernels/shell/flop_model.hpp: the flops the algorithm
/// does, per element) and its fraction of this machine's measured peak at the same thread count,
/// of_avx2_peak (BM_PeakFma) and of_sse2_peak (BM_PeakMulAddSse2, the ceiling of the default
/// plain x86-64 build); for the apply byte_per_s (STREAM-counted, flop_model::apply_bytes) and
/// of_triad (BM_StreamTriad). The peaks are the medians of perf/baseline_machine.json.
/// - BM_NewtonStep/<solver>/<threads>: one geometrically nonlinear load step (a transverse tip
///   force of 2.9 N, which turns the tip by about 30 deg) from the reference state, Newton to 1e-7
///   (the residual's floor is ~1e-8 here), CG to 1e-8:
///   time per Newton iteration and iterations; solver 0 direct (CHOLMOD), 1 CG with nodal
///   block-Jacobi, 2 CG with the rod two-level preconditioner on ring blocks (stations every 4th
///   ring), 3 the same on nodal blocks. Counters: newton_iterations, s_per_newton_iteration,
///   krylov_per_newton, and the linear solve's share of a Newton iteration (s_linear_per_newton,
///   of which s_setup_per_newton is the two-level set-up: blocks, P, K P, A_c, factors).
///
///   build/perf/bench_shell --benchmark_filter='BM_NewtonStep/(0|2|3)/'
///       --benchmark_repetitions=5 --benchmark_enable_random_interleaving=true    (one line)
///
///   (random interleaving spreads a shared machine's drift over all variants; the "_min" rows are
///   the least disturbed runs.)

#include <benchmark/benchmark.h>

#include <algorithm>
#include <string>
#include <vector>

#include "core/exec/execution_space.hpp"
#include "core/exec/profiling.hpp"
#include "core/mesh/tube_mesh.hpp"
#include "kernels/shell/flop_model.hpp"
#include "kernels/shell/static_solver.hpp"

namespace {

using namespace ctrfe;
using kernels::ShellSystem;

struct PeerTube {
  mesh::ShellMesh mesh;
  std::unique_ptr<ShellSystem> system;
};

PeerTube peer_tube() {
  mesh::TubeMeshSpec spec;
  spec.mid_radius = 1.22;
  spec.thickness = 0.22;
  spec.segments = {{SegmentKind::curved, 150.0, 93.0}};
  spec.n_circ = 16;
  spec.n_axial = {120};
  PeerTube t;
  t.mesh = mesh::build_tube_mesh(spec);
  t.system =
      std::make_unique<ShellSystem>(t.mesh.x, t.mesh.director, t.mesh.thickness,
                                    t.mesh.connectivity, kernels::mitc4::Material{48870.0, 0.3});
  for (int n : t.mesh.node_sets.at("base"))
    for (std::size_t d = 0; d < 5; ++d) t.system->fix(5 * std::size_t(n) + d);
  return t;
}

/// The kernel benchmarks' meshes of robot C's outer tube (as peer_tube, base ring clamped).
struct KernelMesh {
  const char* label;
  int n_circ, n_axial;
  mesh::ElementType type;
};
constexpr KernelMesh kKernelMeshes[] = {
    {"peer_mitc4_16x120", 16, 120, mesh::ElementType::quad4},
    {"robot_mitc4_32x160", 32, 160, mesh::ElementType::quad4},
    {"robot_mitc6_16x80", 16, 80, mesh::ElementType::tri6},
    {"dram_mitc4_64x512", 64, 512, mesh::ElementType::quad4},
};

PeerTube kernel_tube(const KernelMesh& m) {
  mesh::TubeMeshSpec spec;
  spec.mid_radius = 1.22;
  spec.thickness = 0.22;
  spec.segments = {{SegmentKind::curved, 150.0, 93.0}};
  spec.n_circ = m.n_circ;
  spec.n_axial = {m.n_axial};
  spec.type = m.type;
  PeerTube t;
  t.mesh = mesh::build_tube_mesh(spec);
  t.system =
      std::make_unique<ShellSystem>(t.mesh.x, t.mesh.director, t.mesh.thickness,
                                    t.mesh.connectivity, kernels::mitc4::Material{48870.0, 0.3});
  for (int n : t.mesh.node_sets.at("base"))
    for (std::size_t d = 0; d < 5; ++d) t.system->fix(5 * std::size_t(n) + d);
  return t;
}

/// This machine's ceilings, the medians of perf/baseline_machine.json (2026-12-14), by threads.
double avx2_peak(int threads) { return threads == 1 ? 52.21e9 : 101.39e9; }
double sse2_peak(int threads) { return threads == 1 ? 23.02e9 : 44.73e9; }
double triad(int threads) { return threads == 1 ? 24.02e9 : 65.74e9; }

/// Sets up the benchmark's mesh and threads from its arguments (mesh, threads).
PeerTube kernel_setup(benchmark::State& state) {
  // The threads asked for, busy machine or not (solo mode would hide the scaling measured).
  exec::initialize({.threads = static_cast<int>(state.range(1)), .yield_to_neighbours = false});
  const KernelMesh& m = kKernelMeshes[static_cast<std::size_t>(state.range(0))];
  PeerTube t = kernel_tube(m);
  state.SetLabel(std::string(m.label) + ", " + std::to_string(t.system->elements()) +
                 " elements, " + std::to_string(t.system->dofs()) + " DOF");
  return t;
}

/// elements/s, flop/s and the fractions of peak, for `flops` per element.
void kernel_counters(benchmark::State& state, const ShellSystem& s, double flops) {
  const int threads = static_cast<int>(state.range(1));
  const double elements = double(s.elements()) * double(state.iterations());
  const auto rate = benchmark::Counter::kIsRate;
  state.counters["elements_per_s"] = benchmark::Counter(elements, rate);
  state.counters["flop_per_s"] = benchmark::Counter(elements * flops, rate);
  state.counters["of_avx2_peak"] = benchmark::Counter(elements * flops / avx2_peak(threads), rate);
  state.counters["of_sse2_peak"] = benchmark::Counter(elements * flops / sse2_peak(threads), rate);
}

void BM_ShellTangent(benchmark::State& state) {
  PeerTube t = kernel_setup(state);
  for (auto _ : state) benchmark::DoNotOptimize(t.system->evaluate(true));
  namespace fm = kernels::shell::flop_model;
  kernel_counters(state, *t.system, fm::element(int(t.system->nodes_per_element())).tangent);
}

void BM_ShellResidual(benchmark::State& state) {
  PeerTube t = kernel_setup(state);
  for (auto _ : state) benchmark::DoNotOptimize(t.system->evaluate(false));
  namespace fm = kernels::shell::flop_model;
  kernel_counters(state, *t.system, fm::element(int(t.system->nodes_per_element())).residual);
}

void BM_ApplyTangent(benchmark::State& state) {
  PeerTube t = kernel_setup(state);
  t.system->evaluate(true);
  ShellSystem::Vector x("x", t.system->dofs()), y("y", t.system->dofs());
  exec::deep_copy(x, 1.0);
  for (auto _ : state) {
    t.system->apply_tangent(x, y);
    benchmark::DoNotOptimize(y.data());
  }
  namespace fm = kernels::shell::flop_model;
  const ShellSystem& s = *t.system;
  kernel_counters(state, s, fm::element(int(s.nodes_per_element())).apply);
  const double bytes =
      fm::apply_bytes(s.elements(), s.nodes_per_element(), s.dofs()) * double(state.iterations());
  state.counters["byte_per_s"] = benchmark::Counter(bytes, benchmark::Counter::kIsRate);
  state.counters["of_triad"] = benchmark::Counter(bytes / triad(static_cast<int>(state.range(1))),
                                                  benchmark::Counter::kIsRate);
}

void BM_ApplyTangentOnTheFly(benchmark::State& state) {
  PeerTube t = kernel_setup(state);
  ShellSystem::Vector x("x", t.system->dofs()), y("y", t.system->dofs());
  exec::deep_copy(x, 1.0);
  for (auto _ : state) {
    t.system->apply_tangent_on_the_fly(x, y);
    benchmark::DoNotOptimize(y.data());
  }
  namespace fm = kernels::shell::flop_model;
  const fm::Counts c = fm::element(int(t.system->nodes_per_element()));
  kernel_counters(state, *t.system, c.stiffness + c.apply);
}

/// The phase's seconds in the profiling records ("" when absent).
double phase_seconds(const std::string& path) {
  for (const auto& r : exec::profiling::phase_records())
    if (r.name == path) return r.seconds;
  return 0.0;
}

void BM_NewtonStep(benchmark::State& state) {
  // The threads asked for, busy machine or not (solo mode would hide the scaling measured).
  exec::initialize({.threads = static_cast<int>(state.range(1)), .yield_to_neighbours = false});
  using kernels::LinearSolverKind;
  const LinearSolverKind kinds[] = {LinearSolverKind::direct, LinearSolverKind::cg_block_jacobi,
                                    LinearSolverKind::cg_two_level, LinearSolverKind::cg_two_level};
  const char* labels[] = {"direct", "cg_block_jacobi", "cg_two_level_rings", "cg_two_level_nodes"};
  const auto which = static_cast<std::size_t>(state.range(0));
  state.SetLabel(labels[which]);
  long iterations = 0, linear = 0;
  double linear_s = 0.0, setup_s = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    PeerTube t = peer_tube();
    const auto& distal = t.mesh.node_sets.at("distal");
    auto load = [&](double lambda, const ShellSystem::Vector& f) {
      for (std::size_t i = 0; i < f.size(); ++i) f(i) = 0.0;
      for (int n : distal) f(5 * std::size_t(n) + 1) = lambda * 2.9 / double(distal.size());
    };
    kernels::StaticOptions opt;
    opt.load_steps = 1;
    // This load step's residual stalls at ~1.0e-8 ||f|| with any linear solver (the direct one
    // too): at the default tolerance of 1e-8 the Newton count is a coin flip (11 to 25 seen), at
    // 1e-7 it is reached one quadratic step after 1e-6 on every path.
    opt.tolerance = 1e-7;
    opt.linear_solver = kinds[which];
    opt.krylov.relative_tolerance = 1e-8;
    opt.two_level.layout = kernels::tube_rings(t.mesh);
    if (which == 3) opt.two_level.smoother = kernels::RodSmoother::nodal_blocks;
    exec::profiling::set_enabled(true);  // phase_seconds reads the records
    exec::profiling::reset();
    state.ResumeTiming();
    const kernels::StaticReport rep = kernels::solve_static(*t.system, load, nullptr, opt);
    state.PauseTiming();
    if (!rep.converged) state.SkipWithError(rep.message.c_str());
    iterations += rep.iterations;
    for (long l : rep.linear_iterations) linear += l;
    linear_s += phase_seconds("linear_solve");
    setup_s += phase_seconds("linear_solve/preconditioner");
    state.ResumeTiming();
  }
  const double per = iterations ? 1.0 / double(iterations) : 0.0;
  state.counters["newton_iterations"] = double(iterations) / double(state.iterations());
  state.counters["s_per_newton_iteration"] = benchmark::Counter(
      double(iterations), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["krylov_per_newton"] = double(linear) * per;
  state.counters["s_linear_per_newton"] = linear_s * per;
  state.counters["s_setup_per_newton"] = setup_s * per;
}

/// (mesh, threads) for meshes [0, meshes) of kKernelMeshes.
void kernel_args(benchmark::internal::Benchmark* b, int meshes) {
  b->ArgNames({"mesh", "threads"});
  for (int m = 0; m < meshes; ++m)
    for (int threads : {1, 2}) b->Args({m, threads});
  b->UseRealTime()->Unit(benchmark::kMillisecond);
}
void three_meshes(benchmark::internal::Benchmark* b) { kernel_args(b, 3); }
void four_meshes(benchmark::internal::Benchmark* b) { kernel_args(b, 4); }
BENCHMARK(BM_ShellTangent)->Apply(three_meshes);
BENCHMARK(BM_ShellResidual)->Apply(three_meshes);
BENCHMARK(BM_ApplyTangent)->Apply(four_meshes);
BENCHMARK(BM_ApplyTangentOnTheFly)->Apply(three_meshes);
BENCHMARK(BM_NewtonStep)
    ->Args({0, 1})
    ->Args({0, 2})
    ->Args({1, 2})
    ->Args({2, 1})
    ->Args({2, 2})
    ->Args({3, 2})
    // On a shared machine the least disturbed run is the best estimate: report it beside the
    // median (with --benchmark_repetitions).
    ->ComputeStatistics("min",
                        [](const std::vector<double>& v) {
                          return *std::min_element(v.begin(), v.end());
                        })
    ->Iterations(1)
    ->UseRealTime()
    ->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
