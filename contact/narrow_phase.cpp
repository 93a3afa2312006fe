// SPDX-License-Identifier: MIT
#include "contact/narrow_phase.hpp"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/exec/parallel.hpp"

namespace ctrfe::contact {

const char* to_string(ProjectionStatus s) {
  switch (s) {
    case ProjectionStatus::inside:
      return "inside";
    case ProjectionStatus::boundary:
      return "boundary";
    case ProjectionStatus::outside:
      return "outside";
    case ProjectionStatus::fringe:
      return "fringe";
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

// A projection's fields at its last iterate (p evaluated at xi) with contact normal n, and its
// status: outside once it left the face for good, else not_converged, else inside or outside by
// the inside tolerance.
void finish(Projection& out, const Eigen::Vector3d& y_s, const Face& face, const FacePoint& p,
            const Eigen::Vector2d& xi, const Eigen::Vector3d& n, bool converged,
            const ProjectionOptions& options) {
  out.xi = xi;
  out.point = p.x;
  out.normal = n;
  out.tangent1 = (p.x1 - p.x1.dot(n) * n).normalized();
  out.tangent2 = n.cross(out.tangent1);
  out.gap = n.dot(y_s - p.x);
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
  finish(out, y_s, face, p, xi, face.sign * p.x1.cross(p.x2).normalized(), converged, options);
  return out;
}

namespace {

// The point of edge e (parameter t in [0, 1] from its first corner) nearest to y: Newton on
// f(t) = |r|^2 / 2, f' = -r . x_t, f'' = x_t . x_t - r . x_tt (Gauss-Newton where f'' <= 0), t
// kept in [0, 1], then the ends compared (a local minimum inside the edge need not be the
// edge's nearest point). Returns the distance; adds the Newton iterations to `iterations`.
double nearest_on_edge(const Eigen::Vector3d& y, const Face& face, int e,
                       const ProjectionOptions& options, double& t_best, int& iterations) {
  const FaceEdge E = face_edge(face.type, e);
  const Eigen::Vector2d d = E.b - E.a;
  auto distance_at = [&](double t) { return (y - evaluate(face, E.a + t * d).x).norm(); };
  double t = 0.5;
  for (int it = 0; it < options.max_iterations; ++it) {
    ++iterations;
    const FacePoint p = evaluate(face, E.a + t * d);
    const Eigen::Vector3d r = y - p.x;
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
  double best = std::numeric_limits<double>::infinity();
  for (double c : {t, 0.0, 1.0})
    if (const double dist = distance_at(c); dist < best) {
      best = dist;
      t_best = c;
    }
  return best;
}

}  // namespace

Projection project_to_boundary(const Eigen::Vector3d& y_s, const Face& face,
                               const ProjectionOptions& options) {
  Projection out;
  out.nodes = face.nodes;
  double best = std::numeric_limits<double>::infinity();
  int best_edge = -1;
  double best_t = 0.0;
  for (int e = 0; e < face_edges(face.type); ++e) {
    double t = 0.0;
    if (const double dist = nearest_on_edge(y_s, face, e, options, t, out.iterations);
        dist < best) {
      best = dist;
      best_edge = e;
      best_t = t;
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

namespace {

// The interpolated normal field at a face point: n = nbar / |nbar| and its derivatives
// n_{,alpha} = (I - n n^T) nbar_{,alpha} / |nbar|. False where |nbar| vanishes.
struct NormalField {
  Eigen::Vector3d n, n1, n2;
};
bool normal_field(const Face& face, const ShapeValues& s, NormalField& f) {
  const Eigen::Vector3d nbar =
      face.n.leftCols(face.nodes) * Eigen::Map<const Eigen::VectorXd>(s.N.data(), face.nodes);
  const double len = nbar.norm();
  if (!(len > 1e-8)) return false;
  f.n = nbar / len;
  Eigen::Vector3d d1 = Eigen::Vector3d::Zero(), d2 = Eigen::Vector3d::Zero();
  for (int a = 0; a < face.nodes; ++a) {
    d1 += s.d1[static_cast<std::size_t>(a)] * face.n.col(a);
    d2 += s.d2[static_cast<std::size_t>(a)] * face.n.col(a);
  }
  f.n1 = (d1 - f.n.dot(d1) * f.n) / len;
  f.n2 = (d2 - f.n.dot(d2) * f.n) / len;
  return true;
}

}  // namespace

Projection project_along_normals(const Eigen::Vector3d& y_s, const Face& face,
                                 const ProjectionOptions& options) {
  Projection out;
  out.nodes = face.nodes;
  out.along_normals = true;
  Eigen::Vector2d xi = face_centre(face.type);
  FacePoint p = evaluate(face, xi);
  NormalField nf;
  const auto degenerate = [&] {
    out.status = ProjectionStatus::degenerate;
    out.xi = xi;
    return out;
  };
  if (is_degenerate(p, options.degenerate_sine) || !normal_field(face, p.s, nf))
    return degenerate();
  double g = nf.n.dot(y_s - p.x);
  // The face's size, for the gap's share of the convergence test (xi is O(1), g is in mm).
  const double size = std::max(p.x1.norm(), p.x2.norm());
  bool converged = false;
  for (int it = 1; it <= options.max_iterations; ++it) {
    out.iterations = it;
    // R = y_s - x - g n; dR = -[b_1, b_2, n] (dxi, dg) with b_alpha = x_{,alpha} + g n_{,alpha}.
    const Eigen::Vector3d R = y_s - p.x - g * nf.n;
    Eigen::Matrix3d J;
    J.col(0) = p.x1 + g * nf.n1;
    J.col(1) = p.x2 + g * nf.n2;
    J.col(2) = nf.n;
    // The field must cross the face: n not (nearly) in the span of b_1, b_2.
    if (!(std::abs(J.determinant()) > options.degenerate_sine * J.col(0).norm() * J.col(1).norm()))
      return degenerate();
    const Eigen::Vector3d dz = J.partialPivLu().solve(R);
    Eigen::Vector2d dxi = dz.head<2>();
    double dg = dz(2);
    const double step = std::max(dxi.cwiseAbs().maxCoeff(), std::abs(dg) / size);
    if (!std::isfinite(step)) break;
    if (step > 0.5) {  // the trust region of project_point
      dxi *= 0.5 / step;
      dg *= 0.5 / step;
    }
    xi += dxi;
    g += dg;
    p = evaluate(face, xi);
    if (is_degenerate(p, options.degenerate_sine) || !normal_field(face, p.s, nf))
      return degenerate();
    if (step <= options.tolerance) {
      converged = true;
      break;
    }
    if (outside_distance(face.type, xi) > options.give_up_outside) break;
  }
  finish(out, y_s, face, p, xi, nf.n, converged, options);
  if (converged) {
    // dy_s = J (dxi, dg) at the solution, so dxi = (J^-1)_{0:2} dy_s and dn = [n_1 n_2] dxi.
    Eigen::Matrix3d J;
    J.col(0) = p.x1 + g * nf.n1;
    J.col(1) = p.x2 + g * nf.n2;
    J.col(2) = nf.n;
    const Eigen::Matrix3d Jinv = J.inverse();
    Eigen::Matrix<double, 3, 2> dn;
    dn.col(0) = nf.n1;
    dn.col(1) = nf.n2;
    out.normal_rate = dn * Jinv.topRows<2>();
  }
  return out;
}

namespace {

// The edges (bit e) that xi lies beyond by more than tol; xi on an edge is on it.
unsigned crossed_edges(mesh::ElementType type, const Eigen::Vector2d& xi, double tol) {
  unsigned m = 0;
  if (type == mesh::ElementType::quad4) {
    // Edges 0 .. 3: eta = -1, xi = 1, eta = 1, xi = -1 (face_edge's corner order).
    if (xi[1] < -1.0 - tol) m |= 1u;
    if (xi[0] > 1.0 + tol) m |= 2u;
    if (xi[1] > 1.0 + tol) m |= 4u;
    if (xi[0] < -1.0 - tol) m |= 8u;
    return m;
  }
  // Edges 0 .. 2: xi_2 = 0, xi_1 + xi_2 = 1, xi_1 = 0.
  if (xi[1] < -tol) m |= 1u;
  if (xi[0] + xi[1] > 1.0 + tol) m |= 2u;
  if (xi[0] < -tol) m |= 4u;
  return m;
}

}  // namespace

bool to_fringe(Projection& p, const Face& face, double band, double tol,
               const ProjectionOptions& options) {
  if (!(band > 0.0) || !p.along_normals || p.status != ProjectionStatus::outside) return false;
  const unsigned crossed = crossed_edges(face.type, p.xi, tol);
  if (crossed == 0) return false;
  double distance = std::numeric_limits<double>::infinity();
  for (int e = 0; e < face_edges(face.type); ++e) {
    if (!(crossed & (1u << e))) continue;
    if (!face.free_edge[static_cast<std::size_t>(e)]) return false;  // across an interior edge
    double t = 0.0;
    int iterations = 0;
    distance = std::min(distance, nearest_on_edge(p.point, face, e, options, t, iterations));
  }
  if (!(distance < band)) return false;
  const double t = 1.0 - distance / band;
  p.status = ProjectionStatus::fringe;
  p.taper = t * t * (3.0 - 2.0 * t);
  return p.taper > 0.0;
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
  if (p.status != ProjectionStatus::inside || p.along_normals) return v;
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
    Eigen::Matrix<double, 2, 3> rhs;                                           // H dxi = rhs dy_b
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

namespace {

// A Projection packed for the narrow phase's kernel: its reals and integers in fixed slots.
constexpr std::size_t kReals = 33, kInts = 8;

CTRFE_DEVICE_FUNCTION inline void pack(const Projection& p, const exec::View<double**>& real,
                                       const exec::View<int**>& ints, std::size_t i) {
  std::size_t r = 0;
  const auto put3 = [&](const Eigen::Vector3d& v) {
    for (int d = 0; d < 3; ++d) real(i, r++) = v(d);
  };
  real(i, r++) = p.xi(0);
  real(i, r++) = p.xi(1);
  put3(p.point);
  put3(p.normal);
  put3(p.tangent1);
  put3(p.tangent2);
  real(i, r++) = p.gap;
  real(i, r++) = p.distance;
  real(i, r++) = p.outside_by;
  for (std::size_t a = 0; a < 6; ++a) real(i, r++) = p.N[a];
  real(i, r++) = p.taper;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) real(i, r++) = p.normal_rate(a, b);
  ints(i, 4) = static_cast<int>(p.status);
  ints(i, 5) = p.iterations;
  ints(i, 6) = p.nodes;
  ints(i, 7) = p.along_normals ? 1 : 0;
}

Projection unpack(const exec::View<double**>::HostMirror& real,
                  const exec::View<int**>::HostMirror& ints, std::size_t i) {
  Projection p;
  std::size_t r = 0;
  const auto get3 = [&] {
    Eigen::Vector3d v;
    for (int d = 0; d < 3; ++d) v(d) = real(i, r++);
    return v;
  };
  p.xi(0) = real(i, r++);
  p.xi(1) = real(i, r++);
  p.point = get3();
  p.normal = get3();
  p.tangent1 = get3();
  p.tangent2 = get3();
  p.gap = real(i, r++);
  p.distance = real(i, r++);
  p.outside_by = real(i, r++);
  for (std::size_t a = 0; a < 6; ++a) p.N[a] = real(i, r++);
  p.taper = real(i, r++);
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) p.normal_rate(a, b) = real(i, r++);
  p.status = static_cast<ProjectionStatus>(ints(i, 4));
  p.iterations = ints(i, 5);
  p.nodes = ints(i, 6);
  p.along_normals = ints(i, 7) != 0;
  return p;
}

}  // namespace

std::vector<NodeContact> closest_faces(const ContactSurface& contactor,
                                       const ContactSurface& target,
                                       const std::vector<CandidatePair>& pairs,
                                       const ProjectionOptions& options) {
  // The candidates by node (pairs are sorted by node): node i's faces are
  // faces[start[i] .. start[i + 1]), handed to a kernel over the nodes.
  std::vector<int> node_list, start, face_list;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    if (node_list.empty() || pairs[k].node != node_list.back()) {
      node_list.push_back(pairs[k].node);
      start.push_back(static_cast<int>(k));
    }
    face_list.push_back(pairs[k].face);
  }
  if (node_list.empty()) return {};
  start.push_back(static_cast<int>(pairs.size()));
  const std::size_t nn = node_list.size();
  const exec::View<int*> nodes = exec::device_copy("contact::narrow_nodes", node_list);
  const exec::View<int*> first = exec::device_copy("contact::narrow_start", start);
  const exec::View<int*> faces = exec::device_copy("contact::narrow_faces", face_list);
  const exec::View<int*> status("contact::narrow_status", pairs.size());
  const exec::View<double**> real("contact::narrow_real", nn, kReals);
  const exec::View<int**> ints("contact::narrow_ints", nn, kInts);
  const exec::View<double**> y_c = contactor.points(), y_t = target.points();
  const exec::View<double**> n_t = target.normals();
  const exec::View<int**> conn = target.connectivity();
  const exec::View<char*> free_edge = target.free_edges();
  const mesh::ElementType type = target.type();
  const double sign = target.sign();
  const ProjectionOptions o = options;
  exec::parallel_for(
      "contact::narrow_phase", nn,
      CTRFE_LAMBDA(nodes, first, faces, status, real, ints, y_c, y_t, n_t, conn, free_edge, type,
                   sign, o)(std::size_t i) {
        const auto node = static_cast<std::size_t>(nodes(i));
        const Eigen::Vector3d y(y_c(node, 0), y_c(node, 1), y_c(node, 2));
        const double infinity = std::numeric_limits<double>::infinity();
        double best_inside = infinity, best_outside = infinity;
        int best_face = -1, candidates = 0, degenerate = 0, not_converged = 0;
        Projection best;
        const auto begin = static_cast<std::size_t>(first(i));
        const auto end = static_cast<std::size_t>(first(i + 1));
        for (std::size_t k = begin; k < end; ++k) {
          const auto f = static_cast<std::size_t>(faces(k));
          const Face face = make_face(y_t, n_t, conn, free_edge, f, type, sign);
          const Projection p =
              o.normal_field ? project_along_normals(y, face, o) : project_point(y, face, o);
          status(k) = static_cast<int>(p.status);
          ++candidates;
          switch (p.status) {
            case ProjectionStatus::inside:
              // Several faces can hold the node (on a shared edge, or a face across the tube
              // within the search radius): the nearest is the one it touches.
              if (p.distance < best_inside) {
                best_inside = p.distance;
                best_face = faces(k);
                best = p;
              }
              break;
            case ProjectionStatus::boundary:  // the projections never return these two
            case ProjectionStatus::fringe:
            case ProjectionStatus::outside:
              if (best_inside == infinity && p.outside_by < best_outside) {
                best_outside = p.outside_by;
                best_face = faces(k);
                best = p;
              }
              break;
            case ProjectionStatus::degenerate:
              ++degenerate;
              break;
            case ProjectionStatus::not_converged:
              ++not_converged;
              break;
          }
        }
        if (best_inside == infinity && o.normal_field) {
          // No dead zones along the field; beyond the surface's free edge, the fringe: of the
          // candidates the node lies beyond across free edges only, the nearest (a face that
          // meets the edge at a corner only can be nearer by outside_by, but not a fringe).
          double best_taper = 0.0;
          for (std::size_t k = begin; k < end && o.free_edge_band > 0.0; ++k) {
            if (static_cast<ProjectionStatus>(status(k)) != ProjectionStatus::outside) continue;
            const auto f = static_cast<std::size_t>(faces(k));
            const Face face = make_face(y_t, n_t, conn, free_edge, f, type, sign);
            Projection p = project_along_normals(y, face, o);
            if (to_fringe(p, face, o.free_edge_band, o.inside_tolerance, o) &&
                p.taper > best_taper) {
              best_taper = p.taper;
              best_face = faces(k);
              best = p;
            }
          }
        } else if (best_inside == infinity) {
          // Dead zone of a convex edge or corner: the nearest interior edge point of the
          // candidates that projected outside.
          double best_boundary = infinity;
          for (std::size_t k = begin; k < end; ++k) {
            const auto st = static_cast<ProjectionStatus>(status(k));
            if (st != ProjectionStatus::outside && st != ProjectionStatus::boundary) continue;
            const auto f = static_cast<std::size_t>(faces(k));
            const Projection p =
                project_to_boundary(y, make_face(y_t, n_t, conn, free_edge, f, type, sign), o);
            if (p.status == ProjectionStatus::boundary && p.distance < best_boundary) {
              best_boundary = p.distance;
              best_face = faces(k);
              best = p;
            }
          }
        }
        pack(best, real, ints, i);
        ints(i, 0) = best_face;
        ints(i, 1) = candidates;
        ints(i, 2) = degenerate;
        ints(i, 3) = not_converged;
      });
  const auto real_host = exec::create_mirror_view(real);
  const auto ints_host = exec::create_mirror_view(ints);
  exec::deep_copy(real_host, real);
  exec::deep_copy(ints_host, ints);
  std::vector<NodeContact> out(nn);
  for (std::size_t i = 0; i < nn; ++i) {
    NodeContact& nc = out[i];
    nc.node = node_list[i];
    nc.face = ints_host(i, 0);
    nc.candidates = ints_host(i, 1);
    nc.degenerate = ints_host(i, 2);
    nc.not_converged = ints_host(i, 3);
    nc.projection = unpack(real_host, ints_host, i);
  }
  return out;
}

}  // namespace ctrfe::contact
