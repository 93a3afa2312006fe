// SPDX-License-Identifier: MIT
#include "apps/drivers/robot_run.hpp"

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "apps/drivers/actuation_schedule.hpp"
#include "apps/drivers/robot_actuation.hpp"
#include "apps/drivers/robot_assembly.hpp"
#include "apps/drivers/robot_turn.hpp"
#include "apps/drivers/section_frame.hpp"
#include "core/exec/execution_space.hpp"

namespace ctrfe::drivers {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

/// Thrown from the step callbacks to leave the integrator: a cancel without a checkpoint
/// (nothing kept), and a stop with one (the partial results returned).
struct Cancel {};
struct Stop {};

/// Both tubes' current node positions, the outer tube's first.
std::vector<std::array<double, 3>> positions(const AssembledRobot& r) {
  std::vector<std::array<double, 3>> p;
  for (const kernels::ShellSystem* shell : {r.outer.get(), r.inner.get()})
    for (std::size_t n = 0; n < shell->nodes(); ++n) {
      const Eigen::Vector3d x = shell->position(n);
      p.push_back({x.x(), x.y(), x.z()});
    }
  return p;
}

/// The surfaces' mesh at the assembled state: both tubes' cells, the inner's renumbered after
/// the outer's nodes.
SurfaceSeries surface_mesh(const AssembledRobot& r) {
  SurfaceSeries sf;
  sf.points = positions(r);
  sf.outer_points = int(r.outer->nodes());
  const bool quad = r.outer_mesh.type == mesh::ElementType::quad4;
  sf.cell_type = quad ? "quad" : "triangle6";
  sf.nodes_per_cell = quad ? 4 : 6;
  int offset = 0;
  for (const mesh::ShellMesh* m : {&r.outer_mesh, &r.inner_mesh}) {
    for (std::size_t e = 0; e < m->connectivity.extent(0); ++e)
      for (std::size_t a = 0; a < m->connectivity.extent(1); ++a)
        sf.cells.push_back(offset + m->connectivity(e, a));
    offset += int(m->nodes());
  }
  return sf;
}

}  // namespace

RunResult run_robot(const Scene& scene, const RobotRunControl& control) {
  const auto wall_start = std::chrono::steady_clock::now();
  const auto elapsed = [&wall_start] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  };
  if (scene.tubes.size() != 2)
    throw std::invalid_argument("run_robot: a scene of two tubes, not " +
                                std::to_string(scene.tubes.size()));
  if (scene.actuation.tube_index != 1)
    throw std::invalid_argument(
        "run_robot: actuation.tube must be the inner tube (\"" + scene.tubes[1].name +
        "\"): the shell fidelity turns the inner base behind the plate, the outer base fixed");
  const auto say = [&](const std::string& s) {
    if (control.phase) control.phase(s);
  };
  const RobotCheckpoint* resume = control.resume;
  if (resume && resume->scene_text != scene.resolved_text)
    throw std::invalid_argument(
        "run_robot: the checkpoint is of another scene (or other --set overrides) than this run's");

  RobotAssemblyOptions assembly;
  assembly.contact.eps_N = scene.contact.barrier;
  say("straighten: both tubes meshed stress-free, straightened onto the axis, bases clamped");
  AssembledRobot robot = straighten_robot(scene, assembly);
  say("release: the curvatures grown from 0 to the tubes' own with contact on (" +
      std::to_string(assembly.release.load_steps) + " load steps)");
  // Each load step of the release reported, and a stop asked for honoured between them (the
  // release of the paper preset takes a minute).
  assembly.release.on_step = [&](const contact::TubePairStaticStep& st) {
    char line[160];
    std::snprintf(line, sizeof line,
                  "release: mu %.4f %s after %d Newton iterations, %d contact points, %.1f s",
                  st.load_factor, st.accepted ? "accepted" : "cut", st.iterations, st.active,
                  st.seconds);
    say(line);
    if (control.cancelled && control.cancelled()) throw Cancel{};
  };
  try {
    release_robot(robot, assembly);
  } catch (const Cancel&) {
    throw RobotRunCancelled("the robot run was stopped during the assembly's release");
  } catch (const std::runtime_error& e) {
    throw ShellRunError(std::string("the assembly failed: ") + e.what());
  }

  RobotActuationOptions o;
  o.legs = actuation_schedule(scene.actuation, scene.shell.rate_deg_per_s);
  o.dt = scene.actuation.step_deg / scene.shell.rate_deg_per_s;
  o.dissipation.damping_normal = scene.contact.damping_normal;
  o.dissipation.damping_tangential = scene.contact.damping_tangential;
  o.dissipation.friction = scene.contact.friction;
  o.dissipation.friction_velocity = scene.contact.friction_velocity;
  o.newton.max_iterations = std::max(o.newton.max_iterations, scene.shell.max_newton_iterations);
  o.stepping.max_cuts = std::max(o.stepping.max_cuts, scene.shell.max_cuts);
  o.scheme = scene.shell.scheme;
  o.scheme_parameters.gamma = scene.shell.gamma;
  o.scheme_parameters.rho_infinity = scene.shell.rho_infinity;
  o.scheme_parameters.alpha = scene.shell.hht_alpha;
  o.rayleigh = {scene.shell.rayleigh_alpha, scene.shell.rayleigh_beta};
  o.mass = scene.shell.mass;

  RunResult result = resume ? resume->partial : RunResult{};
  result.fidelity = "shell";
  result.version = CTRFE_VERSION;
  result.threads = exec::concurrency();
  result.scene_name = scene.name;
  result.scene_text = scene.resolved_text;
  const double end_time = o.legs.back().t1;
  const long nominal_steps = long(std::llround(end_time / o.dt));
  double last_backbone = resume ? resume->last_backbone : -1e300;
  const std::vector<int>& distal = robot.inner_mesh.node_sets.at("distal");
  const kernels::TubeRings inner_rings = kernels::tube_rings(robot.inner_mesh);
  const int marker = robot.inner_mesh.node_sets.at("marker")[0];
  if (!resume) result.surfaces = surface_mesh(robot);
  const double wall_before = resume ? resume->partial.wall_s : 0.0;
  o.on_step = [&](const ActuationStep& s) {
    if (result.sweeps.empty() || result.sweeps.back().direction != s.direction) {
      const SweepResult none;
      result.sweeps.push_back(
          sweep_after(result.sweeps.empty() ? none : result.sweeps.back(), s.direction));
    }
    SweepResult& sw = result.sweeps.back();
    const Eigen::Matrix3d f = section_frame(*robot.inner, distal, marker, false);
    const Eigen::Quaterniond q(f);
    const Eigen::Vector3d tip = ring_centre(*robot.inner, inner_rings, inner_rings.rings - 1);
    const std::vector<TwistStation> twist = twist_profile(robot);
    sw.alpha_m_deg.push_back(s.alpha_m_deg);
    sw.alpha_L_deg.push_back(s.alpha_L_deg);
    sw.tip_position.push_back({tip.x(), tip.y(), tip.z()});
    sw.tip_quaternion.push_back({q.w(), q.x(), q.y(), q.z()});
    // Each tube's twist at its tip from its base ring, the inner's with the motor's turn.
    sw.tube_tip_angle_deg.push_back(
        {twist.back().outer_twist / kDeg, s.alpha_m_deg + twist.back().inner_twist / kDeg});
    sw.newton_iterations += s.newton;
    sw.continuation_steps += s.step > 0 ? 1 : 0;
    series_column(result, "time", "s").values.push_back(s.time);
    series_column(result, "dt", "s").values.push_back(s.dt);
    series_column(result, "alpha_m_deg", "deg").values.push_back(s.alpha_m_deg);
    series_column(result, "alpha_L_deg", "deg").values.push_back(s.alpha_L_deg);
    series_column(result, "kinetic_energy", "mJ").values.push_back(s.kinetic_energy);
    series_column(result, "strain_energy", "mJ").values.push_back(s.strain_energy);
    series_column(result, "contact_energy", "mJ").values.push_back(s.contact_energy);
    series_column(result, "damping_work", "mJ").values.push_back(s.damping_work);
    series_column(result, "input_work", "mJ").values.push_back(s.input_work);
    series_column(result, "motor_torque", "N mm").values.push_back(s.motor_torque);
    series_column(result, "contact_points", "1").values.push_back(s.contacts);
    series_column(result, "unprojected_nodes", "1").values.push_back(s.unprojected);
    series_column(result, "max_contact_force", "N").values.push_back(s.max_lambda);
    series_column(result, "total_contact_force", "N").values.push_back(s.total_lambda);
    series_column(result, "newton_iterations", "1").values.push_back(s.newton);
    series_column(result, "cuts", "1").values.push_back(s.cuts);
    if (std::abs(s.alpha_m_deg - last_backbone) >= scene.shell.backbone_every_deg - 1e-9 ||
        s.time >= end_time - 1e-12) {
      last_backbone = s.alpha_m_deg;
      result.backbones.push_back(
          {s.alpha_m_deg, s.direction, ring_centres(*robot.inner, inner_rings)});
      SurfaceSeries::Snapshot snap{s.time, s.alpha_m_deg, s.direction, positions(robot)};
      for (std::size_t i = 0; i < snap.displacement.size(); ++i)
        for (std::size_t c = 0; c < 3; ++c) snap.displacement[i][c] -= result.surfaces.points[i][c];
      result.surfaces.snapshots.push_back(std::move(snap));
    }
    if (control.progress) {
      ShellProgress p;
      p.step = s.step;
      p.nominal_steps = nominal_steps;
      p.time = s.time;
      p.end_time = end_time;
      p.alpha_m_deg = s.alpha_m_deg;
      p.alpha_L_deg = s.alpha_L_deg;
      p.newton_iterations = s.newton;
      p.cuts = s.cuts;
      p.cut_reason = s.cut_reason;
      p.elapsed_s = elapsed();
      control.progress(p);
    }
  };
  // Stops (--stop-after, a signal) and checkpoints between accepted steps.
  bool stop = false;
  double last_checkpoint = 0.0;
  o.checkpoint_due = [&](const ActuationStep& s) {
    const bool cancel = control.cancelled && control.cancelled();
    if (cancel && !control.checkpoint) throw Cancel{};
    stop = cancel || (control.stop_after_steps >= 0 && s.step >= control.stop_after_steps);
    if (stop && !control.checkpoint) throw Stop{};
    return control.checkpoint &&
           (stop || elapsed() - last_checkpoint >= control.checkpoint_every_s);
  };
  o.checkpoint = [&](const ActuationResume& a) {
    last_checkpoint = elapsed();
    RobotCheckpoint ck{scene.resolved_text, a, last_backbone, result};
    ck.partial.wall_s = elapsed() + wall_before;
    control.checkpoint(ck);
    if (stop) throw Stop{};
  };
  if (resume) o.resume = &resume->actuation;
  say("actuate: the inner base turned " + std::to_string(o.legs.size()) + " leg(s) at " +
      std::to_string(scene.shell.rate_deg_per_s) + " deg/s, " + std::to_string(nominal_steps) +
      " nominal steps of " + std::to_string(o.dt) + " s (the Bathe method unless shell.scheme)");
  ActuationReport rep;
  try {
    rep = actuate_robot(robot, o);
  } catch (const Cancel&) {
    throw RobotRunCancelled("the robot run was stopped at t = " +
                            std::to_string(result.time_series.front().values.back()) + " s");
  } catch (const Stop&) {
    if (control.stopped) *control.stopped = true;
    result.wall_s = elapsed() + wall_before;
    return result;
  }
  if (!rep.completed) throw ShellRunError(rep.message);
  for (const TipSnap& sn : rep.snaps)
    for (SweepResult& sw : result.sweeps)
      if (sw.direction == sn.direction)
        sw.snaps.push_back({sn.alpha_m_deg, sn.alpha_L_before_deg, sn.alpha_L_after_deg});
  result.wall_s = elapsed() + wall_before;
  return result;
}

}  // namespace ctrfe::drivers
