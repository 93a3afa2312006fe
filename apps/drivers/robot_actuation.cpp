// SPDX-License-Identifier: MIT
#include "apps/drivers/robot_actuation.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "apps/drivers/robot_turn.hpp"
#include "core/dynamics/schemes.hpp"
#include "core/exec/view.hpp"
#include "kernels/shell/shell_dynamics.hpp"
#include "kernels/shell/shell_mass.hpp"

namespace ctrfe::drivers {

namespace {

using std::numbers::pi;
constexpr double kDeg = pi / 180.0;

kernels::ShellMass tube_mass(const mesh::ShellMesh& m, const Tube& tube, const std::string& kind) {
  return kernels::ShellMass(
      m.x, m.director, m.thickness, m.connectivity, tube.material.density,
      kind == "consistent" ? kernels::MassKind::consistent : kernels::MassKind::lumped);
}

/// The reaction torque about the axis (+z through x = y = 0) on the inner tube's base ring: the
/// moments of the shells' internal forces at its prescribed DOFs (translations at the node's
/// position, the rotation DOFs' moments about the nodal frame's V1, V2).
double base_torque(const AssembledRobot& r, const dynamics::Vector& f) {
  r.pair->internal_force(f);
  const std::size_t off = r.pair->inner_offset();
  double torque = 0.0;
  for (int node : r.inner_mesh.node_sets.at("base")) {
    const auto n = std::size_t(node);
    const Eigen::Vector3d F(f(off + 5 * n), f(off + 5 * n + 1), f(off + 5 * n + 2));
    const Eigen::Vector3d M =
        f(off + 5 * n + 3) * r.inner->frame_v1(n) + f(off + 5 * n + 4) * r.inner->frame_v2(n);
    torque += r.inner->position(n).cross(F).z() + M.z();
  }
  return torque;
}

}  // namespace

std::vector<TipSnap> find_snaps(const std::vector<ActuationStep>& steps, double slope) {
  std::vector<TipSnap> snaps;
  TipSnap best, run;
  const auto jump = [](const TipSnap& e) {
    return std::abs(e.alpha_L_after_deg - e.alpha_L_before_deg);
  };
  bool in_run = false;
  const auto close_run = [&] {
    if (in_run && jump(run) > jump(best)) best = run;
    in_run = false;
  };
  const auto close_leg = [&] {
    close_run();
    if (jump(best) > 0.0) snaps.push_back(best);
  };
  for (std::size_t k = 1; k < steps.size(); ++k) {
    const ActuationStep &p = steps[k - 1], &s = steps[k];
    if (s.direction != best.direction) {  // a new leg (the first included)
      if (k > 1) close_leg();
      best = {s.direction, 0.0, 0.0, 0.0};
      in_run = false;
    }
    const double dm = s.alpha_m_deg - p.alpha_m_deg, dl = s.alpha_L_deg - p.alpha_L_deg;
    if (std::abs(dl) > slope * std::abs(dm)) {
      if (!in_run) run = {s.direction, s.alpha_m_deg, p.alpha_L_deg, s.alpha_L_deg};
      in_run = true;
      run.alpha_m_deg = s.alpha_m_deg;
      run.alpha_L_after_deg = s.alpha_L_deg;
    } else {
      close_run();
    }
  }
  if (steps.size() > 1) close_leg();
  return snaps;
}

ActuationReport actuate_robot(AssembledRobot& r, const RobotActuationOptions& o) {
  if (o.legs.empty()) throw std::invalid_argument("actuate_robot: legs is empty");
  if (!(o.dt > 0.0)) throw std::invalid_argument("actuate_robot: dt must be > 0");
  if (!(o.max_tip_turn_deg > 0.0))
    throw std::invalid_argument("actuate_robot: max_tip_turn_deg must be > 0");
  if (o.mass != "lumped" && o.mass != "consistent")
    throw std::invalid_argument("actuate_robot: mass must be \"lumped\" or \"consistent\"");
  const std::vector<int>& base = r.inner_mesh.node_sets.at("base");
  // The motion is placed relative to the reference: the base ring must sit there at assembly
  // (the transmission is straight and its ring is clamped where it was meshed).
  for (int n : base)
    if ((r.inner->position(std::size_t(n)) - r.inner->reference_position(std::size_t(n))).norm() >
        1e-9)
      throw std::logic_error("actuate_robot: the inner base ring is not at its reference");

  kernels::ShellDynamics dyn_o(*r.outer, tube_mass(r.outer_mesh, r.outer_tube, o.mass));
  kernels::ShellDynamics dyn_i(*r.inner, tube_mass(r.inner_mesh, r.inner_tube, o.mass));
  const std::vector<ActuationLeg>& legs = o.legs;
  // The assembled state is the schedule's first angle.
  const double a0 = legs.front().a0_deg;
  dyn_i.prescribe(base, [&legs, a0](double t) {
    kernels::RigidMotion m;
    m.rotation = Eigen::AngleAxisd((motor_angle_at(legs, t) - a0) * kDeg, Eigen::Vector3d::UnitZ())
                     .toRotationMatrix();
    return m;
  });
  contact::TubePairDynamics system(*r.pair, dyn_o, dyn_i, o.dissipation);
  dynamics::DynamicOptions opt;
  opt.dt = o.dt;
  opt.newton = o.newton;
  opt.newton.absolute_tolerance =
      std::max(opt.newton.absolute_tolerance, o.force_tolerance * r.holding_force);
  opt.stepping = o.stepping;
  opt.record_series = false;
  opt.rayleigh = o.rayleigh;
  opt.predictor = o.predictor;
  dynamics::TimeIntegrator ti(system, dynamics::make_scheme(o.scheme, o.scheme_parameters), opt);

  const auto wall_start = std::chrono::steady_clock::now();
  dynamics::Vector f("f", system.dofs());
  const ActuationResume* from = o.resume;
  ActuationReport rep;
  if (from) {
    if (from->history.empty() || from->leg >= legs.size())
      throw std::invalid_argument("actuate_robot: the resumed state has no steps, or leg " +
                                  std::to_string(from->leg) + " of " + std::to_string(legs.size()));
    if (from->velocity.size() != system.dofs() || from->acceleration.size() != system.dofs())
      throw std::invalid_argument("actuate_robot: the resumed state is of another mesh (" +
                                  std::to_string(from->velocity.size()) + " DOFs, not " +
                                  std::to_string(system.dofs()) + ")");
    r.outer->restore(from->outer);
    r.inner->restore(from->inner);
    system.set_contact_state(from->contact);
    rep.steps = from->history;
    for (ActuationStep& h : rep.steps) {
      if (h.leg >= legs.size())
        throw std::invalid_argument("actuate_robot: a resumed step names leg " +
                                    std::to_string(h.leg));
      h.direction = legs[h.leg].direction;
    }
  }
  double accepted_raw = distal_relative_angle(r), unwrapped = from ? from->unwrapped : 0.0;
  double input_work = from ? from->history.back().input_work : 0.0;
  std::size_t leg = from ? from->leg : 0;
  const long step_offset = from ? from->history.back().step : 0;
  const double end_time = legs.back().t1;

  ti.accept_step = [&](double) {
    const double turn = std::remainder(distal_relative_angle(r) - accepted_raw, 2 * pi);
    return std::abs(turn) <= o.max_tip_turn_deg * kDeg;
  };
  ti.on_step = [&](const dynamics::StepRecord& rec) {
    const double raw = distal_relative_angle(r);
    unwrapped += std::remainder(raw - accepted_raw, 2 * pi);
    accepted_raw = raw;
    ActuationStep s;
    s.step = rec.step + step_offset;
    s.time = rec.time;
    s.dt = rec.dt;
    s.leg = leg;
    s.direction = legs[leg].direction;
    s.alpha_m_deg = motor_angle_at(legs, rec.time);
    s.alpha_L_deg = a0 + unwrapped / kDeg;
    s.newton = rec.newton_iterations;
    s.cuts = rec.cuts;
    if (rec.cuts > 0) s.cut_reason = ti.totals().last_failure;
    const contact::ContactSummary c = r.pair->summary(0.0);
    s.contacts = c.found;
    s.unprojected = c.unprojected;
    s.max_lambda = c.max_lambda;
    s.total_lambda = c.total_lambda;
    s.strain_energy = rec.strain_energy;
    s.contact_energy = system.contact_energy();
    s.kinetic_energy = rec.kinetic_energy;
    s.damping_work = rec.damping_work;
    s.motor_torque = base_torque(r, f);
    if (!rep.steps.empty()) {
      const ActuationStep& p = rep.steps.back();
      input_work +=
          0.5 * (p.motor_torque + s.motor_torque) * (s.alpha_m_deg - p.alpha_m_deg) * kDeg;
    }
    s.input_work = input_work;
    s.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    rep.steps.push_back(s);
    if (o.on_step) o.on_step(s);
    if (o.checkpoint && o.checkpoint_due && rec.time < end_time - 1e-12 && o.checkpoint_due(s)) {
      ActuationResume here;
      here.time = rec.time;
      here.leg = leg;
      here.unwrapped = unwrapped;
      here.history = rep.steps;
      here.outer = r.outer->save();
      here.inner = r.inner->save();
      here.velocity = exec::host_copy(ti.velocity());
      here.acceleration = exec::host_copy(ti.acceleration());
      here.contact = system.contact_state();
      o.checkpoint(here);
    }
  };
  if (from) {
    // Initialize records the resumed state again, history's last step: not into the steps.
    const auto on_step = std::move(ti.on_step);
    ti.initialize(from->time, exec::device_copy("v", from->velocity),
                  exec::device_copy("a", from->acceleration));
    ti.on_step = on_step;
  } else {
    ti.initialize(legs.front().t0);
  }
  for (; leg < legs.size(); ++leg) {
    const dynamics::DynamicReport d = ti.advance_to(legs[leg].t1);
    if (!d.completed) {
      rep.message = "the " + legs[leg].direction + " leg stopped at t = " + std::to_string(d.time) +
                    " s: " + d.message;
      break;
    }
  }
  rep.totals = ti.totals();
  rep.completed = rep.message.empty();
  rep.snaps = find_snaps(rep.steps, o.snap_slope);
  return rep;
}

}  // namespace ctrfe::drivers
