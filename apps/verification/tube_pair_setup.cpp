// SPDX-License-Identifier: MIT
/// @file tube_pair_setup.cpp
/// The nested-tube verification problem of tube_pair_setup.hpp.

#include "apps/verification/tube_pair_setup.hpp"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include "apps/drivers/robot_assembly.hpp"
#include "contact/tube_pair_system.hpp"

namespace ctrfe::verification {

using namespace ctrfe::contact;  // the library these set-ups exercise

using kernels::ShellSystem;
using Vec3 = Eigen::Vector3d;

mesh::ShellMesh quad4_tube(double mid_radius, double wall, double length, double bend_radius,
                           int n_circ, int n_axial) {
  mesh::TubeMeshSpec spec;
  spec.mid_radius = mid_radius;
  spec.thickness = wall;
  spec.segments = {bend_radius > 0.0 ? Segment{SegmentKind::curved, length, bend_radius}
                                     : Segment{SegmentKind::straight, length, 0.0}};
  spec.n_axial = {n_axial};
  spec.n_circ = n_circ;
  spec.type = mesh::ElementType::quad4;
  return mesh::build_tube_mesh(spec);
}

ShellSystem make_shell(const mesh::ShellMesh& m, kernels::mitc4::Material material) {
  return ShellSystem(m.x, m.director, m.thickness, m.connectivity, material);
}

void clamp_base(ShellSystem& s, const mesh::ShellMesh& m) { drivers::clamp_base(s, m); }

void straighten(ShellSystem& s, const mesh::ShellMesh& m, const std::vector<Segment>& segments) {
  drivers::straighten(s, m, segments);
}

void turn_rings(mesh::ShellMesh& m, const std::vector<Segment>& segments, double mid_radius,
                double delta) {
  for (std::size_t n = 0; n < m.nodes(); ++n) {
    const mesh::CentrelineFrame f = mesh::centreline_frame(segments, m.arc_length(n));
    const double phi = m.angle(n) + delta;
    const Vec3 d = std::cos(phi) * f.normal + std::sin(phi) * f.binormal;
    const Vec3 x = f.point + mid_radius * d;
    for (std::size_t k = 0; k < 3; ++k) {
      m.x(n, k) = x(static_cast<long>(k));
      m.director(n, k) = d(static_cast<long>(k));
    }
    m.angle(n) = phi;
  }
}

double fitted_curvature(const std::vector<Vec3>& p) {
  Eigen::MatrixXd A(static_cast<long>(p.size()), 3);
  Eigen::VectorXd b(static_cast<long>(p.size()));
  // Centre the data (conditioning).
  Vec3 c = Vec3::Zero();
  for (const Vec3& q : p) c += q;
  c /= static_cast<double>(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) {
    const double x = p[k].x() - c.x(), z = p[k].z() - c.z();
    A(static_cast<long>(k), 0) = x;
    A(static_cast<long>(k), 1) = z;
    A(static_cast<long>(k), 2) = 1.0;
    b(static_cast<long>(k)) = -(x * x + z * z);
  }
  const Eigen::Vector3d s = A.colPivHouseholderQr().solve(b);
  const double xc = -s(0) / 2, zc = -s(1) / 2;
  return 1.0 / std::sqrt(xc * xc + zc * zc - s(2));
}

double annulus_second_moment(double r, double t) {
  return std::numbers::pi * r * t * (r * r + t * t / 4.0);
}

RobotPairMeshes robot_c_meshes(mesh::ElementType type, int n_circ, int n_arc, bool facing_flats) {
  auto tube = [&](double mid_radius, double wall, std::vector<Segment> segments,
                  std::vector<int> n_axial) {
    mesh::TubeMeshSpec spec;
    spec.mid_radius = mid_radius;
    spec.thickness = wall;
    spec.segments = std::move(segments);
    spec.n_axial = std::move(n_axial);
    spec.n_circ = n_circ;
    spec.type = type;
    return mesh::build_tube_mesh(spec);
  };
  RobotPairMeshes r;
  r.outer = tube(1.22, 0.22, {{SegmentKind::curved, 150.0, 93.0}}, {n_arc});
  const std::vector<Segment> inner_segments{{SegmentKind::straight, 18.0, 0.0},
                                            {SegmentKind::curved, 150.0, 93.0}};
  r.inner =
      tube(0.875, 0.44, inner_segments, {n_arc * 18 / 150 + 1, n_arc + (facing_flats ? 1 : 0)});
  if (facing_flats) turn_rings(r.inner, inner_segments, 0.875, std::numbers::pi / n_circ);
  for (std::size_t i = 0; i < r.inner.nodes(); ++i) r.inner.x(i, 2) -= 18.0;
  return r;
}

StraightPairMeshes straight_pair_meshes(double clearance, double shift, int n_circ) {
  constexpr double kRo = 1.22, kTo = 0.22, kTi = 0.2, kLo = 12.5, kLi = 10.0, kCell = 1.25;
  const double pi = std::numbers::pi;
  StraightPairMeshes p;
  p.outer = quad4_tube(kRo, kTo, kLo, 0.0, n_circ, static_cast<int>(std::lround(kLo / kCell)));
  turn_rings(p.outer, {Segment{SegmentKind::straight, kLo, 0.0}}, kRo, -pi / n_circ);
  p.inner_mid_radius = (kRo - kTo / 2) * std::cos(pi / n_circ) - clearance - kTi / 2;
  p.inner = quad4_tube(p.inner_mid_radius, kTi, kLi, 0.0, n_circ,
                       static_cast<int>(std::lround(kLi / kCell)));
  for (std::size_t n = 0; n < p.inner.nodes(); ++n) p.inner.x(n, 2) += shift;
  return p;
}

BentPairResult solve_bent_pair(const BentPairSpec& spec) {
  constexpr double kPi = std::numbers::pi;
  const int n_circ = spec.n_circ;
  const double length = spec.length, bend_radius = spec.bend_radius;
  const double ro = 1.22, to = 0.22, ti = 0.2;
  // The faceted bore's flats are at (ro - to / 2) cos(pi / n_circ); the inner tube's nodes face
  // them (its rings turned by half a sector), its outside radius `clearance` below them.
  const double ri = (ro - to / 2) * std::cos(kPi / n_circ) - spec.clearance - ti / 2;
  const double lo = length + 2.5;
  const auto n_in = static_cast<int>(std::lround(length / 1.25));
  // One element fewer than 1.25 mm elements would give: the rings of the two tubes do not
  // coincide (only the clamped base rings do), so no inner node sits on an edge between faces.
  const auto n_out = static_cast<int>(std::lround(lo / 1.25)) - 1;
  const bool outer_curved = spec.outer_curved;
  const double Ro = outer_curved ? bend_radius : 0.0, Ri = outer_curved ? 0.0 : bend_radius;
  const mesh::ShellMesh mo = quad4_tube(ro, to, lo, Ro, n_circ, n_out);
  mesh::ShellMesh mi = quad4_tube(ri, ti, length, Ri, n_circ, n_in);
  turn_rings(mi,
             {Ri > 0.0 ? Segment{SegmentKind::curved, length, Ri}
                       : Segment{SegmentKind::straight, length, 0.0}},
             ri, kPi / n_circ);
  ShellSystem so = make_shell(mo, spec.material), si = make_shell(mi, spec.material);
  clamp_base(so, mo);
  clamp_base(si, mi);
  if (outer_curved)
    straighten(so, mo, {Segment{SegmentKind::curved, lo, bend_radius}});
  else
    straighten(si, mi, {Segment{SegmentKind::curved, length, bend_radius}});

  TubePairOptions options;
  options.eps_N = spec.eps_N;
  options.symmetric = spec.symmetric;
  options.geometric_stiffness = spec.geometric_stiffness;
  options.broad.search_radius = 0.1;
  TubePairSystem pair(so, mo, si, mi, options);
  pair.evaluate(false);
  TubePairSystem::Vector f0("f0", pair.dofs());
  pair.internal_force(f0);
  for (std::size_t k = 0; k < pair.dofs(); ++k)
    if (pair.is_fixed(k)) f0(k) = 0.0;
  auto load = [&](double mu, const TubePairSystem::Vector& f) {
    for (std::size_t k = 0; k < f.size(); ++k) f(k) = (1.0 - mu) * f0(k);
  };
  TubePairStaticOptions so_opt;
  so_opt.load_steps = spec.load_steps;
  so_opt.max_iterations = 60;
  so_opt.grow_iterations = 60;
  so_opt.active_threshold = 0.0;
  BentPairResult out;
  out.inner_wall = ti;
  out.outer_along = n_out;
  out.inner_along = n_in;
  out.inner_nodes = static_cast<int>(mi.nodes());
  out.dofs = pair.dofs();
  out.report = solve_tube_pair_static(pair, load, {}, so_opt);

  // Ring centroids of the inner tube over the middle half.
  std::vector<Vec3> centroids;
  for (int k = n_in / 4; k <= 3 * n_in / 4; ++k) {
    Vec3 c = Vec3::Zero();
    for (int j = 0; j < n_circ; ++j) c += si.position(static_cast<std::size_t>(k * n_circ + j));
    centroids.push_back(c / n_circ);
  }
  out.kappa_measured = fitted_curvature(centroids);
  for (const ContactPoint& p : pair.contacts())
    if (p.role == 0 && p.found && p.lambda > 1e-3 * out.report.contact.max_lambda) {
      ++out.carrying;
      const double s = mi.arc_length(static_cast<std::size_t>(p.node));
      if (s >= length / 4 && s <= 3 * length / 4) ++out.carrying_middle;
    }
  out.swapped_min_gap = std::numeric_limits<double>::infinity();
  for (const ContactPoint& p : pair.contacts())
    if (p.role == 1 && p.found) {
      ++out.swapped_found;
      out.swapped_min_gap = std::min(out.swapped_min_gap, p.gap);
      out.swapped_total_lambda += p.lambda;
    }
  for (const ContactPoint& p : pair.contacts())
    if (p.role == 0 && !p.found) {
      if (mi.arc_length(static_cast<std::size_t>(p.node)) > 0.0)
        ++out.lost_off_base;
      else
        ++out.lost_on_base;
    }
  const double EIo = annulus_second_moment(ro, to), EIi = annulus_second_moment(ri, ti);
  const double ko = outer_curved ? 1.0 / bend_radius : 0.0,
               ki = outer_curved ? 0.0 : 1.0 / bend_radius;
  out.kappa_beam = (EIo * ko + EIi * ki) / (EIo + EIi);
  return out;
}

}  // namespace ctrfe::verification
