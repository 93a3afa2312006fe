// SPDX-License-Identifier: MIT
#include "apps/drivers/robot_turn.hpp"

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "apps/drivers/section_frame.hpp"

namespace ctrfe::drivers {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Eigen::Matrix3d distal_frame(const kernels::ShellSystem& shell, const mesh::ShellMesh& mesh) {
  return section_frame(shell, mesh.node_sets.at("distal"), mesh.node_sets.at("marker")[0], false);
}

/// The signed angle about `from`'s axis from its marker direction to `to`'s, projected normal
/// to that axis.
double angle_between(const Eigen::Matrix3d& from, const Eigen::Matrix3d& to) {
  const Eigen::Vector3d t = from.col(0), m = from.col(1);
  Eigen::Vector3d n = to.col(1) - to.col(1).dot(t) * t;
  n.normalize();
  return std::atan2(t.dot(m.cross(n)), m.dot(n));
}

/// The mesh's stations (kernels::tube_rings: consecutive blocks of nodes at one arc length, the
/// first of each at angle 0, the marker's angle), as node lists.
std::vector<std::vector<int>> stations(const mesh::ShellMesh& m) {
  const kernels::TubeRings rings = kernels::tube_rings(m);
  std::vector<std::vector<int>> out(rings.rings);
  for (std::size_t k = 0; k < out.size(); ++k)
    for (std::size_t j = 0; j < rings.nodes_per_ring; ++j)
      out[k].push_back(int(k * rings.nodes_per_ring + j));
  return out;
}

}  // namespace

double distal_relative_angle(const AssembledRobot& r) {
  return angle_between(distal_frame(*r.outer, r.outer_mesh), distal_frame(*r.inner, r.inner_mesh));
}

std::vector<TwistStation> twist_profile(const AssembledRobot& r) {
  const auto inner = stations(r.inner_mesh), outer = stations(r.outer_mesh);
  const auto frame = [](const kernels::ShellSystem& sh, const std::vector<int>& ring) {
    return section_frame(sh, ring, ring[0], false);
  };
  // Arc lengths from each tube's own base; the plate is s = 0.
  const auto plate_s = [](const mesh::ShellMesh& m, const Tube& tube,
                          const std::vector<int>& ring) {
    return m.arc_length(std::size_t(ring[0])) - m.arc_length(0) + tube.base_position;
  };
  std::vector<TwistStation> out;
  Eigen::Matrix3d fi_prev = frame(*r.inner, inner[0]), fo_prev;
  double twist_i = 0.0, twist_o = 0.0;
  std::size_t ko = 0;
  for (const std::vector<int>& ring : inner) {
    const double s = plate_s(r.inner_mesh, r.inner_tube, ring);
    const Eigen::Matrix3d fi = frame(*r.inner, ring);
    twist_i += angle_between(fi_prev, fi);
    fi_prev = fi;
    if (s < -1e-9) {
      out.push_back({s, twist_i, 0.0, 0.0});
      continue;
    }
    while (ko < outer.size() && plate_s(r.outer_mesh, r.outer_tube, outer[ko]) < s - 1e-6) ++ko;
    if (ko == outer.size()) break;
    if (std::abs(plate_s(r.outer_mesh, r.outer_tube, outer[ko]) - s) > 1e-6)
      throw std::invalid_argument(
          "twist_profile: no outer station at the inner's s = " + std::to_string(s) + " mm");
    const Eigen::Matrix3d fo = frame(*r.outer, outer[ko]);
    if (ko > 0) twist_o += angle_between(fo_prev, fo);
    fo_prev = fo;
    out.push_back({s, twist_i, twist_o, angle_between(fo, fi)});
  }
  return out;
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
