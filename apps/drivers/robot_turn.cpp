// SPDX-License-Identifier: MIT
#include "apps/drivers/robot_turn.hpp"

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "apps/drivers/section_frame.hpp"

namespace ctrfe::drivers {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Eigen::Matrix3d distal_frame(const kernels::ShellSystem& shell, const mesh::ShellMesh& mesh) {
  return section_frame(shell, mesh.node_sets.at("distal"), mesh.node_sets.at("marker")[0], false);
}

}  // namespace

double distal_relative_angle(const AssembledRobot& r) {
  const Eigen::Matrix3d fo = distal_frame(*r.outer, r.outer_mesh);
  const Eigen::Matrix3d fi = distal_frame(*r.inner, r.inner_mesh);
  const Eigen::Vector3d t = fo.col(0), mo = fo.col(1);
  Eigen::Vector3d mi = fi.col(1) - fi.col(1).dot(t) * t;
  mi.normalize();
  return std::atan2(t.dot(mo.cross(mi)), mo.dot(mi));
}

std::vector<StaticTurnStep> turn_statically(AssembledRobot& r, const StaticTurnOptions& o) {
  if (!(o.step_deg > 0.0)) throw std::invalid_argument("turn_statically: step_deg must be > 0");
  const std::vector<int>& base = r.inner_mesh.node_sets.at("base");
  const auto turn_to = [&](double deg) {
    const Eigen::Matrix3d Rz = Eigen::AngleAxisd(deg * kDeg, Eigen::Vector3d::UnitZ()).matrix();
    for (int n : base)
      r.inner->move_node(std::size_t(n), Rz, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  };
  const auto no_load = [](double, const contact::TubePairSystem::Vector& f) {
    for (std::size_t k = 0; k < f.size(); ++k) f(k) = 0.0;
  };
  contact::TubePairStaticOptions statics = o.statics;
  if (!(statics.force_scale > 0.0)) statics.force_scale = r.holding_force;
  const double start = distal_relative_angle(r);
  double unwrapped = 0.0, previous = 0.0;
  std::vector<StaticTurnStep> steps;
  const int count = int(std::ceil(o.to_deg / o.step_deg - 1e-9));
  for (int k = 1; k <= count; ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    const double a0 = previous, a1 = std::min(o.to_deg, k * o.step_deg);
    const contact::TubePairStaticReport rep = contact::solve_tube_pair_static(
        *r.pair, no_load, [&](double mu) { turn_to(a0 + mu * (a1 - a0)); }, statics);
    StaticTurnStep s;
    s.alpha_m_deg = rep.converged ? a1 : a0 + rep.load_factor * (a1 - a0);
    s.converged = rep.converged;
    s.newton = rep.iterations;
    s.cuts = rep.cuts;
    const double angle = distal_relative_angle(r) - start;
    unwrapped += std::remainder(angle - std::remainder(unwrapped, 2 * std::numbers::pi),
                                2 * std::numbers::pi);
    s.alpha_L_deg = unwrapped / kDeg;
    s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    steps.push_back(s);
    if (o.on_step) o.on_step(s);
    if (!rep.converged) break;
    previous = a1;
  }
  return steps;
}

}  // namespace ctrfe::drivers
