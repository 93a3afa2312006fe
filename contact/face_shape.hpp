// SPDX-License-Identifier: MIT
#pragma once
/// @file face_shape.hpp
/// Geometry of one contact face: the 4-node bilinear quadrilateral (MITC4) and the 6-node quadratic
/// triangle (MITC6), their shape functions with first and second parametric derivatives, the face
/// point x(xi) = sum_a N_a(xi) y_a, and a box that provably contains the whole face.
///
/// Parametric coordinates xi = (xi_1, xi_2):
/// - quad4: xi in [-1, 1]^2, local nodes at (-1,-1), (1,-1), (1,1), (-1,1) (the mesh's
///   counter-clockwise order seen from outside), N_a = (1 + xi_a xi_1)(1 + eta_a xi_2) / 4.
/// - tri6: area coordinates L1 = 1 - xi_1 - xi_2, L2 = xi_1, L3 = xi_2 (corners 0, 1, 2 at
///   (0,0), (1,0), (0,1)); N_0 = L1 (2 L1 - 1), N_1 = L2 (2 L2 - 1), N_2 = L3 (2 L3 - 1),
///   N_3 = 4 L1 L2, N_4 = 4 L2 L3, N_5 = 4 L3 L1 (mid-side nodes 3 (0-1), 4 (1-2), 5 (2-0)): the
///   standard quadratic triangle in area coordinates, with the tube mesh's numbering.
/// In both, x_{,1} x x_{,2} points along the mesh's director (outward), see tube_mesh.hpp.
///
/// The contact library keeps its own copy of these few polynomials (rather than kernels/'s) so that
/// it stays independent of the shell kernels; the tests check their derivatives by differences and
/// the faces they span against the tube meshes (tests/contact).

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>

#include "core/mesh/tube_mesh.hpp"

namespace ctrfe::contact {

/// Shape functions and their derivatives at one parametric point (entries beyond `nodes` unused).
struct ShapeValues {
  int nodes = 0;
  std::array<double, 6> N{};    ///< N_a
  std::array<double, 6> d1{};   ///< dN_a / dxi_1
  std::array<double, 6> d2{};   ///< dN_a / dxi_2
  std::array<double, 6> d11{};  ///< d2 N_a / dxi_1^2
  std::array<double, 6> d12{};  ///< d2 N_a / dxi_1 dxi_2
  std::array<double, 6> d22{};  ///< d2 N_a / dxi_2^2
};

/// Evaluates the shape functions of `type` at xi (any xi: outside the face they extrapolate).
inline ShapeValues shape_values(mesh::ElementType type, const Eigen::Vector2d& xi) {
  ShapeValues s;
  if (type == mesh::ElementType::quad4) {
    constexpr std::array<double, 4> xa{-1.0, 1.0, 1.0, -1.0}, ea{-1.0, -1.0, 1.0, 1.0};
    s.nodes = 4;
    for (std::size_t a = 0; a < 4; ++a) {
      const double p = 1.0 + xa[a] * xi[0], q = 1.0 + ea[a] * xi[1];
      s.N[a] = 0.25 * p * q;
      s.d1[a] = 0.25 * xa[a] * q;
      s.d2[a] = 0.25 * ea[a] * p;
      s.d12[a] = 0.25 * xa[a] * ea[a];  // d11 = d22 = 0: bilinear
    }
    return s;
  }
  const double L1 = 1.0 - xi[0] - xi[1], L2 = xi[0], L3 = xi[1];
  s.nodes = 6;
  s.N = {L1 * (2.0 * L1 - 1.0), L2 * (2.0 * L2 - 1.0), L3 * (2.0 * L3 - 1.0),
         4.0 * L1 * L2,         4.0 * L2 * L3,         4.0 * L3 * L1};
  // dL1/dxi = (-1, -1), dL2/dxi = (1, 0), dL3/dxi = (0, 1).
  s.d1 = {1.0 - 4.0 * L1, 4.0 * L2 - 1.0, 0.0, 4.0 * (L1 - L2), 4.0 * L3, -4.0 * L3};
  s.d2 = {1.0 - 4.0 * L1, 0.0, 4.0 * L3 - 1.0, -4.0 * L2, 4.0 * L2, 4.0 * (L1 - L3)};
  s.d11 = {4.0, 4.0, 0.0, -8.0, 0.0, 0.0};
  s.d12 = {4.0, 0.0, 0.0, -4.0, 4.0, -4.0};
  s.d22 = {4.0, 0.0, 4.0, 0.0, 0.0, -8.0};
  return s;
}

/// The parametric centre: a starting point for the projection.
inline Eigen::Vector2d face_centre(mesh::ElementType type) {
  return type == mesh::ElementType::quad4 ? Eigen::Vector2d(0.0, 0.0)
                                          : Eigen::Vector2d(1.0 / 3.0, 1.0 / 3.0);
}

/// How far xi lies outside the parametric face (0 inside or on the boundary): for the quad the
/// largest excess max(|xi_i| - 1), for the triangle the largest negative area coordinate.
inline double outside_distance(mesh::ElementType type, const Eigen::Vector2d& xi) {
  if (type == mesh::ElementType::quad4)
    return std::max({0.0, std::abs(xi[0]) - 1.0, std::abs(xi[1]) - 1.0});
  return std::max({0.0, -xi[0], -xi[1], xi[0] + xi[1] - 1.0});
}

/// Number of edges: 4 (quad4) or 3 (tri6).
inline int face_edges(mesh::ElementType type) { return type == mesh::ElementType::quad4 ? 4 : 3; }

/// Edge e's end corners (local corner nodes, counter-clockwise) and its ends in parametric space:
/// xi(t) = (1 - t) a + t b, t in [0, 1] (straight in xi for both elements).
struct FaceEdge {
  int corner0, corner1;
  Eigen::Vector2d a, b;
};
inline FaceEdge face_edge(mesh::ElementType type, int e) {
  // Plain constant tables (no function-local statics): a kernel calls this.
  constexpr double quad[4][2] = {{-1.0, -1.0}, {1.0, -1.0}, {1.0, 1.0}, {-1.0, 1.0}};
  constexpr double tri[3][2] = {{0.0, 0.0}, {1.0, 0.0}, {0.0, 1.0}};
  const bool q = type == mesh::ElementType::quad4;
  const int n = q ? 4 : 3, e1 = (e + 1) % n;
  const double(*c)[2] = q ? quad : tri;
  return {e, e1, Eigen::Vector2d(c[e][0], c[e][1]), Eigen::Vector2d(c[e1][0], c[e1][1])};
}

/// One face's current nodes (columns 0 .. nodes-1 of y) and the sign of its contact normal.
struct Face {
  mesh::ElementType type = mesh::ElementType::quad4;
  int nodes = 4;
  Eigen::Matrix<double, 3, 6> y = Eigen::Matrix<double, 3, 6>::Zero();  ///< (xyz, local node)
  double sign = 1.0;  ///< contact normal = sign * (x_{,1} x x_{,2}) / |...|
  /// The nodes' contact normals sigma V_a (unit; the shell's directors signed to the open side):
  /// the continuous normal field of narrow_phase.hpp's project_along_normals. Zero where the
  /// face was built from points alone.
  Eigen::Matrix<double, 3, 6> n = Eigen::Matrix<double, 3, 6>::Zero();
  /// Edge e (face_edge(type, e)) is on the surface's free boundary (used by one face only): a
  /// closest point there means the contactor is off the target's edge, not at a kink.
  std::array<bool, 4> free_edge{};

  /// sum_a c_a y_a over the face's nodes.
  Eigen::Vector3d combine(const std::array<double, 6>& c) const {
    Eigen::Vector3d v = Eigen::Vector3d::Zero();
    for (int a = 0; a < nodes; ++a) v += c[static_cast<std::size_t>(a)] * y.col(a);
    return v;
  }
};

/// Face f of a surface from its point, nodal normal, connectivity and free-edge tables (Views or
/// their host mirrors: (node, xyz), (node, xyz), (face, local node), (4 face + edge)): what the
/// narrow phase's kernel and ContactSurface::face both build.
template <class Points, class Normals, class Connectivity, class FreeEdges>
Face make_face(const Points& y, const Normals& normal, const Connectivity& conn,
               const FreeEdges& free_edge, std::size_t f, mesh::ElementType type, double sign) {
  Face F;
  F.type = type;
  F.nodes = type == mesh::ElementType::quad4 ? 4 : 6;
  F.sign = sign;
  for (int a = 0; a < F.nodes; ++a) {
    const auto node = static_cast<std::size_t>(conn(f, static_cast<std::size_t>(a)));
    for (int d = 0; d < 3; ++d) {
      F.y(d, a) = y(node, static_cast<std::size_t>(d));
      F.n(d, a) = normal(node, static_cast<std::size_t>(d));
    }
  }
  for (int e = 0; e < face_edges(type); ++e)
    F.free_edge[static_cast<std::size_t>(e)] = free_edge(4 * f + static_cast<std::size_t>(e)) != 0;
  return F;
}

/// The corners of a box containing the whole face: the box of its Bezier control net (convex hull
/// property of the Bernstein-Bezier form; Farin, Curves and Surfaces for CAGD, on triangular
/// patches). Bilinear: the control points are the nodes. Quadratic triangle: the corners, and for
/// each edge (i, j) with mid-side node m_ij the control point 2 m_ij - (y_i + y_j) / 2 (the
/// quadratic through y_i, m_ij, y_j has that middle Bezier point), since the face bulges beyond its
/// nodes.
inline void face_bounds(const Face& f, Eigen::Vector3d& lo, Eigen::Vector3d& hi) {
  lo = hi = f.y.col(0);
  auto add = [&](const Eigen::Vector3d& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  };
  if (f.type == mesh::ElementType::quad4) {
    for (int a = 1; a < 4; ++a) add(f.y.col(a));
    return;
  }
  add(f.y.col(1));
  add(f.y.col(2));
  constexpr int edge[3][3] = {{0, 1, 3}, {1, 2, 4}, {2, 0, 5}};  // (corner, corner, mid-side)
  for (const auto& e : edge) add(2.0 * f.y.col(e[2]) - 0.5 * (f.y.col(e[0]) + f.y.col(e[1])));
}

}  // namespace ctrfe::contact
