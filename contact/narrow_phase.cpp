// SPDX-License-Identifier: MIT
#include "contact/narrow_phase.hpp"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

namespace ctrfe::contact {

const char* to_string(ProjectionStatus s) {
  switch (s) {
    case ProjectionStatus::inside:
      return "inside";
    case ProjectionStatus::boundary:
      return "boundary";
    case ProjectionStatus::outside:
      return "outside";
    case ProjectionStatus::not_converged:
      return "not_converged";
    case ProjectionStatus::degenerate:
      return "degenerate";
  }
  return "unknown";
}

namespace {

// x(xi), its tangents x_{,alpha} and second derivatives x_{,alpha beta} at one point.
struct FacePoint {
  ShapeValues s;
  Eigen::Vector3d x, x1, x2, x11, x12, x22;
};

FacePoint evaluate(const Face& face, const Eigen::Vector2d& xi) {
  FacePoint p;
  p.s = shape_values(face.type, xi);
  p.x = face.combine(p.s.N);
  p.x1 = face.combine(p.s.d1);
  p.x2 = face.combine(p.s.d2);
  p.x11 = face.combine(p.s.d11);
  p.x12 = face.combine(p.s.d12);
  p.x22 = face.combine(p.s.d22);
  return p;
}

// |x_1 x x_2| <= sine |x_1| |x_2|, or a zero tangent: no tangent plane.
bool is_degenerate(const FacePoint& p, double sine) {
  const double l1 = p.x1.norm(), l2 = p.x2.norm();
  return !(l1 > 0.0 && l2 > 0.0) || p.x1.cross(p.x2).norm() <= sine * l1 * l2;
}

}  // namespace

Projection project_point(const Eigen::Vector3d& y_s, const Face& face,
                         const ProjectionOptions& options) {
  Projection out;
  out.nodes = face.nodes;
  Eigen::Vector2d xi = face_centre(face.type);
  FacePoint p = evaluate(face, xi);
  if (is_degenerate(p, options.degenerate_sine)) {
    out.status = ProjectionStatus::degenerate;
    out.xi = xi;
    return out;
  }
  bool converged = false;
  for (int it = 1; it <= options.max_iterations; ++it) {
    out.iterations = it;
    // F_alpha = -r . x_{,alpha};  H = M - [r . x_{,alpha beta}],  M = metric.
    const Eigen::Vector3d r = y_s - p.x;
    const Eigen::Vector2d F(-r.dot(p.x1), -r.dot(p.x2));
    Eigen::Matrix2d M;
    M << p.x1.dot(p.x1), p.x1.dot(p.x2), p.x1.dot(p.x2), p.x2.dot(p.x2);
    Eigen::Matrix2d H = M;
    H(0, 0) -= r.dot(p.x11);
    H(0, 1) -= r.dot(p.x12);
    H(1, 0) -= r.dot(p.x12);
    H(1, 1) -= r.dot(p.x22);
    // Newton on the exact Hessian where it is positive definite, else Gauss-Newton on M (SPD for
    // a non-degenerate face): a descent direction for f either way.
    const bool spd = H(0, 0) > 0.0 && H.determinant() > 0.0;
    Eigen::Vector2d dxi = -(spd ? H : M).inverse() * F;
    const double step = dxi.cwiseAbs().maxCoeff();
    if (!std::isfinite(step)) break;
    if (step > 0.5) dxi *= 0.5 / step;  // a trust region in xi: the face is O(1) wide
    xi += dxi;
    p = evaluate(face, xi);
    if (is_degenerate(p, options.degenerate_sine)) {
      out.status = ProjectionStatus::degenerate;
      out.xi = xi;
      return out;
    }
    if (step <= options.tolerance) {
      converged = true;
      break;
    }
    if (outside_distance(face.type, xi) > options.give_up_outside) break;  // left the face
  }
  // The frame and gap at the last iterate (final re-evaluation: p is at xi).
  const Eigen::Vector3d c = p.x1.cross(p.x2);
  out.xi = xi;
  out.point = p.x;
  out.normal = face.sign * c.normalized();
  out.tangent1 = p.x1.normalized();
  out.tangent2 = out.normal.cross(out.tangent1);
  out.gap = out.normal.dot(y_s - p.x);
  out.distance = (y_s - p.x).norm();
  out.outside_by = outside_distance(face.type, xi);
  out.N = p.s.N;
  if (out.outside_by > options.give_up_outside)
    out.status = ProjectionStatus::outside;
  else if (!converged)
    out.status = ProjectionStatus::not_converged;
  else
    out.status = out.outside_by <= options.inside_tolerance ? ProjectionStatus::inside
                                                            : ProjectionStatus::outside;
  return out;
}

Projection project_to_boundary(const Eigen::Vector3d& y_s, const Face& face,
                               const ProjectionOptions& options) {
  Projection out;
  out.nodes = face.nodes;
  double best = std::numeric_limits<double>::infinity();
  int best_edge = -1;
  double best_t = 0.0;
  for (int e = 0; e < face_edges(face.type); ++e) {
    const FaceEdge E = face_edge(face.type, e);
    const Eigen::Vector2d d = E.b - E.a;
    auto distance_at = [&](double t) { return (y_s - evaluate(face, E.a + t * d).x).norm(); };
    // Newton on f(t) = |r|^2 / 2: f' = -r . x_t, f'' = x_t . x_t - r . x_tt (Gauss-Newton where
    // f'' <= 0), t kept in [0, 1].
    double t = 0.5;
    for (int it = 0; it < options.max_iterations; ++it) {
      ++out.iterations;
      const FacePoint p = evaluate(face, E.a + t * d);
      const Eigen::Vector3d r = y_s - p.x;
      const Eigen::Vector3d xt = d[0] * p.x1 + d[1] * p.x2;
      const Eigen::Vector3d xtt =
          d[0] * d[0] * p.x11 + 2.0 * d[0] * d[1] * p.x12 + d[1] * d[1] * p.x22;
      const double H = xt.dot(xt) - r.dot(xtt);
      const double dt = r.dot(xt) / (H > 0.0 ? H : xt.dot(xt));
      if (!std::isfinite(dt)) break;
      const double t_new = std::clamp(t + std::clamp(dt, -0.5, 0.5), 0.0, 1.0);
      const double moved = std::abs(t_new - t);
      t = t_new;
      if (moved <= options.tolerance) break;
    }
    // The ends too: a local minimum inside the edge need not be the edge's nearest point.
    for (double c : {t, 0.0, 1.0})
      if (const double dist = distance_at(c); dist < best) {
        best = dist;
        best_edge = e;
        best_t = c;
      }
  }
  const FaceEdge E = face_edge(face.type, best_edge);
  const Eigen::Vector2d xi = E.a + best_t * (E.b - E.a);
  const FacePoint p = evaluate(face, xi);
  out.xi = xi;
  out.point = p.x;
  out.N = p.s.N;
  out.outside_by = 0.0;
  if (is_degenerate(p, options.degenerate_sine)) {
    out.status = ProjectionStatus::degenerate;
    return out;
  }
  const Eigen::Vector3d nf = face.sign * p.x1.cross(p.x2).normalized();
  const Eigen::Vector3d r = y_s - p.x;
  out.distance = r.norm();
  const double s = nf.dot(r) >= 0.0 ? 1.0 : -1.0;
  out.normal = out.distance > 0.0 ? Eigen::Vector3d(s * r / out.distance) : nf;
  out.gap = out.normal.dot(r);
  out.tangent1 = (p.x1 - p.x1.dot(out.normal) * out.normal).normalized();
  out.tangent2 = out.normal.cross(out.tangent1);
  // On a free edge, or at a corner of one (t at an end whose neighbouring edge is free).
  const int n_edges = face_edges(face.type);
  const auto free = [&](int e) { return face.free_edge[static_cast<std::size_t>(e)]; };
  const double tol = options.inside_tolerance;
  const bool on_free = free(best_edge) ||
                       (best_t <= tol && free((best_edge + n_edges - 1) % n_edges)) ||
                       (best_t >= 1.0 - tol && free((best_edge + 1) % n_edges));
  out.status = on_free ? ProjectionStatus::outside : ProjectionStatus::boundary;
  return out;
}

GapGradient gap_gradient(const Projection& p) {
  GapGradient g;
  g.count = 1 + p.nodes;
  g.normal = p.normal;
  g.coeff[0] = 1.0;  // dg/dy_s = n
  for (int a = 0; a < p.nodes; ++a)
    g.coeff[static_cast<std::size_t>(a) + 1] = -p.N[static_cast<std::size_t>(a)];  // -N_a n
  return g;
}

GapSecondVariation gap_second_variation(const Projection& p, const Face& face) {
  GapSecondVariation v;
  if (p.status != ProjectionStatus::inside) return v;
  v.valid = true;
  v.count = 1 + face.nodes;
  const ShapeValues s = shape_values(face.type, p.xi);
  const Eigen::Vector3d a1 = face.combine(s.d1), a2 = face.combine(s.d2);
  const Eigen::Vector3d x11 = face.combine(s.d11), x12 = face.combine(s.d12),
                        x22 = face.combine(s.d22);
  const Eigen::Vector3d& n = p.normal;
  const double g = p.gap;
  Eigen::Matrix2d m, kappa;
  m << a1.dot(a1), a1.dot(a2), a2.dot(a1), a2.dot(a2);
  kappa << n.dot(x11), n.dot(x12), n.dot(x12), n.dot(x22);
  const Eigen::Matrix2d Hinv = (m - g * kappa).inverse();
  Eigen::Matrix<double, 2, 3> A;
  A.row(0) = a1.transpose();
  A.row(1) = a2.transpose();
  const Eigen::Matrix2d minv = m.inverse();
  Eigen::Matrix<double, 3, 2> contra;  // columns a^alpha
  contra.col(0) = minv(0, 0) * a1 + minv(0, 1) * a2;
  contra.col(1) = minv(1, 0) * a1 + minv(1, 1) * a2;
  // dxi / dy_b and dn / dy_b, block by block.
  for (int b = 0; b < v.count; ++b) {
    Eigen::Matrix<double, 2, 3> rhs;  // H dxi = rhs dy_b
    Eigen::Matrix<double, 2, 3> direct = Eigen::Matrix<double, 2, 3>::Zero();  // N_{a,alpha} n^T
    if (b == 0) {
      rhs = A;
    } else {
      const auto a = static_cast<std::size_t>(b - 1);
      direct.row(0) = s.d1[a] * n.transpose();
      direct.row(1) = s.d2[a] * n.transpose();
      rhs = -s.N[a] * A + g * direct;
    }
    const Eigen::Matrix<double, 2, 3> dxi = Hinv * rhs;
    v.dxi.block<2, 3>(0, 3 * b) = dxi;
    v.dnormal.block<3, 3>(0, 3 * b) = -contra * (direct + kappa * dxi);
  }
  // d2g / dy_b dy_c = n (dc_b / dy_c) + c_b dn / dy_c.
  for (int b = 0; b < v.count; ++b) {
    const double cb = b == 0 ? 1.0 : -s.N[static_cast<std::size_t>(b - 1)];
    for (int c = 0; c < v.count; ++c) {
      Eigen::Matrix3d block = cb * v.dnormal.block<3, 3>(0, 3 * c);
      if (b > 0) {
        const auto a = static_cast<std::size_t>(b - 1);
        const Eigen::RowVector3d dcb =
            -(s.d1[a] * v.dxi.block<1, 3>(0, 3 * c) + s.d2[a] * v.dxi.block<1, 3>(1, 3 * c));
        block += n * dcb;
      }
      v.hessian.block<3, 3>(3 * b, 3 * c) = block;
    }
  }
  return v;
}

std::vector<NodeContact> closest_faces(const ContactSurface& contactor,
                                       const ContactSurface& target,
                                       const std::vector<CandidatePair>& pairs,
                                       const ProjectionOptions& options) {
  std::vector<NodeContact> out;
  for (std::size_t k = 0; k < pairs.size();) {
    NodeContact nc;
    nc.node = pairs[k].node;
    const Eigen::Vector3d y = contactor.point(static_cast<std::size_t>(nc.node));
    double best_inside = std::numeric_limits<double>::infinity();
    double best_outside = std::numeric_limits<double>::infinity();
    std::vector<int> outside_faces;  // candidates to try project_to_boundary on
    for (; k < pairs.size() && pairs[k].node == nc.node; ++k) {
      const int f = pairs[k].face;
      const Projection p = project_point(y, target.face(static_cast<std::size_t>(f)), options);
      ++nc.candidates;
      switch (p.status) {
        case ProjectionStatus::inside:
          // Several faces can hold the node (on a shared edge, or a face across the tube within
          // the search radius): the nearest is the one it touches.
          if (p.distance < best_inside) {
            best_inside = p.distance;
            nc.face = f;
            nc.projection = p;
          }
          break;
        case ProjectionStatus::boundary:  // project_point never returns it
        case ProjectionStatus::outside:
          outside_faces.push_back(f);
          if (best_inside == std::numeric_limits<double>::infinity() &&
              p.outside_by < best_outside) {
            best_outside = p.outside_by;
            nc.face = f;
            nc.projection = p;
          }
          break;
        case ProjectionStatus::degenerate:
          ++nc.degenerate;
          break;
        case ProjectionStatus::not_converged:
          ++nc.not_converged;
          break;
      }
    }
    if (best_inside == std::numeric_limits<double>::infinity()) {
      // Dead zone of a convex edge or corner: the nearest interior edge point of the candidates.
      double best_boundary = std::numeric_limits<double>::infinity();
      for (const int f : outside_faces) {
        const Projection p =
            project_to_boundary(y, target.face(static_cast<std::size_t>(f)), options);
        if (p.status == ProjectionStatus::boundary && p.distance < best_boundary) {
          best_boundary = p.distance;
          nc.face = f;
          nc.projection = p;
        }
      }
    }
    out.push_back(nc);
  }
  return out;
}

}  // namespace ctrfe::contact
