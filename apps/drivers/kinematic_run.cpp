// SPDX-License-Identifier: MIT
#include "apps/drivers/kinematic_run.hpp"

#include <chrono>
#include <cmath>
#include <exception>
#include <numbers>

#include "core/exec/execution_space.hpp"
#include "core/exec/parallel.hpp"
#include "core/exec/profiling.hpp"
#include "core/kinematic/backbone.hpp"
#include "core/kinematic/branch_tracer.hpp"

namespace ctrfe::drivers {

using namespace ctrfe::kinematic;  // the model this driver runs

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;
constexpr double kBackboneSpacingDeg = 45.0;

struct DirectionPlan {
  std::string name;
  double from, to;  // [rad]
};

std::vector<DirectionPlan> plan(const ActuationSweep& a) {
  std::vector<DirectionPlan> out;
  if (a.cw) out.push_back({"cw", a.from_deg / kDeg, a.to_deg / kDeg});
  if (a.ccw) out.push_back({"ccw", a.to_deg / kDeg, a.from_deg / kDeg});
  return out;
}

SweepResult to_sweep_result(const std::string& name, const SweepTrace& t) {
  SweepResult r;
  r.direction = name;
  r.newton_iterations = t.newton_iterations;
  r.continuation_steps = t.continuation_steps;
  for (const auto& s : t.states) {
    r.alpha_m_deg.push_back(s.motor * kDeg);
    r.alpha_L_deg.push_back(s.alpha * kDeg);
    std::vector<double> tips(static_cast<std::size_t>(s.x.size()));
    for (Eigen::Index i = 0; i < s.x.size(); ++i) tips[static_cast<std::size_t>(i)] = s.x(i) * kDeg;
    r.tube_tip_angle_deg.push_back(std::move(tips));
  }
  for (const auto& s : t.snaps)
    r.snaps.push_back({s.motor * kDeg, s.alpha_before * kDeg, s.alpha_after * kDeg});
  r.tip_position.resize(t.states.size());
  r.tip_quaternion.resize(t.states.size());
  return r;
}

/// States to draw backbones of: every kBackboneSpacingDeg of input, and both sides of each snap.
std::vector<std::size_t> backbone_states(const SweepTrace& t) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < t.states.size(); ++i) {
    const double deg = t.states[i].motor * kDeg;
    const double r = std::remainder(deg, kBackboneSpacingDeg);
    const bool at_snap = i + 1 < t.states.size() && t.states[i + 1].motor == t.states[i].motor;
    const bool after_snap = i > 0 && t.states[i - 1].motor == t.states[i].motor;
    if (std::abs(r) < 1e-9 || at_snap || after_snap) out.push_back(i);
  }
  return out;
}

}  // namespace

RunResult run_kinematic(const Scene& scene, const std::function<bool()>& cancelled) {
  const auto start = std::chrono::steady_clock::now();
  exec::profiling::ScopedRegion region("kinematic");
  const TubeSet set = TubeSet::from_scene(scene);
  const TwistBvp bvp(set, scene.kinematic.newton_tolerance, scene.kinematic.max_newton_iterations);
  const BranchTracer tracer(bvp, cancelled);
  const std::vector<DirectionPlan> dirs = plan(scene.actuation);
  const double step = scene.actuation.step_deg / kDeg;

  // Sweeps, one per thread. Exceptions cannot cross an OpenMP region: keep them, rethrow after.
  std::vector<SweepTrace> traces(dirs.size());
  std::vector<std::exception_ptr> errors(dirs.size());
  exec::host_parallel_for("kinematic::sweep", dirs.size(), [&](std::size_t d) {
    try {
      traces[d] = tracer.sweep(dirs[d].from, dirs[d].to, step, bvp.rigid_guess(dirs[d].from));
    } catch (...) {
      errors[d] = std::current_exception();
    }
  });
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);

  RunResult result;
  result.fidelity = "kinematic";
  result.scene_name = scene.name;
  result.scene_text = scene.resolved_text;
  result.version = CTRFE_VERSION;
  result.threads = exec::concurrency();
  for (std::size_t d = 0; d < dirs.size(); ++d)
    result.sweeps.push_back(to_sweep_result(dirs[d].name, traces[d]));

  // Tip poses of all states of all sweeps, as one flat index range.
  std::vector<std::pair<std::size_t, std::size_t>> index;
  for (std::size_t d = 0; d < dirs.size(); ++d)
    for (std::size_t i = 0; i < traces[d].states.size(); ++i) index.emplace_back(d, i);
  exec::host_parallel_for("kinematic::tip_pose", index.size(), [&](std::size_t k) {
    const auto [d, i] = index[k];
    const TipPose pose = tip_pose(set, traces[d].states[i].x);
    result.sweeps[d].tip_position[i] = {pose.position.x(), pose.position.y(), pose.position.z()};
    const Eigen::Quaterniond& q = pose.orientation;
    result.sweeps[d].tip_quaternion[i] = {q.w(), q.x(), q.y(), q.z()};
  });

  for (std::size_t d = 0; d < dirs.size(); ++d)
    for (std::size_t i : backbone_states(traces[d])) {
      Backbone b;
      b.alpha_m_deg = traces[d].states[i].motor * kDeg;
      b.direction = dirs[d].name;
      for (const auto& p :
           backbone_curve(set, traces[d].states[i].x, scene.kinematic.backbone_points))
        b.points.push_back({p.x(), p.y(), p.z()});
      result.backbones.push_back(std::move(b));
    }
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace ctrfe::drivers
