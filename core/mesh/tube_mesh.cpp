// SPDX-License-Identifier: MIT
#include "core/mesh/tube_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace ctrfe::mesh {

namespace {

/// Where a segment starts: arc length, point and turning angle theta (T = (sin, 0, cos)).
struct SegmentStart {
  double s = 0.0;
  double theta = 0.0;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
};

/// A station along the centreline: its segment, the arc length inside it and the global s.
struct Station {
  std::size_t segment = 0;
  double t = 0.0;
  double s = 0.0;
};

std::string str(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

[[noreturn]] void bad(const std::string& where, const std::string& what) {
  throw std::invalid_argument(where + ": " + what);
}

/// The frame at local arc length t of a segment that starts at `start`. Formulation: with
/// theta = theta_0 + kappa t, an arc moves by R ((1 - cos(t/R)) N_0 + sin(t/R) T_0); 1 - cos is
/// written as 2 sin^2(t/2R), which keeps its relative accuracy for short elements.
CentrelineFrame frame_at(const Segment& seg, const SegmentStart& start, double t) {
  const Eigen::Vector3d t0(std::sin(start.theta), 0.0, std::cos(start.theta));
  const Eigen::Vector3d n0(std::cos(start.theta), 0.0, -std::sin(start.theta));
  CentrelineFrame f;
  double theta = start.theta;
  if (seg.kind == SegmentKind::curved) {
    const double a = t / seg.radius, h = std::sin(0.5 * a);
    f.point = start.point + seg.radius * (2.0 * h * h * n0 + std::sin(a) * t0);
    theta += a;
  } else {
    f.point = start.point + t * t0;
  }
  f.tangent = {std::sin(theta), 0.0, std::cos(theta)};
  f.normal = {std::cos(theta), 0.0, -std::sin(theta)};
  f.binormal = Eigen::Vector3d::UnitY();
  return f;
}

/// Start of every segment and, as the last entry, the distal end. Validates the chain.
std::vector<SegmentStart> segment_starts(const std::vector<Segment>& segments,
                                         const std::string& where) {
  if (segments.empty()) bad(where, "segments must hold at least one segment (got none)");
  std::vector<SegmentStart> starts{SegmentStart{}};
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const Segment& seg = segments[i];
    const std::string name = "segments[" + std::to_string(i) + "]";
    if (!(seg.length > 0.0) || !std::isfinite(seg.length))
      bad(where, name + ".length must be finite and > 0 [mm] (got " + str(seg.length) + ")");
    if (seg.kind == SegmentKind::curved && (!(seg.radius > 0.0) || !std::isfinite(seg.radius)))
      bad(where, name + ".radius must be finite and > 0 [mm] (got " + str(seg.radius) + ")");
    const CentrelineFrame end = frame_at(seg, starts.back(), seg.length);
    SegmentStart next;
    next.s = starts.back().s + seg.length;
    next.theta = starts.back().theta + seg.curvature() * seg.length;
    next.point = end.point;
    starts.push_back(next);
  }
  return starts;
}

void validate(const TubeMeshSpec& spec) {
  const std::string where = "build_tube_mesh";
  if (!(spec.mid_radius > 0.0) || !std::isfinite(spec.mid_radius))
    bad(where, "mid_radius must be finite and > 0 [mm] (got " + str(spec.mid_radius) + ")");
  if (!(spec.thickness > 0.0) || !(spec.thickness < 2.0 * spec.mid_radius))
    bad(where, "thickness must be in (0, 2 mid_radius) = (0, " + str(2.0 * spec.mid_radius) +
                   ") [mm] (got " + str(spec.thickness) + ")");
  segment_starts(spec.segments, where);  // lengths and radii
  for (std::size_t i = 0; i < spec.segments.size(); ++i) {
    const Segment& seg = spec.segments[i];
    // The parametrisation folds over itself where r kappa >= 1 (dX/ds = (1 - r kappa cos phi) T).
    if (seg.kind == SegmentKind::curved && !(seg.radius > spec.mid_radius))
      bad(where, "segments[" + std::to_string(i) + "].radius must be > mid_radius = " +
                     str(spec.mid_radius) + " [mm] (got " + str(seg.radius) + ")");
  }
  if (spec.n_circ < 3) bad(where, "n_circ must be >= 3 (got " + std::to_string(spec.n_circ) + ")");
  if (spec.n_axial.size() != spec.segments.size())
    bad(where, "n_axial must have one entry per segment (" + std::to_string(spec.segments.size()) +
                   "), got " + std::to_string(spec.n_axial.size()));
  for (std::size_t i = 0; i < spec.n_axial.size(); ++i)
    if (spec.n_axial[i] < 1)
      bad(where, "n_axial[" + std::to_string(i) + "] must be >= 1 (got " +
                     std::to_string(spec.n_axial[i]) + ")");
  if (!(spec.grading > 0.0) || !std::isfinite(spec.grading))
    bad(where, "grading must be finite and > 0 (got " + str(spec.grading) + ")");
  if (spec.type != ElementType::quad4 && spec.type != ElementType::tri6)
    bad(where, "type must be quad4 or tri6");
}

/// Ring positions inside a segment of length L cut into n elements with last / first = grading:
/// h_m = h_0 q^m, q = grading^(1 / (n - 1)), so t_m = L (sum_{l<m} q^l) / (sum_{l<n} q^l).
/// t_0 = 0 and t_n = L exactly, so rings at segment boundaries coincide.
std::vector<double> ring_positions(double length, int n, double grading) {
  std::vector<double> t(static_cast<std::size_t>(n) + 1, 0.0);
  const double q = n > 1 ? std::pow(grading, 1.0 / (n - 1)) : 1.0;
  double h = 1.0;
  for (std::size_t m = 1; m < t.size(); ++m) {
    t[m] = t[m - 1] + h;
    h *= q;
  }
  const double total = t.back();
  for (double& v : t) v *= length / total;
  t.back() = length;
  return t;
}

}  // namespace

void move_rigidly(ShellMesh& m, const Eigen::Matrix3d& R, const Eigen::Vector3d& shift) {
  for (std::size_t n = 0; n < m.nodes(); ++n) {
    const Eigen::Vector3d x = R * Eigen::Vector3d(m.x(n, 0), m.x(n, 1), m.x(n, 2)) + shift;
    const Eigen::Vector3d d =
        R * Eigen::Vector3d(m.director(n, 0), m.director(n, 1), m.director(n, 2));
    for (std::size_t k = 0; k < 3; ++k) {
      m.x(n, k) = x(Eigen::Index(k));
      m.director(n, k) = d(Eigen::Index(k));
    }
  }
}

CentrelineFrame centreline_frame(const std::vector<Segment>& segments, double s) {
  const auto starts = segment_starts(segments, "centreline_frame");
  const double length = starts.back().s;
  const double slack = 1e-12 * length;
  if (!(s >= -slack && s <= length + slack))
    throw std::invalid_argument("centreline_frame: s must be in [0, " + str(length) +
                                "] [mm] (got " + str(s) + ")");
  std::size_t i = 0;
  while (i + 1 < segments.size() && s > starts[i + 1].s) ++i;
  return frame_at(segments[i], starts[i], s - starts[i].s);
}

void StructuredGrid::fill_connectivity(const exec::View<int**>& connectivity) const {
  const std::string where = "StructuredGrid::fill_connectivity";
  if (type != ElementType::quad4 && type != ElementType::tri6)
    bad(where, "type must be quad4 or tri6");
  const bool quad = type == ElementType::quad4;
  const std::size_t cells = n_along * n_around;
  const std::size_t n_elements = quad ? cells : 2 * cells, npe = quad ? 4 : 6;
  if (connectivity.extent(0) != n_elements || connectivity.extent(1) != npe)
    bad(where, "connectivity must be " + std::to_string(n_elements) + " x " + std::to_string(npe) +
                   " (got " + std::to_string(connectivity.extent(0)) + " x " +
                   std::to_string(connectivity.extent(1)) + ")");
  const auto id = [this](std::size_t kk, std::size_t jj) { return node(kk, jj); };
  for (std::size_t k = 0; k < n_along; ++k) {
    for (std::size_t j = 0; j < n_around; ++j) {
      const std::size_t cell = k * n_around + j;
      if (quad) {
        // Counter-clockwise about the director: +angle first, then +s (e_phi x T = +d).
        const int conn[4] = {id(k, j), id(k, j + 1), id(k + 1, j + 1), id(k + 1, j)};
        for (std::size_t a = 0; a < 4; ++a) connectivity(cell, a) = conn[a];
        continue;
      }
      // Halved grid: corners at even (kk, jj), the midpoint of grid points p, q at (p + q) / 2.
      const std::size_t k2 = 2 * k, j2 = 2 * j;
      const int a = id(k2, j2), b = id(k2, j2 + 2), c = id(k2 + 2, j2 + 2), d = id(k2 + 2, j2);
      const int ab = id(k2, j2 + 1), bc = id(k2 + 1, j2 + 2), cd = id(k2 + 2, j2 + 1);
      const int da = id(k2 + 1, j2), centre = id(k2 + 1, j2 + 1);
      int tri[2][6];
      if ((k + j) % 2 == 0) {  // diagonal a-c
        const int t0[6] = {a, b, c, ab, bc, centre}, t1[6] = {a, c, d, centre, cd, da};
        std::copy(t0, t0 + 6, tri[0]);
        std::copy(t1, t1 + 6, tri[1]);
      } else {  // diagonal b-d
        const int t0[6] = {a, b, d, ab, centre, da}, t1[6] = {b, c, d, bc, cd, centre};
        std::copy(t0, t0 + 6, tri[0]);
        std::copy(t1, t1 + 6, tri[1]);
      }
      for (std::size_t e = 0; e < 2; ++e)
        for (std::size_t n = 0; n < 6; ++n) connectivity(2 * cell + e, n) = tri[e][n];
    }
  }
}

ShellMesh build_tube_mesh(const TubeMeshSpec& spec) {
  validate(spec);
  const auto starts = segment_starts(spec.segments, "build_tube_mesh");
  const bool quad = spec.type == ElementType::quad4;

  // Stations along s: the rings, and for tri6 also the parametric midpoints between them.
  std::vector<Station> stations;
  for (std::size_t i = 0; i < spec.segments.size(); ++i) {
    const auto t = ring_positions(spec.segments[i].length, spec.n_axial[i], spec.grading);
    for (std::size_t m = i == 0 ? 0 : 1; m < t.size(); ++m) {
      if (!quad && m > 0) {
        const double mid = 0.5 * (t[m - 1] + t[m]);
        stations.push_back({i, mid, starts[i].s + mid});
      }
      // The last ring of a segment is its end: s is the next segment's start exactly.
      stations.push_back({i, t[m], m + 1 == t.size() ? starts[i + 1].s : starts[i].s + t[m]});
    }
  }
  const auto n_circ = static_cast<std::size_t>(spec.n_circ);
  const std::size_t per_ring = quad ? n_circ : 2 * n_circ;  // nodes per station
  const std::size_t rings = quad ? stations.size() : (stations.size() + 1) / 2;
  const std::size_t cells = (rings - 1) * n_circ;
  const std::size_t n_nodes = stations.size() * per_ring;
  const std::size_t n_elements = quad ? cells : 2 * cells;
  const std::size_t npe = quad ? 4 : 6;
  constexpr auto int_max = static_cast<std::size_t>(std::numeric_limits<int>::max());
  if (n_nodes > int_max || n_elements > int_max / npe)
    bad("build_tube_mesh", "n_circ x n_axial too large: " + std::to_string(n_nodes) +
                               " nodes, more than int node indices can number");

  ShellMesh mesh;
  mesh.type = spec.type;
  mesh.x = exec::View<double**>("mesh.x", n_nodes, 3);
  mesh.director = exec::View<double**>("mesh.director", n_nodes, 3);
  mesh.thickness = exec::View<double*>("mesh.thickness", n_nodes);
  mesh.arc_length = exec::View<double*>("mesh.arc_length", n_nodes);
  mesh.angle = exec::View<double*>("mesh.angle", n_nodes);
  mesh.connectivity = exec::View<int**>("mesh.connectivity", n_elements, npe);

  // Nodes: X = c(s) + r d, d = cos phi N + sin phi B, station by station.
  const double r = spec.mid_radius;
  const double dphi = 2.0 * std::numbers::pi / static_cast<double>(per_ring);
  for (std::size_t k = 0; k < stations.size(); ++k) {
    const Station& st = stations[k];
    const CentrelineFrame f = frame_at(spec.segments[st.segment], starts[st.segment], st.t);
    for (std::size_t j = 0; j < per_ring; ++j) {
      const std::size_t node = k * per_ring + j;
      const double phi = dphi * static_cast<double>(j);
      const Eigen::Vector3d d = std::cos(phi) * f.normal + std::sin(phi) * f.binormal;
      const Eigen::Vector3d p = f.point + r * d;
      for (std::size_t c = 0; c < 3; ++c) {
        mesh.x(node, c) = p(static_cast<Eigen::Index>(c));
        mesh.director(node, c) = d(static_cast<Eigen::Index>(c));
      }
      mesh.thickness(node) = spec.thickness;
      mesh.arc_length(node) = st.s;
      mesh.angle(node) = phi;
    }
  }

  // The ring grid: per_ring nodes per station, the angle index wrapping around the closed ring.
  const StructuredGrid grid{spec.type, rings - 1, n_circ, per_ring};
  grid.fill_connectivity(mesh.connectivity);
  const auto id = [&grid](std::size_t kk, std::size_t jj) { return grid.node(kk, jj); };

  const std::size_t last = stations.size() - 1;
  std::vector<int> base, distal;
  for (std::size_t j = 0; j < per_ring; ++j) {
    base.push_back(id(0, j));
    distal.push_back(id(last, j));
  }
  mesh.node_sets["base"] = base;
  mesh.node_sets["distal"] = distal;
  mesh.node_sets["marker"] = {id(last, 0)};
  mesh.node_sets["base_marker"] = {id(0, 0)};
  return mesh;
}

}  // namespace ctrfe::mesh
