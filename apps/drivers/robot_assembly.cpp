// SPDX-License-Identifier: MIT
#include "apps/drivers/robot_assembly.hpp"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <utility>

#include "core/model/shell_mesh_plan.hpp"

namespace ctrfe::drivers {

namespace {

using Vec3 = Eigen::Vector3d;

std::unique_ptr<kernels::ShellSystem> clamped_shell(const mesh::ShellMesh& m, const Tube& tube) {
  auto s = std::make_unique<kernels::ShellSystem>(
      m.x, m.director, m.thickness, m.connectivity,
      kernels::mitc4::Material{tube.material.youngs_modulus, tube.material.poisson_ratio});
  clamp_base(*s, m);
  return s;
}

}  // namespace

mesh::ShellMesh robot_tube_mesh(const Tube& tube, const ShellOptions& o, double mu) {
  mesh::TubeMeshSpec spec = tube_mesh_spec(tube, o);
  for (Segment& seg : spec.segments)
    if (seg.kind == SegmentKind::curved) {
      if (mu > 0.0) {
        seg.radius /= mu;
      } else {
        seg.kind = SegmentKind::straight;
        seg.radius = 0.0;
      }
    }
  mesh::ShellMesh m = mesh::build_tube_mesh(spec);
  mesh::move_rigidly(m, Eigen::AngleAxisd(tube.base_rotation, Vec3::UnitZ()).matrix(),
                     Vec3(0, 0, tube.base_position));
  return m;
}

contact::TubePairOptions robot_contact_options() {
  contact::TubePairOptions o;
  o.projection.free_edge_band = 0.05;
  o.eps_N = 1e-4;
  return o;
}

double fitted_arc_radius(const kernels::ShellSystem& shell, const mesh::ShellMesh& mesh,
                         double s_from, double s_to) {
  std::map<long, std::pair<Vec3, int>> rings;  // arc length in nm -> (sum of positions, count)
  for (std::size_t n = 0; n < mesh.nodes(); ++n) {
    const double s = mesh.arc_length(n);
    if (s < s_from || s > s_to) continue;
    auto& [sum, count] = rings[std::lround(s * 1e6)];
    if (count == 0) sum = Vec3::Zero();
    sum += shell.position(n);
    ++count;
  }
  if (rings.size() < 3)
    throw std::invalid_argument("fitted_arc_radius: fewer than 3 rings in the arc length range");
  // x^2 + z^2 + D x + E z + F = 0 in the least-squares sense; R^2 = (D^2 + E^2) / 4 - F.
  Eigen::MatrixXd A(static_cast<Eigen::Index>(rings.size()), 3);
  Eigen::VectorXd b(A.rows());
  Eigen::Index k = 0;
  for (const auto& [key, ring] : rings) {
    const Vec3 c = ring.first / ring.second;
    A.row(k) << c.x(), c.z(), 1.0;
    b(k++) = -(c.x() * c.x() + c.z() * c.z());
  }
  const Eigen::Vector3d def = A.colPivHouseholderQr().solve(b);
  return std::sqrt(0.25 * (def(0) * def(0) + def(1) * def(1)) - def(2));
}

void clamp_base(kernels::ShellSystem& shell, const mesh::ShellMesh& mesh) {
  for (const int n : mesh.node_sets.at("base"))
    for (std::size_t d = 0; d < 5; ++d) shell.fix(5 * std::size_t(n) + d);
}

void straighten(kernels::ShellSystem& shell, const mesh::ShellMesh& mesh,
                const std::vector<Segment>& segments, double base_z, double base_rotation) {
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(base_rotation, Vec3::UnitZ()).matrix();
  for (std::size_t n = 0; n < mesh.nodes(); ++n) {
    const double s = mesh.arc_length(n);
    const mesh::CentrelineFrame f = mesh::centreline_frame(segments, s);
    // M takes the unturned frame (normal, binormal, tangent) at s to (x, y, z); conjugated by
    // the base rotation it takes the turned tube's frame to the turned straight tube's.
    Eigen::Matrix3d M;
    M.row(0) = f.normal.transpose();
    M.row(1) = f.binormal.transpose();
    M.row(2) = f.tangent.transpose();
    const Vec3 centre = Rz * f.point + Vec3(0, 0, base_z);
    shell.move_node(n, Rz * M * Rz.transpose(), centre, Vec3(0.0, 0.0, base_z + s) - centre);
  }
}

AssembledRobot straighten_robot(const Scene& scene, const RobotAssemblyOptions& options) {
  if (scene.tubes.size() != 2)
    throw std::invalid_argument("assemble_robot: a scene of two tubes, not " +
                                std::to_string(scene.tubes.size()));
  const Tube &to = scene.tubes[0], &ti = scene.tubes[1];
  AssembledRobot r;
  r.outer_tube = to;
  r.inner_tube = ti;
  r.shell_options = scene.shell;
  r.outer_mesh = robot_tube_mesh(to, scene.shell);
  r.inner_mesh = robot_tube_mesh(ti, scene.shell);
  r.outer = clamped_shell(r.outer_mesh, to);
  r.inner = clamped_shell(r.inner_mesh, ti);
  for (const Tube* t : {&to, &ti})
    for (const Segment& seg : t->segments)
      if (seg.kind == SegmentKind::curved)
        r.straightening_strain =
            std::max(r.straightening_strain, 0.5 * t->outer_diameter / seg.radius);
  straighten(*r.outer, r.outer_mesh, to.segments, to.base_position, to.base_rotation);
  straighten(*r.inner, r.inner_mesh, ti.segments, ti.base_position, ti.base_rotation);
  r.pair = std::make_unique<contact::TubePairSystem>(*r.outer, r.outer_mesh, *r.inner, r.inner_mesh,
                                                     options.contact);
  contact::TubePairSystem& pair = *r.pair;
  r.straight_energy = pair.evaluate(false);
  const std::size_t n = pair.dofs();
  const contact::TubePairSystem::Vector zero("assembly::zero", n), hold("assembly::hold", n);
  pair.residual(zero, hold);
  double sum = 0.0;
  for (std::size_t k = 0; k < n; ++k) sum += hold(k) * hold(k);
  r.holding_force = std::sqrt(sum);
  return r;
}

void release_robot(AssembledRobot& r, const RobotAssemblyOptions& options) {
  const auto no_load = [](double, const contact::TubePairSystem::Vector& f) {
    for (std::size_t k = 0; k < f.size(); ++k) f(k) = 0.0;
  };
  const auto grow = [&r](double mu) {
    const mesh::ShellMesh mo = robot_tube_mesh(r.outer_tube, r.shell_options, mu);
    const mesh::ShellMesh mi = robot_tube_mesh(r.inner_tube, r.shell_options, mu);
    r.outer->set_reference(mo.x, mo.director);
    r.inner->set_reference(mi.x, mi.director);
  };
  contact::TubePairStaticOptions o = options.release;
  if (!(o.force_scale > 0.0)) o.force_scale = r.holding_force;
  r.release = contact::solve_tube_pair_static(*r.pair, no_load, grow, o);
  if (!r.release.converged)
    throw std::runtime_error("the assembly's release did not converge: " + r.release.message);
  r.assembled_energy = r.pair->evaluate(false);
}

AssembledRobot assemble_robot(const Scene& scene, const RobotAssemblyOptions& options) {
  AssembledRobot r = straighten_robot(scene, options);
  release_robot(r, options);
  return r;
}

}  // namespace ctrfe::drivers
