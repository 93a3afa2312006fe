// SPDX-License-Identifier: MIT
/// @file bench_kinematic.cpp
/// Google Benchmark of the torsion-only kinematic model (perf/README.md lists what each measures).
///
/// - BM_StateSolve/<robot>/threads:1: converged states per second along one branch, warm-started
///   (TwistBvp::solve from the previous state's tip angles, motor input in 1 deg steps).
/// - BM_StateSolveBatch/threads:{1,2}: the same over 64 independent designs in a parallel_for.
/// - BM_FullSweep/<robot>/threads:{1,2}: run_kinematic end to end (CW and CCW traced in parallel,
///   tip poses, backbone curves).
/// - BM_Shot/robot_c/jacobian:{0,1}: one RK4 shot of the N-tube model, the unit of Newton's cost.
/// - BM_ScalarModel/robot_c: one evaluation of the scalar two-tube form, the reference for a shot.
///
/// The multithreaded benchmarks use real time: the default CPU time is the main thread's only, so
/// rates from it would count two threads' work against one thread's clock.

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <exception>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "apps/drivers/kinematic_run.hpp"
#include "core/exec/execution_space.hpp"
#include "core/exec/parallel.hpp"
#include "core/kinematic/tube_set.hpp"
#include "core/kinematic/twist_bvp.hpp"
#include "core/kinematic/two_tube_scalar.hpp"
#include "core/model/scene.hpp"
#include "io/scene_loader.hpp"

namespace {

using ctrfe::Scene;
namespace kin = ctrfe::kinematic;

constexpr double kDeg = std::numbers::pi / 180.0;

/// Paper robots (Table 1): precurvature radii of the outer and the inner tube [mm].
struct RobotSpec {
  const char* name;
  double rho_outer, rho_inner;
};
constexpr RobotSpec kRobots[] = {
    {"robot_a", 242.0, 260.0}, {"robot_b", 154.0, 154.0}, {"robot_c", 93.0, 93.0}};

/// The scenes/robot_*.toml geometry built in code, for designs that have no scene file (the batch)
/// and as the fallback when the loader cannot read a scene file.
Scene two_tube_scene(const std::string& name, double rho_outer, double rho_inner) {
  Scene s;
  s.source = "<bench_kinematic>";
  s.name = name;
  s.fidelity = ctrfe::Fidelity::kinematic;
  ctrfe::Tube outer;
  outer.name = "outer";
  outer.outer_diameter = 2.66;
  outer.wall = 0.22;
  outer.material = ctrfe::nitinol();
  outer.base_position = 0.0;
  outer.segments = {{ctrfe::SegmentKind::curved, 150.0, rho_outer}};
  ctrfe::Tube inner;
  inner.name = "inner";
  inner.outer_diameter = 2.19;
  inner.wall = 0.44;
  inner.material = ctrfe::nitinol();
  inner.base_position = -18.0;  // the straight transmission behind the front plate
  inner.segments = {{ctrfe::SegmentKind::straight, 18.0, 0.0},
                    {ctrfe::SegmentKind::curved, 150.0, rho_inner}};
  s.tubes = {outer, inner};
  s.actuation.tube = "inner";
  s.actuation.tube_index = 1;
  s.actuation.from_deg = 0.0;
  s.actuation.to_deg = 360.0;
  s.actuation.step_deg = 1.0;
  return s;
}

/// The robot's scene file when the loader reads it, so the benchmark times what `ctrfe run` runs;
/// the same geometry built in code otherwise. Called before the run: the source goes into the
/// benchmark context (printed and stored in the JSON), and scene parsing stays out of the timings.
Scene load_robot(const RobotSpec& r) {
  const std::string path = std::string(CTRFE_SOURCE_DIR) + "/scenes/" + r.name + ".toml";
  try {
    Scene s = ctrfe::load_scene(path);
    benchmark::AddCustomContext(std::string("scene_") + r.name, path);
    return s;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_kinematic: %s not loaded (%s); using the built-in geometry\n",
                 path.c_str(), e.what());
    benchmark::AddCustomContext(std::string("scene_") + r.name, "built-in (loader failed)");
    return two_tube_scene(r.name, r.rho_outer, r.rho_inner);
  }
}

/// One design ready to walk: the tube set must outlive the BVP that points at it.
struct Design {
  explicit Design(const Scene& scene)
      : set(kin::TubeSet::from_scene(scene)),
        bvp(set, scene.kinematic.newton_tolerance, scene.kinematic.max_newton_iterations) {}
  Design(const Design&) = delete;
  Design& operator=(const Design&) = delete;
  kin::TubeSet set;
  kin::TwistBvp bvp;
};

struct WalkTotals {
  long states = 0;
  long newton = 0;
  bool converged = true;
};

/// Walks the motor input from 0 to last_deg in 1 deg steps, each state solved from the previous
/// one's tip angles (the first from the untwisted state, which is exact at 0 deg). With `secant`,
/// the guess is extrapolated from the two previous states instead: not part of the target
/// (perf/README.md, "Target: >= 100,000 states/s on one core for two tubes"), but it shows how
/// much of the cost is the predictor's.
WalkTotals walk(const kin::TwistBvp& bvp, int last_deg, kin::Vec& x, kin::Shot& shot,
                bool secant = false) {
  WalkTotals t;
  x = bvp.rigid_guess(0.0);
  kin::Vec prev = x;
  for (int deg = 0; deg <= last_deg; ++deg) {
    if (secant && deg >= 2) {
      const kin::Vec here = x;
      x += x - prev;
      prev = here;
    } else {
      prev = x;
    }
    const kin::NewtonReport rep = bvp.solve(deg * kDeg, x, shot);
    t.converged = t.converged && rep.converged;
    t.newton += rep.iterations;
    ++t.states;
  }
  benchmark::DoNotOptimize(x.data());
  return t;
}

/// Newton iterations count the steps taken; each state also costs one more shot, the one that finds
/// the residual below tolerance (so shots per state = newton_per_state + 1).
void set_state_counters(benchmark::State& state, long states, long newton) {
  const double n = static_cast<double>(states);
  state.counters["states_per_s"] = benchmark::Counter(n, benchmark::Counter::kIsRate);
  state.counters["newton_per_state"] =
      benchmark::Counter(states > 0 ? static_cast<double>(newton) / n : 0.0);
}

// --- 1. one branch, one thread ------------------------------------------------------------------

void bm_state_solve(benchmark::State& state, const Scene& scene, int last_deg, bool secant) {
  const Design d(scene);
  kin::Vec x;
  kin::Shot shot;
  long states = 0, newton = 0;
  for (auto _ : state) {
    const WalkTotals t = walk(d.bvp, last_deg, x, shot, secant);
    if (!t.converged) {
      state.SkipWithError("Newton did not converge on the walk");
      break;
    }
    states += t.states;
    newton += t.newton;
  }
  set_state_counters(state, states, newton);
}

// --- 2. a batch of independent designs ----------------------------------------------------------

constexpr int kBatchDesigns = 64;
constexpr int kBatchLastDeg = 180;

/// Batch slot -> design index by bit reversal: parallel_for gives each thread one contiguous chunk
/// (schedule(static)), and the designs' cost grows with curvature (RK4 steps scale with
/// sqrt(kappa_1 kappa_2)), so slots in curvature order would load the last thread with the stiff
/// designs. Reversed bits give every power-of-two chunk the same mix.
int design_of_slot(int slot) {
  int d = 0;
  for (int b = 0, s = slot; b < 6; ++b, s >>= 1) d = (d << 1) | (s & 1);
  return d;
}

void bm_state_solve_batch(benchmark::State& state, int threads) {
  static_assert(kBatchDesigns == 64, "design_of_slot reverses 6 bits");
  ctrfe::exec::initialize(threads);
  std::vector<std::unique_ptr<Design>> designs;
  for (int slot = 0; slot < kBatchDesigns; ++slot) {
    // Radii evenly between robot A's (least coupled) and robot C's (bistable; its branch is still
    // unique up to 180 deg, so every design's walk stays on one branch).
    const double t = design_of_slot(slot) / static_cast<double>(kBatchDesigns - 1);
    designs.push_back(std::make_unique<Design>(
        two_tube_scene("batch", 242.0 + t * (93.0 - 242.0), 260.0 + t * (93.0 - 260.0))));
  }
  std::vector<kin::Vec> x(kBatchDesigns);
  std::vector<kin::Shot> shots(kBatchDesigns);
  std::vector<WalkTotals> totals(kBatchDesigns);
  long states = 0, newton = 0;
  for (auto _ : state) {
    ctrfe::exec::host_parallel_for("bench::batch", designs.size(), [&](std::size_t i) {
      totals[i] = walk(designs[i]->bvp, kBatchLastDeg, x[i], shots[i]);
    });
    bool ok = true;
    for (const WalkTotals& t : totals) {
      ok = ok && t.converged;
      states += t.states;
      newton += t.newton;
    }
    if (!ok) {
      state.SkipWithError("Newton did not converge on a design's walk");
      break;
    }
  }
  set_state_counters(state, states, newton);
  ctrfe::exec::initialize(1);
}

// --- 3. run_kinematic end to end ----------------------------------------------------------------

void bm_full_sweep(benchmark::State& state, const Scene& scene, int threads) {
  ctrfe::exec::initialize(threads);
  long states = 0, newton = 0, sweeps = 0;
  for (auto _ : state) {
    try {
      const ctrfe::RunResult result = ctrfe::drivers::run_kinematic(scene);
      for (const auto& s : result.sweeps) {
        states += static_cast<long>(s.alpha_m_deg.size());
        newton += s.newton_iterations;
      }
      benchmark::DoNotOptimize(result.sweeps.data());
    } catch (const std::exception& e) {
      state.SkipWithError(e.what());
      break;
    }
    ++sweeps;
  }
  // One "sweep" is one run_kinematic: the CW and the CCW direction together.
  state.counters["sweeps_per_s"] =
      benchmark::Counter(static_cast<double>(sweeps), benchmark::Counter::kIsRate);
  set_state_counters(state, states, newton);
  ctrfe::exec::initialize(1);
}

// --- cost of one shot ---------------------------------------------------------------------------

void bm_shot(benchmark::State& state, const Scene& scene, bool jacobian) {
  const Design d(scene);
  kin::Vec x = d.bvp.rigid_guess(0.0);
  kin::Shot shot;
  double phase = 0.0;
  for (auto _ : state) {
    // A varying tip angle keeps the compiler from hoisting the shot out of the loop.
    phase += 1e-3;
    x(1) = phase;
    d.bvp.shoot(x, shot, jacobian);
    benchmark::DoNotOptimize(shot.base_angle.data());
    benchmark::DoNotOptimize(shot.jacobian.data());
  }
  state.counters["shots_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  int steps = 0;
  for (const auto& iv : d.set.intervals()) steps += iv.couplings.empty() ? 0 : iv.steps;
  state.counters["rk4_steps"] = benchmark::Counter(steps);
}

// --- 4. the scalar two-tube form ----------------------------------------------------------------

void bm_scalar_model(benchmark::State& state, const Scene& scene) {
  const kin::TwoTubeScalar model = kin::TwoTubeScalar::from_scene(scene);
  double alpha_L = 0.0;
  for (auto _ : state) {
    alpha_L += 1e-3;
    const kin::TwoTubeScalar::Point p = model.at_tip_twist(alpha_L);
    benchmark::DoNotOptimize(p);
  }
  state.counters["evals_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void register_all() {
  // Loaded once, before the run; the lambdas refer to these for the whole program. Names come from
  // kRobots, not from the files, so the benchmark names stay put whatever a scene calls itself.
  static std::vector<Scene> robots;
  for (const RobotSpec& r : kRobots) robots.push_back(load_robot(r));
  std::vector<std::string> names;
  for (const RobotSpec& r : kRobots) names.emplace_back(r.name);
  const Scene& robot_c = robots[2];

  // Robots A and B are monostable: the branch is unique over the whole turn. Robot C snaps at about
  // 194 deg CW, past which the walk at fixed input would leave the branch; 0..180 stays on it.
  for (bool secant : {false, true})
    for (std::size_t k = 0; k < robots.size(); ++k) {
      const Scene& sc = robots[k];
      const int last = &sc == &robot_c ? 180 : 360;
      benchmark::RegisterBenchmark(
          ((secant ? "BM_StateSolveSecant/" : "BM_StateSolve/") + names[k] + "/threads:1").c_str(),
          [&sc, last, secant](benchmark::State& s) { bm_state_solve(s, sc, last, secant); })
          ->Unit(benchmark::kMicrosecond);
    }
  for (int threads : {1, 2})
    benchmark::RegisterBenchmark(
        ("BM_StateSolveBatch/threads:" + std::to_string(threads)).c_str(),
        [threads](benchmark::State& s) { bm_state_solve_batch(s, threads); })
        ->UseRealTime()
        ->Unit(benchmark::kMillisecond);
  for (std::size_t k = 0; k < robots.size(); ++k)
    for (int threads : {1, 2}) {
      const Scene& sc = robots[k];
      benchmark::RegisterBenchmark(
          ("BM_FullSweep/" + names[k] + "/threads:" + std::to_string(threads)).c_str(),
          [&sc, threads](benchmark::State& s) { bm_full_sweep(s, sc, threads); })
          ->UseRealTime()
          ->Unit(benchmark::kMillisecond);
    }
  for (bool jac : {false, true})
    benchmark::RegisterBenchmark(
        ("BM_Shot/" + names[2] + "/jacobian:" + (jac ? "1" : "0")).c_str(),
        [&robot_c, jac](benchmark::State& s) { bm_shot(s, robot_c, jac); });
  benchmark::RegisterBenchmark(("BM_ScalarModel/" + names[2]).c_str(),
                               [&robot_c](benchmark::State& s) { bm_scalar_model(s, robot_c); });
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  register_all();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
