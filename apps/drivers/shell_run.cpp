// SPDX-License-Identifier: MIT
#include "apps/drivers/shell_run.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <string>

#include "apps/drivers/actuation_schedule.hpp"
#include "apps/drivers/section_frame.hpp"
#include "core/dynamics/schemes.hpp"
#include "core/dynamics/time_integrator.hpp"
#include "core/exec/execution_space.hpp"
#include "core/exec/view.hpp"
#include "core/mesh/tube_mesh.hpp"
#include "core/model/shell_mesh_plan.hpp"
#include "kernels/shell/rod_coarse_space.hpp"
#include "kernels/shell/shell_dynamics.hpp"
#include "kernels/shell/shell_mass.hpp"

namespace ctrfe::drivers {

using namespace ctrfe::kernels;  // the shell kernels this driver runs

namespace {

/// Thrown by the step callback to leave advance_to after the step at which a stop was asked for
/// (the integrator's state is that of the accepted step).
struct StopRequested {};

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using std::numbers::pi;
constexpr double kDeg = pi / 180.0;

dynamics::LinearSolver linear_solver(const std::string& name) {
  if (name == "direct") return dynamics::LinearSolver::direct;
  if (name == "cg_block_jacobi") return dynamics::LinearSolver::cg_block_jacobi;
  return dynamics::LinearSolver::cg_two_level;  // the loader allows these three only
}

/// The tube's mesh (core/model/shell_mesh_plan.hpp).
mesh::ShellMesh tube_mesh(const Tube& tube, const ShellOptions& o) {
  return mesh::build_tube_mesh(tube_mesh_spec(tube, o));
}

}  // namespace

RunResult run_shell(const Scene& scene, const ShellRunControl& control) {
  const auto wall_start = std::chrono::steady_clock::now();
  const auto elapsed = [&wall_start] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  };
  const ShellCheckpoint* resume = control.resume;
  if (resume && resume->scene_text != scene.resolved_text)
    throw std::invalid_argument(
        "the checkpoint is of another scene (or other --set overrides) than this run's");
  if (scene.tubes.size() != 1)
    throw std::invalid_argument(
        "run_shell runs a single tube (a two-tube robot: run_robot, robot_run.hpp); the scene "
        "has " +
        std::to_string(scene.tubes.size()) + " tubes");
  const Tube& tube = scene.tubes.front();
  const ShellOptions& o = scene.shell;
  const std::vector<ActuationLeg> legs = actuation_schedule(scene.actuation, o.rate_deg_per_s);
  const double start_deg = legs.front().a0_deg;

  mesh::ShellMesh m = tube_mesh(tube, o);
  // Turned rigidly about the base tangent: the stress-free state at the run's first input angle.
  mesh::move_rigidly(
      m, Eigen::AngleAxisd(tube.base_rotation + start_deg * kDeg, Vec3::UnitZ()).matrix(),
      Vec3::Zero());
  ShellSystem shell(m.x, m.director, m.thickness, m.connectivity,
                    mitc4::Material{tube.material.youngs_modulus, tube.material.poisson_ratio});
  ShellDynamics sys(shell,
                    ShellMass(m.x, m.director, m.thickness, m.connectivity, tube.material.density,
                              o.mass == "consistent" ? MassKind::consistent : MassKind::lumped));
  sys.prescribe(m.node_sets.at("base"), [&legs, start_deg](double t) {
    RigidMotion r;
    r.rotation =
        Eigen::AngleAxisd((motor_angle_at(legs, t) - start_deg) * kDeg, Vec3::UnitZ()).matrix();
    return r;
  });
  // The base turns the whole free tube with it: carry the free nodes along (the predictor that
  // saves Newton half its iterations here, tests/shell/test_shell_dynamics.cpp).
  sys.predict_by_carrying(true);
  dynamics::DynamicOptions opt;
  opt.dt = scene.actuation.step_deg / o.rate_deg_per_s;
  opt.linear_solver = linear_solver(o.linear_solver);
  opt.predictor = dynamics::Predictor::system;
  opt.newton.tolerance = o.newton_tolerance;
  opt.newton.increment_tolerance = o.increment_tolerance;
  opt.newton.max_iterations = o.max_newton_iterations;
  opt.stepping.max_cuts = o.max_cuts;
  opt.krylov.relative_tolerance = o.krylov_tolerance;
  opt.record_series = false;  // the run keeps its own columns
  if (opt.linear_solver == dynamics::LinearSolver::cg_two_level) {
    RodCoarseOptions rod;
    rod.layout = tube_rings(m);
    sys.enable_two_level(rod);
  }
  opt.rayleigh = {o.rayleigh_alpha, o.rayleigh_beta};
  dynamics::SchemeParameters scheme_parameters;
  scheme_parameters.gamma = o.gamma;
  scheme_parameters.rho_infinity = o.rho_infinity;
  scheme_parameters.alpha = o.hht_alpha;
  dynamics::TimeIntegrator ti(sys, dynamics::make_scheme(o.scheme, scheme_parameters), opt);

  const std::vector<int>& distal = m.node_sets.at("distal");
  const int marker = m.node_sets.at("marker")[0];
  const Mat3 distal_ref = section_frame(shell, distal, marker, true);
  const TubeRings rings = tube_rings(m);

  RunResult result = resume ? resume->partial : RunResult{};
  result.fidelity = "shell";
  result.version = CTRFE_VERSION;
  result.threads = exec::concurrency();
  result.scene_name = scene.name;
  result.scene_text = scene.resolved_text;
  SweepResult* sweep = nullptr;
  double unwrapped = resume ? resume->unwrapped : 0.0;
  double last_backbone = resume ? resume->last_backbone : -1e300;
  long krylov_before = 0, step_offset = resume ? resume->steps : 0;
  double last_checkpoint = 0.0;
  std::size_t leg = resume ? resume->leg : 0;
  const double end_time = legs.back().t1;
  const long nominal_steps = long(std::llround(end_time / opt.dt));
  std::string direction = legs.front().direction;
  ti.on_step = [&](const dynamics::StepRecord& rec) {
    const double alpha_m = motor_angle_at(legs, rec.time);
    const Mat3 f = section_frame(shell, distal, marker, false);
    const Mat3 rel = f * distal_ref.transpose();  // the distal section's turn since the start
    const double about_z = std::atan2(rel(1, 0) - rel(0, 1), rel(0, 0) + rel(1, 1));
    unwrapped += std::remainder(about_z - std::remainder(unwrapped, 2 * pi), 2 * pi);
    const double alpha_L = start_deg + unwrapped / kDeg;
    const Vec3 c = ring_centre(shell, rings, rings.rings - 1);  // the distal ring's
    const Eigen::Quaterniond q(f);
    sweep->alpha_m_deg.push_back(alpha_m);
    sweep->alpha_L_deg.push_back(alpha_L);
    sweep->tip_position.push_back({c.x(), c.y(), c.z()});
    sweep->tip_quaternion.push_back({q.w(), q.x(), q.y(), q.z()});
    sweep->tube_tip_angle_deg.push_back({alpha_L});
    sweep->newton_iterations += rec.newton_iterations;
    sweep->continuation_steps += rec.step > 0 ? 1 : 0;
    const long step = rec.step + step_offset;
    const long krylov = ti.totals().linear_iterations - krylov_before;
    krylov_before = ti.totals().linear_iterations;
    series_column(result, "time", "s").values.push_back(rec.time);
    series_column(result, "dt", "s").values.push_back(rec.dt);
    series_column(result, "alpha_m_deg", "deg").values.push_back(alpha_m);
    series_column(result, "alpha_L_deg", "deg").values.push_back(alpha_L);
    series_column(result, "lag_deg", "deg").values.push_back(alpha_m - alpha_L);
    series_column(result, "kinetic_energy", "mJ").values.push_back(rec.kinetic_energy);
    series_column(result, "strain_energy", "mJ").values.push_back(rec.strain_energy);
    series_column(result, "newton_iterations", "1").values.push_back(rec.newton_iterations);
    series_column(result, "krylov_iterations", "1").values.push_back(double(krylov));
    series_column(result, "cuts", "1").values.push_back(rec.cuts);
    if (std::abs(alpha_m - last_backbone) >= o.backbone_every_deg - 1e-9 ||
        rec.time >= end_time - 1e-12) {
      last_backbone = alpha_m;
      result.backbones.push_back({alpha_m, direction, ring_centres(shell, rings)});
    }
    if (control.progress) {
      ShellProgress pr;
      pr.step = step;
      pr.nominal_steps = nominal_steps;
      pr.time = rec.time;
      pr.end_time = end_time;
      pr.alpha_m_deg = alpha_m;
      pr.alpha_L_deg = alpha_L;
      pr.newton_iterations = rec.newton_iterations;
      pr.krylov_iterations = krylov;
      pr.cuts = rec.cuts;
      if (rec.cuts > 0) pr.cut_reason = ti.totals().last_failure;
      pr.elapsed_s = elapsed();
      control.progress(pr);
    }
    const bool unfinished = rec.time < end_time - 1e-12;
    const bool stop =
        unfinished &&
        ((control.stop_after_steps >= 0 && step >= control.stop_after_steps && rec.step > 0) ||
         (control.cancelled && control.cancelled()));
    if (control.checkpoint && rec.step > 0 && rec.time < end_time - 1e-12 &&
        (stop || elapsed() - last_checkpoint >= control.checkpoint_every_s)) {
      last_checkpoint = elapsed();
      ShellCheckpoint ck;
      ck.scene_text = scene.resolved_text;
      ck.time = rec.time;
      ck.leg = leg;
      ck.steps = step;
      ck.unwrapped = unwrapped;
      ck.last_backbone = last_backbone;
      ck.state = shell.save();
      ck.velocity = exec::host_copy(ti.velocity());
      ck.acceleration = exec::host_copy(ti.acceleration());
      ck.partial = result;
      ck.partial.wall_s = elapsed() + (resume ? resume->partial.wall_s : 0.0);
      control.checkpoint(ck);
    }
    if (stop) throw StopRequested{};
  };

  if (!resume) result.sweeps.reserve(legs.size());
  for (; leg < legs.size(); ++leg) {
    direction = legs[leg].direction;
    if (resume && leg == resume->leg) {
      // Go on in the checkpoint's sweep from its state: configuration, rates, time.
      if (result.sweeps.size() != leg + 1)
        throw std::invalid_argument("the checkpoint's results do not match its sweep index");
      result.sweeps.reserve(legs.size());
      sweep = &result.sweeps[leg];
      shell.restore(resume->state);
      if (resume->velocity.size() != shell.dofs() || resume->acceleration.size() != shell.dofs())
        throw std::invalid_argument("the checkpoint's state is of another mesh");
      const auto on_step = std::move(ti.on_step);
      // Records the state again: not into the results.
      ti.initialize(resume->time, exec::device_copy("v", resume->velocity),
                    exec::device_copy("a", resume->acceleration));
      ti.on_step = on_step;
    } else {
      if (leg == 0) {
        result.sweeps.push_back(SweepResult{});
        result.sweeps.back().direction = legs[leg].direction;
        sweep = &result.sweeps.back();
        ti.initialize(0.0);  // at rest, stress-free; records the initial state
      } else {
        // The reversal's state opens the next sweep too.
        result.sweeps.push_back(sweep_after(result.sweeps[leg - 1], legs[leg].direction));
        sweep = &result.sweeps.back();
      }
    }
    dynamics::DynamicReport rep;
    try {
      rep = ti.advance_to(legs[leg].t1);
    } catch (const StopRequested&) {
      if (control.stopped) *control.stopped = true;
      result.wall_s = elapsed() + (resume ? resume->partial.wall_s : 0.0);
      return result;
    }
    if (!rep.completed)
      throw ShellRunError("the " + legs[leg].direction + " sweep stopped at t = " +
                          std::to_string(rep.time) + " s: " + rep.message);
  }
  result.wall_s = elapsed() + (resume ? resume->partial.wall_s : 0.0);
  return result;
}

}  // namespace ctrfe::drivers
