// SPDX-License-Identifier: MIT
#pragma once
/// @file tube_mesh.hpp
/// Structured shell meshes of one tube's mid-surface, in the tube's stress-free (pre-curved)
/// reference shape, for the MITC4 (quad4) and MITC6 (tri6) shell elements.
///
/// Geometry. The centreline c(s), s in [0, L], is the chain of the tube's segments in order
/// (straight, circular arc), starting at the origin along +z. Every segment lies in the x-z plane
/// and an arc bends toward +x: the convention of tube.hpp (a curved segment bends toward the x
/// axis of the material frame) and of backbone.hpp (world frame at the tube's base, z along the
/// base tangent, bending toward +x at zero twist). The centreline frame (T, N, B) is right-handed:
/// - T(s) tangent, T(0) = +z;
/// - N(s) in-plane normal, on the centre-of-curvature side of an arc, N(0) = +x; on a straight
///   segment it is carried unchanged (parallel transport), so N is continuous along the chain;
/// - B = T x N = +y for every s (planar centreline: B never turns).
/// With theta(s) the turning angle (the integral of the curvature from 0 to s):
///   T = (sin theta, 0, cos theta),  N = (cos theta, 0, -sin theta),  B = (0, 1, 0),
/// and N' = -kappa T, so the formulas below give the exact normal of the tube surface.
///
/// Mid-surface parametrisation, mid-surface radius r, circumferential angle phi:
///   X(s, phi) = c(s) + r (cos phi N(s) + sin phi B(s)),
///   director(s, phi) = cos phi N(s) + sin phi B(s)   (unit, outward, exact surface normal:
///   dX/ds = (1 - r kappa cos phi) T, dX/dphi = r (-sin phi N + cos phi B)).
/// phi = 0 is the curvature plane on the +N side (the concave, inner side of an arc). The surface
/// is regular only for r kappa < 1, so every arc's radius must exceed r.
///
/// Rings. Along each segment the element lengths form a geometric progression with
/// last / first = grading; rings at segment boundaries are shared. phi_j = 2 pi j / n_circ,
/// j = 0 .. n_circ - 1; the rings are closed (the connectivity wraps around, no seam nodes).

#include <Eigen/Core>
#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include "core/exec/view.hpp"
#include "core/model/tube.hpp"

namespace ctrfe::mesh {

enum class ElementType {
  quad4,  ///< 4-node bilinear quadrilateral (MITC4)
  tri6    ///< 6-node quadratic triangle (MITC6)
};

/// What to mesh and how finely.
struct TubeMeshSpec {
  double mid_radius = 0.0;        ///< r [mm], > 0 (mean of the inner and outer radii)
  double thickness = 0.0;         ///< wall [mm], in (0, 2 r)
  std::vector<Segment> segments;  ///< centreline, at least one; arc radii > r
  int n_circ = 0;                 ///< elements (cells) around, >= 3 (>= 4 recommended)
  std::vector<int> n_axial;       ///< elements along each segment (size of segments), each >= 1
  double grading = 1.0;  ///< last / first element length along each segment (1 = uniform), > 0
  ElementType type = ElementType::quad4;
};

/// A shell mesh: nodal mid-surface geometry, connectivity and named node sets.
///
/// Node numbering, with K the total number of elements along s and rings k = 0 .. K at s_k:
/// - quad4: node k n_circ + j is at (s_k, phi_j); the base ring is 0 .. n_circ - 1.
///   Element e = k n_circ + j (cell between rings k, k+1 and angles phi_j, phi_j+1) has nodes
///   (k, j), (k, j+1), (k+1, j+1), (k+1, j): counter-clockwise seen from outside, so that
///   (x_2 - x_1) x (x_4 - x_1) (1-based local nodes) points outward, along the director.
/// - tri6: the nodes are the (s, phi) grid with both spacings halved, corners and mid-side nodes
///   alike: 2K + 1 stations kk (even kk: the ring s_{kk/2}; odd kk: the parametric midpoint
///   (s_k + s_{k+1}) / 2 of the cell row between), each with m = 2 n_circ nodes at
///   phi = pi jj / n_circ, jj = 0 .. m - 1; node kk m + jj. The base ring is 0 .. m - 1.
///   Corners are (even kk, even jj), mid-side nodes the rest; (odd, odd) are the cell centres,
///   the midpoints of the diagonals. This closed-form numbering is the edge -> node map: the
///   edge between grid points p and q has its mid-side node at (p + q) / 2 (jj modulo m), so
///   neighbouring triangles share it. Each cell (k, j)
///   (corners a = (k, j), b = (k, j+1), c = (k+1, j+1), d = (k+1, j) of the ring grid) is split
///   along a-c when k + j is even, into (a, b, c) and (a, c, d), and along b-d when it is odd,
///   into (a, b, d) and (b, c, d): alternating diagonals, so the mesh has no preferred
///   direction. Elements 2 (k n_circ + j) and 2 (k n_circ + j) + 1 come from cell (k, j).
///   Local nodes: corners 0, 1, 2 counter-clockwise seen from outside, then the mid-side nodes
///   3 (0-1), 4 (1-2), 5 (2-0), on the exact surface at the parametric midpoints.
struct ShellMesh {
  ElementType type = ElementType::quad4;
  exec::View<double**> x;          ///< (node, xyz) mid-surface coordinates [mm]
  exec::View<double**> director;   ///< (node, xyz) unit outward normal of the exact mid-surface
  exec::View<double*> thickness;   ///< (node) shell thickness [mm]
  exec::View<double*> arc_length;  ///< (node) centreline coordinate s of the node [mm]
  exec::View<double*> angle;       ///< (node) circumferential angle phi in [0, 2 pi) [rad]
  exec::View<int**> connectivity;  ///< (element, local node) -> node
  /// "base" (every node at s = 0), "distal" (every node at s = L), "marker" (the distal node at
  /// phi = 0: in the curvature plane on the +N side, its director is N(L)), "base_marker" (the
  /// same at s = 0, director +x). Each set is in ascending node order.
  std::map<std::string, std::vector<int>> node_sets;

  std::size_t nodes() const { return x.extent(0); }
  std::size_t elements() const { return connectivity.extent(0); }
  int nodes_per_element() const { return type == ElementType::quad4 ? 4 : 6; }
};

/// The node grid of a structured shell mesh and its elements: the numbering ShellMesh documents for
/// the tube, which the open benchmark patches (apps/verification/benchmark_meshes.hpp) share.
///
/// Numbering. The grid has stations kk along s, each with per_station nodes jj along the angle;
/// grid point (kk, jj) is node kk per_station + jj, jj taken modulo per_station. A closed ring
/// (the tube) has per_station = n_around (quad4) or 2 n_around (tri6) and wraps around through the
/// modulo; an open patch has one more node per station (n_around + 1 or 2 n_around + 1), so jj
/// never reaches per_station and the modulo does nothing.
/// - quad4: the grid points are the cell vertices. Cell (k, j), k < n_along, j < n_around, is
///   element k n_around + j with nodes (k, j), (k, j+1), (k+1, j+1), (k+1, j): +angle first, then
///   +s, counter-clockwise about dX/d(angle) x dX/ds (the outward director).
/// - tri6: the grid has both spacings halved, corners at even (kk, jj), and the mid-side node of
///   the edge between grid points p and q at (p + q) / 2; (odd, odd) are the cell centres, the
///   midpoints of the diagonals. Cell (k, j), with corners a = (k, j), b = (k, j+1),
///   c = (k+1, j+1), d = (k+1, j), is split along a-c when k + j is even, into (a, b, c) and
///   (a, c, d), and along b-d when it is odd, into (a, b, d) and (b, c, d): elements
///   2 (k n_around + j) and 2 (k n_around + j) + 1. Local nodes: corners 0, 1, 2 counter-clockwise
///   as for quad4, then the mid-side nodes 3 (0-1), 4 (1-2), 5 (2-0).
struct StructuredGrid {
  ElementType type = ElementType::quad4;
  std::size_t n_along = 0;      ///< cells along s
  std::size_t n_around = 0;     ///< cells along the angle
  std::size_t per_station = 0;  ///< nodes per station (see the numbering above), > 0

  /// The node at grid point (kk, jj), jj modulo per_station.
  int node(std::size_t kk, std::size_t jj) const {
    return static_cast<int>(kk * per_station + jj % per_station);
  }
  /// Writes every element's nodes into connectivity, (element, local node), sized
  /// (n_along n_around, 4) for quad4 and (2 n_along n_around, 6) for tri6.
  /// @throws std::invalid_argument for another type or another size of connectivity.
  void fill_connectivity(const exec::View<int**>& connectivity) const;
};

/// Builds the structured mesh of a tube's mid-surface (see the file comment for the geometry and
/// ShellMesh for the numbering).
/// @param[in] spec  geometry and resolution
/// @return quad4: n_circ (K + 1) nodes and n_circ K elements; tri6: 2 n_circ (2K + 1) nodes and
///         2 n_circ K elements, K = sum of n_axial.
/// @throws std::invalid_argument naming the bad field and its allowed range (mid_radius,
///         thickness, segments, segments[i].length, segments[i].radius, n_circ, n_axial,
///         n_axial[i], grading, or a mesh too large for int node indices).
ShellMesh build_tube_mesh(const TubeMeshSpec& spec);

/// Moves the mesh rigidly: x <- R x + shift, director <- R director (R a rotation). Where a run
/// places a tube meshed from its base at the origin (its base rotation, its base position).
void move_rigidly(ShellMesh& m, const Eigen::Matrix3d& R, const Eigen::Vector3d& shift);

/// Centreline point [mm] and unit frame (tangent T, normal N, binormal B = T x N) at arc length s.
struct CentrelineFrame {
  Eigen::Vector3d point, tangent, normal, binormal;
};

/// The centreline frame at s in [0, L] (L = total length of the segments); exposed for tests and
/// for later use (marker directions, contact set-up).
/// @throws std::invalid_argument for an empty chain, a segment of length <= 0 or an arc of
///         radius <= 0, or s outside [0, L] (beyond a rounding allowance of 1e-12 L).
CentrelineFrame centreline_frame(const std::vector<Segment>& segments, double s);

}  // namespace ctrfe::mesh
