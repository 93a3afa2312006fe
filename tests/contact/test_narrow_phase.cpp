// SPDX-License-Identifier: MIT
// Narrow phase: closest-point projection onto MITC4 (bilinear) and MITC6 (quadratic triangle)
// faces against closed forms (a flat face: the orthogonal foot; a faceted cylinder: the chord
// distance R cos(pi / n) - r), against dense sampling (curved tri6 face), the gap's linearisation
// against central finite differences (face level, and through the contact surfaces' mid-surface
// positions and directors), and the reported failures (outside the face, beyond the tube's end,
// degenerate faces). The projection along the faces' normal field (project_along_normals): a
// round trip from a known foot and gap, the closest point on flat faces, the exact clearance at
// the bore's nodes, continuity across face edges, and its gap's derivative along the normal.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <utility>
#include <vector>

#include "contact/broad_phase.hpp"
#include "contact/contact_surface.hpp"
#include "contact/narrow_phase.hpp"
#include "core/mesh/tube_mesh.hpp"

namespace ctrfe::contact {
namespace {

using mesh::ElementType;
using Vec3 = Eigen::Vector3d;
constexpr double kPi = std::numbers::pi;

mesh::ShellMesh straight_tube(double mid_radius, double wall, double length, int n_circ,
                              int n_axial, ElementType type) {
  mesh::TubeMeshSpec spec;
  spec.mid_radius = mid_radius;
  spec.thickness = wall;
  spec.segments = {{SegmentKind::straight, length, 0.0}};
  spec.n_axial = {n_axial};
  spec.n_circ = n_circ;
  spec.type = type;
  return mesh::build_tube_mesh(spec);
}

// A tilted plane: origin o, orthonormal in-plane axes e1, e2 and normal n = e1 x e2.
struct Plane {
  Vec3 o{0.3, -0.2, 1.0};
  Vec3 e1 = Vec3(1.0, 0.2, 0.1).normalized();
  Vec3 e2 = (Vec3(0.0, 1.0, 0.3) - Vec3(0.0, 1.0, 0.3).dot(e1) * e1).normalized();
  Vec3 n = e1.cross(e2);
  Vec3 at(double a, double b) const { return o + a * e1 + b * e2; }
};

// A planar, non-parallelogram quad (bilinear but not affine), counter-clockwise about n.
Face flat_quad(const Plane& P, double sign) {
  Face f;
  f.type = ElementType::quad4;
  f.nodes = 4;
  f.sign = sign;
  f.y.col(0) = P.at(0.0, 0.0);
  f.y.col(1) = P.at(2.0, 0.1);
  f.y.col(2) = P.at(1.6, 1.3);
  f.y.col(3) = P.at(0.2, 1.1);
  return f;
}

// A flat tri6: corners counter-clockwise about n, mid-side nodes at the edge midpoints.
Face flat_tri6(const Plane& P) {
  Face f;
  f.type = ElementType::tri6;
  f.nodes = 6;
  f.y.col(0) = P.at(0.0, 0.0);
  f.y.col(1) = P.at(2.0, 0.3);
  f.y.col(2) = P.at(0.4, 1.7);
  f.y.col(3) = 0.5 * (f.y.col(0) + f.y.col(1));
  f.y.col(4) = 0.5 * (f.y.col(1) + f.y.col(2));
  f.y.col(5) = 0.5 * (f.y.col(2) + f.y.col(0));
  return f;
}

void expect_frame(const Projection& p) {
  EXPECT_NEAR(p.normal.norm(), 1.0, 1e-14);
  EXPECT_NEAR(p.tangent1.norm(), 1.0, 1e-14);
  EXPECT_NEAR(p.tangent2.norm(), 1.0, 1e-14);
  EXPECT_NEAR(p.normal.dot(p.tangent1), 0.0, 1e-14);
  EXPECT_NEAR(p.tangent1.cross(p.tangent2).dot(p.normal), 1.0, 1e-14);  // right-handed
}

TEST(NarrowPhase, FlatFacesGiveTheOrthogonalFoot) {
  // Exact geometry: coordinates O(1), so 1e-13 absolute is a few hundred ulps of Newton's last
  // step.
  const Plane P;
  const Vec3 foot = P.at(0.9, 0.55);
  for (double sign : {1.0, -1.0}) {
    const Face q = flat_quad(P, sign);
    const Projection p = project_point(foot + 0.3 * P.n, q);
    ASSERT_EQ(p.status, ProjectionStatus::inside);
    EXPECT_LT((p.point - foot).norm(), 1e-13);
    EXPECT_NEAR(p.gap, 0.3 * sign, 1e-13);  // behind a face of the opposite sign: penetration
    EXPECT_LT((p.normal - sign * P.n).norm(), 1e-13);
    EXPECT_LE(p.iterations, 8);  // Newton: quadratic convergence from the centre
    expect_frame(p);
  }
  const Projection t = project_point(foot - 0.2 * P.n, flat_tri6(P));
  ASSERT_EQ(t.status, ProjectionStatus::inside);
  EXPECT_LT((t.point - foot).norm(), 1e-13);
  EXPECT_NEAR(t.gap, -0.2, 1e-13);
  expect_frame(t);
}

TEST(NarrowPhase, FacetedCylinderQuad4GivesTheChordGap) {
  // The outer tube's bore (R = 1.22 - 0.11 = 1.11) meshed with 16 flat quads around: face j is the
  // chord between phi_j and phi_j+1, at distance R cos(pi/16) from the axis. A point at radius
  // r = 1.095 (the inner tube's outer surface) and angle phi_mid + delta has the exact gap
  //   g = R cos(pi/16) - r cos(delta),
  // i.e. the exact-cylinder gap R - r = 0.015 less the chord's sagitta R (1 - cos(pi/16)) = 0.0213
  // at the face centre: the faceting error of MITC4 at 16 around exceeds the paper's clearance.
  const int n = 16;
  const double R = 1.11, r = 1.095;
  const mesh::ShellMesh m = straight_tube(1.22, 0.22, 10.0, n, 10, ElementType::quad4);
  const ContactSurface bore(m, SurfaceSide::inner);
  const int j = 3, k = 4;  // face (row k, sector j)
  const double z = 4.5;    // the row's middle (rings every 1 mm)
  for (double delta : {0.0, 0.05, -0.12, kPi / n}) {
    const double phi = (j + 0.5) * 2.0 * kPi / n + delta;
    const Vec3 y(r * std::cos(phi), r * std::sin(phi), z);
    const Projection p = project_point(y, bore.face(static_cast<std::size_t>(k * n + j)));
    ASSERT_EQ(p.status, ProjectionStatus::inside) << delta;
    EXPECT_NEAR(p.gap, R * std::cos(kPi / n) - r * std::cos(delta), 1e-13) << delta;
    // The bore's normal points to the axis: along -(cos phi_mid, sin phi_mid, 0).
    const double phim = (j + 0.5) * 2.0 * kPi / n;
    EXPECT_LT((p.normal + Vec3(std::cos(phim), std::sin(phim), 0.0)).norm(), 1e-13);
  }
  // At the face's edge (delta = pi/16: the node angle) the chord touches the cylinder, but the gap
  // is measured along the chord's normal: g = (R - r) cos(pi/16), and the foot is inside the face
  // by (R - r) sin(pi/16) along the chord.
  const double phi = (j + 1) * 2.0 * kPi / n;
  const Projection e =
      project_point(Vec3(r * std::cos(phi), r * std::sin(phi), z), bore.face(k * n + j));
  EXPECT_NEAR(e.gap, (R - r) * std::cos(kPi / n), 1e-13);
  EXPECT_EQ(e.status, ProjectionStatus::inside);  // on the edge: within inside_tolerance
}

// ---------------------------------------------------------------------------------------------
// The projection along the normal field.

const ProjectionOptions kFaceted{.normal_field = false};

// Nodal normals for a face: the unit vectors `base` tilted by t_a (different at every node, so the
// field is not constant and not the face's normal).
void set_normals(Face& f, const Vec3& base, const std::vector<Vec3>& tilt) {
  for (int a = 0; a < f.nodes; ++a)
    f.n.col(a) = (base + tilt[static_cast<std::size_t>(a)]).normalized();
}

// The field n(xi) = sum N_a n_a / |...| and x(xi), written out here from the shape functions.
void field_at(const Face& f, const Eigen::Vector2d& xi, Vec3& x, Vec3& n) {
  const ShapeValues s = shape_values(f.type, xi);
  x = n = Vec3::Zero();
  for (int a = 0; a < f.nodes; ++a) {
    x += s.N[static_cast<std::size_t>(a)] * f.y.col(a);
    n += s.N[static_cast<std::size_t>(a)] * f.n.col(a);
  }
  n.normalize();
}

// Curved faces with tilted nodal normals: a warped quad and a tri6 whose mid-side nodes bulge.
std::vector<Face> curved_faces_with_normals() {
  const Plane P;
  Face q = flat_quad(P, 1.0);
  q.y.col(2) += 0.15 * P.n;  // warped
  set_normals(q, P.n, {0.1 * P.e1, -0.05 * P.e2, 0.08 * P.e1 + 0.04 * P.e2, -0.1 * P.e1});
  Face t = flat_tri6(P);
  t.y.col(3) += 0.1 * P.n;
  t.y.col(4) -= 0.05 * P.n;
  set_normals(t, P.n,
              {0.05 * P.e1, -0.1 * P.e2, 0.1 * P.e1, 0.02 * P.e2, -0.06 * P.e1, 0.07 * P.e2});
  return {q, t};
}

TEST(NarrowPhase, NormalFieldProjectionRecoversAKnownFootAndGap) {
  // y = x(xi*) + g* n(xi*) for feet inside each face and gaps on both sides: the projection must
  // return xi*, g*, x(xi*) and n(xi*) (the three equations have that solution; Newton from the
  // centre must find it). Coordinates O(1): 1e-12.
  for (const Face& f : curved_faces_with_normals())
    for (const Eigen::Vector2d& xi : {Eigen::Vector2d(0.2, 0.3), Eigen::Vector2d(0.05, 0.6)})
      for (double g : {0.04, -0.02, 0.3}) {
        const Eigen::Vector2d xis =
            f.type == ElementType::quad4 ? Eigen::Vector2d(2 * xi - Eigen::Vector2d::Ones()) : xi;
        Vec3 x, n;
        field_at(f, xis, x, n);
        const Projection p = project_along_normals(x + g * n, f);
        ASSERT_EQ(p.status, ProjectionStatus::inside) << g;
        EXPECT_TRUE(p.along_normals);
        EXPECT_LT((p.xi - xis).norm(), 1e-12) << g;
        EXPECT_NEAR(p.gap, g, 1e-12);
        EXPECT_NEAR(p.distance, std::abs(g), 1e-12);
        EXPECT_LT((p.point - x).norm(), 1e-12);
        EXPECT_LT((p.normal - n).norm(), 1e-12);
        EXPECT_LE(p.iterations, 10);
        expect_frame(p);
        EXPECT_FALSE(gap_second_variation(p, f).valid);  // no exact Hessian for the field's gap
      }
}

TEST(NarrowPhase, NormalFieldOnAFlatFaceWithItsOwnNormalIsTheClosestPoint) {
  // Constant nodal normals equal to a flat face's normal: the field is the face's normal and the
  // projection along it is the orthogonal foot, as project_point gives it (1e-13, as there).
  const Plane P;
  const Vec3 foot = P.at(0.9, 0.55);
  for (double sign : {1.0, -1.0}) {
    Face q = flat_quad(P, sign);
    set_normals(q, sign * P.n, std::vector<Vec3>(4, Vec3::Zero()));
    const Projection a = project_along_normals(foot + 0.3 * P.n, q);
    const Projection b = project_point(foot + 0.3 * P.n, q);
    ASSERT_EQ(a.status, ProjectionStatus::inside);
    EXPECT_LT((a.point - foot).norm(), 1e-13);
    EXPECT_NEAR(a.gap, b.gap, 1e-13);
    EXPECT_LT((a.xi - b.xi).norm(), 1e-13);
    EXPECT_LT((a.normal - b.normal).norm(), 1e-13);
  }
  // Outside the face: flagged as project_point flags it.
  Face q = flat_quad(P, 1.0);
  set_normals(q, P.n, std::vector<Vec3>(4, Vec3::Zero()));
  EXPECT_EQ(project_along_normals(P.at(2.5, 1.0) + 0.1 * P.n, q).status, ProjectionStatus::outside);
}

TEST(NarrowPhase, NormalFieldGivesTheCylindersClearanceAtTheBoresNodes) {
  // The 16-around MITC4 bore (R = 1.11) of the faceted-cylinder test, its nodal normals the
  // radial directors. A point at r = 1.095 on a node's angle lies on that node's director: the
  // gap is the cylinders' R - r = 0.015 exactly (the closest point's is (R - r) cos(pi/16)); at a
  // face's middle angle the field is radial by symmetry and the gap is the chord's
  // R cos(pi/16) - r. 1e-13 as there.
  const int n = 16;
  const double R = 1.11, r = 1.095;
  const mesh::ShellMesh m = straight_tube(1.22, 0.22, 10.0, n, 10, ElementType::quad4);
  const ContactSurface bore(m, SurfaceSide::inner);
  const int j = 3, k = 4;
  const double z = 4.5;
  const Face f = bore.face(static_cast<std::size_t>(k * n + j));
  for (int end = 0; end < 2; ++end) {
    const double phi = (j + end) * 2.0 * kPi / n;
    const Projection p = project_along_normals(Vec3(r * std::cos(phi), r * std::sin(phi), z), f);
    EXPECT_EQ(p.status, ProjectionStatus::inside);
    EXPECT_NEAR(p.gap, R - r, 1e-13);
    EXPECT_LT((p.normal + Vec3(std::cos(phi), std::sin(phi), 0.0)).norm(), 1e-13);
  }
  const double phim = (j + 0.5) * 2.0 * kPi / n;
  const Projection c = project_along_normals(Vec3(r * std::cos(phim), r * std::sin(phim), z), f);
  EXPECT_NEAR(c.gap, R * std::cos(kPi / n) - r, 1e-13);
}

TEST(NarrowPhase, NormalFieldIsContinuousAcrossFaceEdgesWhereTheFacesNormalJumps) {
  // The 8-around MITC6 bore, 1 mm rings: points at r = 1.095 crossing the edge at a node angle
  // phi_j (phi_j -+ delta, delta = 1e-7 rad), each projected onto the face that holds it (the
  // least |g| of the inside projections over all faces). Along the normal field, gap and normal
  // change by O(delta) across the edge (bounds 1e-6: the field's derivative is O(1) per radian);
  // by the closest point the normal jumps by the kink between the two curved faces, about
  // 1.6 deg = 0.028 (asserted > 0.01: the check can tell the two apart).
  const int n = 8;
  const double r = 1.095, delta = 1e-7;
  const mesh::ShellMesh m = straight_tube(1.22, 0.22, 10.0, n, 10, ElementType::tri6);
  const ContactSurface bore(m, SurfaceSide::inner);
  const auto best = [&](const Vec3& y, bool field) {
    Projection b;
    double least = std::numeric_limits<double>::infinity();
    for (std::size_t f = 0; f < bore.faces(); ++f) {
      const Projection p =
          field ? project_along_normals(y, bore.face(f)) : project_point(y, bore.face(f));
      if (p.status == ProjectionStatus::inside && p.distance < least) {
        least = p.distance;
        b = p;
      }
    }
    EXPECT_LT(least, 0.1);
    return b;
  };
  for (int j : {0, 3})
    for (double z : {4.3, 6.8}) {
      const double phi = j * 2.0 * kPi / n;
      const auto at = [&](double a) { return Vec3(r * std::cos(a), r * std::sin(a), z); };
      const Projection a = best(at(phi - delta), true), b = best(at(phi + delta), true);
      EXPECT_LT(std::abs(a.gap - b.gap), 1e-6) << j << " " << z;
      EXPECT_LT((a.normal - b.normal).norm(), 1e-6) << j << " " << z;
      const Projection fa = best(at(phi - delta), false), fb = best(at(phi + delta), false);
      EXPECT_GT((fa.normal - fb.normal).norm(), 0.01) << j << " " << z;
    }
}

/// A point 0.03 off a curved face along its normal field (at xi = (0.1, -0.3) on a quad4, (0.3,
/// 0.2) on a tri6), the field's normal there, and the point's projection along the field.
struct FieldPoint {
  Vec3 y, n;
  Projection projection;
};
FieldPoint point_off_face(const Face& f) {
  Vec3 x, n;
  const Eigen::Vector2d xi =
      f.type == ElementType::quad4 ? Eigen::Vector2d(0.1, -0.3) : Eigen::Vector2d(0.3, 0.2);
  field_at(f, xi, x, n);
  const Vec3 y = x + 0.03 * n;
  return {y, n, project_along_normals(y, f)};
}

TEST(NarrowPhase, NormalFieldGapVariesExactlyAlongTheNormal) {
  // Moving the contactor by h n changes g by h, and moving face node a by h n changes it by
  // -N_a h: the variation of y_s = x(xi) + g n(xi) at fixed nodal normals is
  // [b_1, b_2, n] (dxi, dg) = dy_s - sum_a N_a dy_a (b_alpha = x_{,alpha} + g n_{,alpha}), so
  // dg = q . (dy_s - sum_a N_a dy_a) with q . b_alpha = 0 and q . n = 1 exactly. gap_gradient's
  // coefficients c_b n give those values along n (and leave out q's tangential part). Central
  // differences, h = 1e-6: truncation O(h^2 |d2g|) ~ 1e-12, rounding 1e-16 / h ~ 1e-10: 1e-8.
  for (const Face& f : curved_faces_with_normals()) {
    const FieldPoint at = point_off_face(f);
    const Vec3 &y = at.y, &n = at.n;
    const Projection& p = at.projection;
    ASSERT_EQ(p.status, ProjectionStatus::inside);
    const GapGradient G = gap_gradient(p);
    const double h = 1e-6;
    const double fd_s =
        (project_along_normals(y + h * n, f).gap - project_along_normals(y - h * n, f).gap) /
        (2 * h);
    EXPECT_NEAR(fd_s, G.coeff[0] * G.normal.dot(n), 1e-8);
    for (int a = 0; a < f.nodes; ++a) {
      Face fp = f, fm = f;
      fp.y.col(a) += h * n;
      fm.y.col(a) -= h * n;
      const double fd =
          (project_along_normals(y, fp).gap - project_along_normals(y, fm).gap) / (2 * h);
      EXPECT_NEAR(fd, G.coeff[static_cast<std::size_t>(a) + 1] * G.normal.dot(n), 1e-8) << a;
    }
  }
}

TEST(NarrowPhase, NormalFieldNormalRateMatchesFiniteDifferencesAndTheBoresCurvature) {
  // Projection::normal_rate = dn/dy_s at fixed faces, from the projection's Jacobian. Against
  // central differences of the projected normal in each direction (h = 1e-6: truncation
  // O(h^2 |d2n|) ~ 1e-12, rounding 1e-16 / h ~ 1e-10: 1e-8), on the curved quad4 and tri6 faces.
  for (const Face& f : curved_faces_with_normals()) {
    const FieldPoint at = point_off_face(f);
    const Vec3& y = at.y;
    const Projection& p = at.projection;
    ASSERT_EQ(p.status, ProjectionStatus::inside);
    const double h = 1e-6;
    for (int d = 0; d < 3; ++d) {
      const Vec3 e = Vec3::Unit(d);
      const Vec3 fd = (project_along_normals(y + h * e, f).normal -
                       project_along_normals(y - h * e, f).normal) /
                      (2 * h);
      EXPECT_LT((fd - p.normal_rate.col(d)).norm(), 1e-8) << d;
    }
  }
  // On the 16-around MITC4 bore (R = 1.11, nodal normals radial), a point at a face's middle
  // angle, radius r: the interpolated normals over the flat face, nbar(s) = -cos(a) e_r - (s / w)
  // sin(a) e_theta (a = pi / 16, w = R sin a, s along the chord), turn by dn/ds = -e_theta / (R
  // cos a) while the field line's point moves by dy/ds = 1 - g / (R cos a) along e_theta, so
  // dn/dy = -e_theta e_theta^T / (R cos a - g) = -e_theta e_theta^T / r: the cylinder's own rate
  // at the point's radius; radially and axially the normal does not turn. 1e-10 (the projection
  // converged to 1e-13 in xi).
  const int n = 16;
  const double r = 1.095;
  const mesh::ShellMesh m = straight_tube(1.22, 0.22, 10.0, n, 10, ElementType::quad4);
  const ContactSurface bore(m, SurfaceSide::inner);
  const Face f = bore.face(static_cast<std::size_t>(4 * n + 3));
  const double phi = 3.5 * 2.0 * kPi / n;
  const Vec3 er(std::cos(phi), std::sin(phi), 0.0), et(-std::sin(phi), std::cos(phi), 0.0);
  const Projection p = project_along_normals(r * er + Vec3(0.0, 0.0, 4.5), f);
  ASSERT_EQ(p.status, ProjectionStatus::inside);
  const Eigen::Matrix3d expected = -et * et.transpose() / r;
  EXPECT_LT((p.normal_rate - expected).norm(), 1e-10) << p.normal_rate;
}

// The distance from y to a tri6 face by sampling the parametric triangle (an oracle independent of
// Newton): a 200 x 200 grid, then four zooms to +-2 cells of the best sample, 40 x 40 each. The
// final spacing 1/200 (4/40)^4 = 5e-7 in xi (~5e-7 mm on these faces) bounds the sampling error by
// |dx|^2 / (2 d) ~ 1e-11 mm at d ~ 0.015: far below the 1e-9 tolerance used with it.
double sampled_distance(const Vec3& y, const Face& f) {
  auto dist = [&](double a, double b) {
    if (a < 0.0 || b < 0.0 || a + b > 1.0) return std::numeric_limits<double>::infinity();
    return (y - f.combine(shape_values(f.type, Eigen::Vector2d(a, b)).N)).norm();
  };
  double best = std::numeric_limits<double>::infinity(), ba = 0.0, bb = 0.0;
  const int n0 = 200;
  for (int i = 0; i <= n0; ++i)
    for (int j = 0; i + j <= n0; ++j)
      if (const double d = dist(double(i) / n0, double(j) / n0); d < best) {
        best = d;
        ba = double(i) / n0;
        bb = double(j) / n0;
      }
  double h = 1.0 / n0;
  for (int level = 0; level < 4; ++level) {
    const double ca = ba, cb = bb, step = 4.0 * h / 40.0;
    for (int i = -20; i <= 20; ++i)
      for (int j = -20; j <= 20; ++j)
        if (const double d = dist(ca + i * step, cb + j * step); d < best) {
          best = d;
          ba = ca + i * step;
          bb = cb + j * step;
        }
    h = step;
  }
  return best;
}

TEST(NarrowPhase, CurvedTri6MatchesSampledDistanceAndCylinder) {
  // MITC6 mesh of the same bore, 16 cells around (mid-side nodes on the exact cylinder): a
  // quadratic face. Oracles: (i) the sampled distance (tolerance 1e-9: the sampling's error above,
  // with a margin; Newton's minimum can only be below a sample); (ii) the exact-cylinder gap R - r,
  // which the quadratic face approximates to its interpolation error, O(R h^3) with h = pi/16
  // (measured <= 5e-5 here; asserted < 1e-3, twenty times below the MITC4 sagitta of 0.0213).
  const int n = 16;
  const double R = 1.11, r = 1.095;
  const mesh::ShellMesh m = straight_tube(1.22, 0.22, 10.0, n, 10, ElementType::tri6);
  const ContactSurface bore(m, SurfaceSide::inner);
  const ProjectionOptions opt;
  int checked = 0;
  for (double phi : {0.1, 0.7, 1.3}) {
    const Vec3 y(r * std::cos(phi), r * std::sin(phi), 4.3);
    // Find the face that holds the point (all faces: a small mesh).
    for (std::size_t f = 0; f < bore.faces(); ++f) {
      const Projection p = project_point(y, bore.face(f), opt);
      if (p.status != ProjectionStatus::inside || p.distance > 0.1) continue;
      ++checked;
      EXPECT_GT(p.gap, 0.0);
      const double sampled = sampled_distance(y, bore.face(f));
      EXPECT_NEAR(p.distance, sampled, 1e-9);
      EXPECT_LE(p.distance, sampled + 1e-15);
      std::printf("tri6 bore, phi %.1f: gap %.9f, R - r - gap %.3e\n", phi, p.gap, R - r - p.gap);
      EXPECT_NEAR(p.gap, R - r, 1e-3) << "phi " << phi;
      EXPECT_NEAR(std::abs(p.gap), p.distance, 1e-14);  // converged: r is along n
      expect_frame(p);
    }
  }
  EXPECT_GE(checked, 3);
}

/// The contactor point and the face with coordinate d of point b (0: the contactor, 1 .. nodes:
/// the face's nodes) moved by +h and by -h.
struct Perturbed {
  Vec3 yp, ym;
  Face fp, fm;
};
Perturbed perturbed(const Vec3& ys, const Face& face, int b, int d, double h) {
  Perturbed q{ys, ys, face, face};
  if (b == 0) {
    q.yp[d] += h;
    q.ym[d] -= h;
  } else {
    q.fp.y(d, b - 1) += h;
    q.fm.y(d, b - 1) -= h;
  }
  return q;
}

// Central differences of the gap (re-projected on the same face) with respect to every coordinate
// of y_s and the face nodes, against gap_gradient. h = 1e-6 on O(1) coordinates: truncation
// O(h^2 g''') ~ 1e-12, round-off ~ 1e-16 / 1e-6 = 1e-10, so rel 1e-6 in the gradient's norm is
// safe.
void check_gap_gradient_fd(const Vec3& ys, const Face& face, bool boundary = false) {
  auto project = [&](const Vec3& y, const Face& f) {
    return boundary ? project_to_boundary(y, f) : project_point(y, f);
  };
  const ProjectionStatus expected =
      boundary ? ProjectionStatus::boundary : ProjectionStatus::inside;
  const Projection p = project(ys, face);
  ASSERT_EQ(p.status, expected);
  const GapGradient G = gap_gradient(p);
  ASSERT_EQ(G.count, 1 + face.nodes);
  const double h = 1e-6;
  double err = 0.0, norm = 0.0;
  for (int b = 0; b < G.count; ++b)
    for (int d = 0; d < 3; ++d) {
      const Perturbed q = perturbed(ys, face, b, d, h);
      const Projection pp = project(q.yp, q.fp), pm = project(q.ym, q.fm);
      ASSERT_EQ(pp.status, expected);
      ASSERT_EQ(pm.status, expected);
      const double fd = (pp.gap - pm.gap) / (2.0 * h);
      err += std::pow(fd - G.d_position(b)[d], 2);
      norm += std::pow(G.d_position(b)[d], 2);
    }
  EXPECT_LT(std::sqrt(err), 1e-6 * std::sqrt(norm));
}

/// A warped (non-planar) bilinear quad and a curved tri6 (mid-side nodes lifted off the plane),
/// each with a contactor point open (g > 0) and one penetrating (g < 0): check(point, face).
template <class Check>
void on_curved_faces(Check check) {
  const Plane P;
  Face q = flat_quad(P, 1.0);
  q.y.col(2) += 0.25 * P.n;
  q.y.col(0) -= 0.1 * P.n;
  Face t = flat_tri6(P);
  t.sign = -1.0;
  t.y.col(3) += 0.2 * P.n;
  t.y.col(4) += 0.15 * P.n;
  t.y.col(5) -= 0.1 * P.n;
  for (double h : {0.3, -0.05}) {
    check(P.at(0.8, 0.5) + h * P.n, q);
    check(P.at(0.7, 0.6) + h * P.n, t);
  }
}

TEST(NarrowPhase, GapLinearizationMatchesFiniteDifferences) {
  on_curved_faces([](const Vec3& ys, const Face& f) { check_gap_gradient_fd(ys, f); });
}

// The projection's first variation and the gap's second (gap_second_variation) against central
// differences of project_point on the same warped quad and curved tri6, open and penetrating:
// dxi/dy, dn/dy from re-projected xi and n, and the gap Hessian from the re-projected gap
// gradient c_b n. h = 1e-6 on O(1) coordinates: truncation O(h^2) ~ 1e-12 of the third
// derivatives, round-off ~ 1e-16 / h = 1e-10 against entries of O(1): asserted 1e-6 relative in
// the 2-norm over all entries. The Hessian's asymmetry (it is a second derivative): 1e-12.
void check_second_variation_fd(const Vec3& ys, const Face& face) {
  const Projection p = project_point(ys, face);
  ASSERT_EQ(p.status, ProjectionStatus::inside);
  const GapSecondVariation v = gap_second_variation(p, face);
  ASSERT_TRUE(v.valid);
  const double h = 1e-6;
  double err_xi = 0, ref_xi = 0, err_n = 0, ref_n = 0, err_h = 0, ref_h = 0;
  for (int b = 0; b < v.count; ++b)
    for (int d = 0; d < 3; ++d) {
      const Perturbed q = perturbed(ys, face, b, d, h);
      const Projection pp = project_point(q.yp, q.fp), pm = project_point(q.ym, q.fm);
      ASSERT_EQ(pp.status, ProjectionStatus::inside);
      ASSERT_EQ(pm.status, ProjectionStatus::inside);
      const int col = 3 * b + d;
      const Eigen::Vector2d fd_xi = (pp.xi - pm.xi) / (2 * h);
      const Vec3 fd_n = (pp.normal - pm.normal) / (2 * h);
      err_xi += (fd_xi - v.dxi.col(col)).squaredNorm();
      ref_xi += v.dxi.col(col).squaredNorm();
      err_n += (fd_n - v.dnormal.col(col)).squaredNorm();
      ref_n += v.dnormal.col(col).squaredNorm();
      const GapGradient gp = gap_gradient(pp), gm = gap_gradient(pm);
      for (int c = 0; c < v.count; ++c) {
        const Vec3 fd = (gp.d_position(c) - gm.d_position(c)) / (2 * h);
        const Vec3 an = v.hessian.block<3, 1>(3 * c, col);
        err_h += (fd - an).squaredNorm();
        ref_h += an.squaredNorm();
      }
    }
  const int m = 3 * v.count;
  const double asym =
      (v.hessian.topLeftCorner(m, m) - v.hessian.topLeftCorner(m, m).transpose()).norm();
  std::printf("  g %+.2f: dxi rel %.1e, dn rel %.1e, Hessian rel %.1e, asymmetry %.1e\n", p.gap,
              std::sqrt(err_xi / ref_xi), std::sqrt(err_n / ref_n), std::sqrt(err_h / ref_h),
              asym / v.hessian.norm());
  EXPECT_LT(std::sqrt(err_xi / ref_xi), 1e-6);
  EXPECT_LT(std::sqrt(err_n / ref_n), 1e-6);
  EXPECT_LT(std::sqrt(err_h / ref_h), 1e-6);
  EXPECT_LT(asym, 1e-12 * v.hessian.norm());
}

TEST(NarrowPhase, ProjectionAndGapSecondVariationMatchFiniteDifferences) {
  on_curved_faces(check_second_variation_fd);
}

TEST(NarrowPhase, GapLinearizationThroughSurfaces) {
  // End to end: nested straight MITC6 tubes, the inner one shifted 0.01 toward +x; the gap of an
  // inner node near phi = 0 on its bore face, differentiated with respect to the mid-surface
  // positions x_b and directors V_b of the contactor node and the face's nodes (y = x + sigma t/2
  // V): dg/dx_b = c_b n, dg/dV_b = c_b (sigma_b t_b / 2) n. Same FD step and tolerance as above.
  mesh::ShellMesh outer = straight_tube(1.22, 0.22, 10.0, 12, 10, ElementType::tri6);
  mesh::ShellMesh inner = straight_tube(0.875, 0.44, 10.0, 12, 10, ElementType::tri6);
  for (std::size_t i = 0; i < inner.nodes(); ++i) inner.x(i, 0) += 0.01;
  TubePairSurfaces s(outer, inner, false);
  const BroadPhase bp(s.inner_outside, s.outer_bore, {0.05, 0.0});
  const std::vector<NodeContact> nc =
      closest_faces(s.inner_outside, s.outer_bore, bp.candidate_pairs(), kFaceted);
  // The node at phi = pi/12 (jj = 1) on station 9 (s = 4.5 mm): the centre of an outer cell, on
  // its diagonal; the 0.01 shift moves its foot 0.0024 rad off the diagonal, into one triangle.
  const int node = 9 * 24 + 1;
  const NodeContact* c = nullptr;
  for (const NodeContact& x : nc)
    if (x.node == node) c = &x;
  ASSERT_NE(c, nullptr);
  ASSERT_TRUE(c->found());
  const GapGradient G = gap_gradient(c->projection);
  const auto f = static_cast<std::size_t>(c->face);
  // (mesh, node, surface, coefficient) of each term of dg.
  struct Term {
    mesh::ShellMesh* m;
    std::size_t node;
    const ContactSurface* surf;
    double c;
  };
  std::vector<Term> terms{{&inner, static_cast<std::size_t>(node), &s.inner_outside, G.coeff[0]}};
  for (int a = 0; a < 6; ++a)
    terms.push_back({&outer, static_cast<std::size_t>(s.outer_bore.face_node(f, a)), &s.outer_bore,
                     G.coeff[static_cast<std::size_t>(a) + 1]});
  auto gap = [&]() {
    s.outer_bore.update(outer.x, outer.director);
    s.inner_outside.update(inner.x, inner.director);
    const Projection p =
        project_point(s.inner_outside.point(static_cast<std::size_t>(node)), s.outer_bore.face(f));
    EXPECT_EQ(p.status, ProjectionStatus::inside);
    return p.gap;
  };
  const double h = 1e-6;
  double err = 0.0, norm = 0.0;
  for (const Term& t : terms)
    for (int which = 0; which < 2; ++which)  // 0: x, 1: V
      for (std::size_t d = 0; d < 3; ++d) {
        double& v = which == 0 ? t.m->x(t.node, d) : t.m->director(t.node, d);
        const double v0 = v;
        v = v0 + h;
        const double gp = gap();
        v = v0 - h;
        const double gm = gap();
        v = v0;
        const double fd = (gp - gm) / (2.0 * h);
        const double exact = t.c * G.normal[static_cast<Eigen::Index>(d)] *
                             (which == 0 ? 1.0 : t.surf->offset(t.node));
        err += (fd - exact) * (fd - exact);
        norm += exact * exact;
      }
  EXPECT_LT(std::sqrt(err), 1e-6 * std::sqrt(norm));
}

TEST(NarrowPhase, OutsideTheFaceIsFlagged) {
  // Square [0,2]^2 in the plane (affine: xi_1 = a - 1): a point over a = 2.5 projects to xi_1
  // = 1.5, outside by 0.5; the foot and gap are those of the extended plane (reported for
  // diagnosis).
  const Plane P;
  Face f;
  f.type = ElementType::quad4;
  f.y.col(0) = P.at(0, 0);
  f.y.col(1) = P.at(2, 0);
  f.y.col(2) = P.at(2, 2);
  f.y.col(3) = P.at(0, 0 + 2);
  const Projection p = project_point(P.at(2.5, 1.0) + 0.1 * P.n, f);
  EXPECT_EQ(p.status, ProjectionStatus::outside);
  EXPECT_NEAR(p.xi[0], 1.5, 1e-13);
  EXPECT_NEAR(p.outside_by, 0.5, 1e-13);
  EXPECT_NEAR(p.gap, 0.1, 1e-13);
  // Far away (10 face widths), Newton leaves the face and stops: still `outside`, never `inside`.
  EXPECT_EQ(project_point(P.at(25.0, -30.0), f).status, ProjectionStatus::outside);
  // Triangle: a point beyond the hypotenuse.
  const Projection t = project_point(P.at(1.8, 1.5), flat_tri6(P));
  EXPECT_EQ(t.status, ProjectionStatus::outside);
  EXPECT_GT(t.outside_by, 0.1);
}

TEST(NarrowPhase, BoundaryProjectionForConvexEdgesAndCorners) {
  // The unit square in z = 0 (normal +z). A point over the edge x = 1 (beyond it by 0.3, 0.2 up)
  // projects outside; its closest boundary point is (1, 0.5, 0), g = +sqrt(0.3^2 + 0.2^2), n along
  // r. Past the corner (1, 1): the corner itself. Below the face (z < 0): g < 0. With the edge
  // flagged free (the surface ends there): `outside`. Exact geometry: 1e-13.
  Face f;
  f.type = ElementType::quad4;
  f.y.col(0) = Vec3(0, 0, 0);
  f.y.col(1) = Vec3(1, 0, 0);
  f.y.col(2) = Vec3(1, 1, 0);
  f.y.col(3) = Vec3(0, 1, 0);
  const Vec3 y(1.3, 0.5, 0.2);
  EXPECT_EQ(project_point(y, f).status, ProjectionStatus::outside);
  const Projection b = project_to_boundary(y, f);
  ASSERT_EQ(b.status, ProjectionStatus::boundary);
  EXPECT_LT((b.point - Vec3(1, 0.5, 0)).norm(), 1e-13);
  EXPECT_NEAR(b.gap, std::sqrt(0.13), 1e-13);
  EXPECT_LT((b.normal - Vec3(0.3, 0, 0.2) / std::sqrt(0.13)).norm(), 1e-13);
  expect_frame(b);
  const Projection c = project_to_boundary(Vec3(1.2, 1.3, 0.1), f);
  EXPECT_LT((c.point - Vec3(1, 1, 0)).norm(), 1e-13);
  EXPECT_NEAR(project_to_boundary(Vec3(1.3, 0.5, -0.2), f).gap, -std::sqrt(0.13), 1e-13);
  Face g = f;
  g.free_edge[1] = true;  // x = 1
  EXPECT_EQ(project_to_boundary(y, g).status, ProjectionStatus::outside);
  EXPECT_EQ(project_to_boundary(Vec3(1.2, 1.3, 0.1), g).status, ProjectionStatus::outside);
  g.free_edge[1] = false;
  g.free_edge[3] = true;  // x = 0: not where the point is
  EXPECT_EQ(project_to_boundary(y, g).status, ProjectionStatus::boundary);
  // The linearisation holds at edge points (and corners) too: same FD check as inside.
  check_gap_gradient_fd(y, f, true);
  check_gap_gradient_fd(Vec3(1.2, 1.3, 0.1), f, true);
  const Plane P;
  Face t = flat_tri6(P);
  t.y.col(4) += 0.1 * P.n;  // a curved hypotenuse: Newton along a quadratic edge
  check_gap_gradient_fd(P.at(1.8, 1.5) + 0.05 * P.n, t, true);
}

TEST(NarrowPhase, CurvedRobotPairEveryOverlapNodeFindsAFace) {
  // Robot C, MITC4 16 x 120, the inner tube's arc coinciding with the outer's (clearance 0.015):
  // the inner nodes sit exactly at the bore's vertices. On the bend's inner side the bore is convex
  // toward the contactor along the tube, so many nodes fall in the dead zone of every face and
  // need project_to_boundary (the vertex: g = R - r exactly) by the closest point; along the
  // normal field every node projects inside a face. Every node strictly inside the
  // overlap must find a face, with g between the chord value (R - r) cos(pi/16) = 0.01471 and R - r
  // = 0.015 (up to the bend's effect on the faces, O(r / 93) of g: bounds 0.0145 and 0.015 + 1e-9).
  mesh::TubeMeshSpec so, si;
  so.mid_radius = 1.22;
  so.thickness = 0.22;
  so.segments = {{SegmentKind::curved, 150.0, 93.0}};
  so.n_axial = {120};
  so.n_circ = 16;
  si = so;
  si.mid_radius = 0.875;
  si.thickness = 0.44;
  si.segments = {{SegmentKind::straight, 18.0, 0.0}, {SegmentKind::curved, 150.0, 93.0}};
  si.n_axial = {15, 120};
  const mesh::ShellMesh outer = mesh::build_tube_mesh(so);
  mesh::ShellMesh inner = mesh::build_tube_mesh(si);
  for (std::size_t i = 0; i < inner.nodes(); ++i) inner.x(i, 2) -= 18.0;
  TubePairSurfaces s(outer, inner, false);
  const BroadPhase bp(s.inner_outside, s.outer_bore, {0.05, 0.01});
  for (const bool field : {false, true}) {
    ProjectionOptions o;
    o.normal_field = field;
    const std::vector<NodeContact> nc =
        closest_faces(s.inner_outside, s.outer_bore, bp.candidate_pairs(), o);
    int overlap = 0, inside = 0, boundary = 0;
    for (const NodeContact& c : nc) {
      const double arc = inner.arc_length(static_cast<std::size_t>(c.node));
      if (arc < 18.0 + 1e-9 || arc > 168.0 - 1e-9) continue;  // the outer tube's end rings
      ++overlap;
      ASSERT_TRUE(c.found()) << "node " << c.node;
      inside += c.projection.status == ProjectionStatus::inside;
      boundary += c.projection.status == ProjectionStatus::boundary;
      if (field) {
        // Each inner node lies on a bore node's director (same arc length and angle, coaxial
        // tori): the field's gap is R - r exactly (round-off of coordinates up to 150 mm).
        EXPECT_NEAR(c.projection.gap, 0.015, 1e-10) << c.node;
      } else {
        EXPECT_GE(c.projection.gap, 0.0145) << c.node;
        EXPECT_LE(c.projection.gap, 0.015 + 1e-9) << c.node;
      }
    }
    std::printf(
        "robot C MITC4 16x120, %s: %d overlap nodes, %d inside a face, %d at an edge/corner\n",
        field ? "normal field" : "closest point", overlap, inside, boundary);
    EXPECT_EQ(overlap, 16 * 119);
    EXPECT_GT(inside, 0);
    // The closest point needs the edges and corners of the dead zones; the field has none.
    if (field)
      EXPECT_EQ(boundary, 0);
    else
      EXPECT_GT(boundary, 0);
  }
}

TEST(NarrowPhase, NodeBeyondTheOuterTubesEndProjectsOutsideEveryFace) {
  // The inner tube runs 5 mm further and is shifted so that its rings fall 0.03 mm past the outer
  // tube's rings: the ring just past the outer tube's end (z = 10.03) is within the search radius
  // of the last row's face boxes, but projects outside every face (found() false); the nodes along
  // the overlap all find a face.
  const mesh::ShellMesh outer = straight_tube(1.22, 0.22, 10.0, 16, 10, ElementType::quad4);
  mesh::ShellMesh inner = straight_tube(0.875, 0.44, 15.0, 16, 15, ElementType::quad4);
  for (std::size_t i = 0; i < inner.nodes(); ++i) inner.x(i, 2) += 0.03;
  TubePairSurfaces s(outer, inner, false);
  const BroadPhase bp(s.inner_outside, s.outer_bore, {0.05, 0.0});
  for (const bool field : {false, true}) {
    ProjectionOptions o;
    o.normal_field = field;
    o.free_edge_band = 0.02;  // the fringe ends before the ring 0.03 mm past the edge
    const std::vector<NodeContact> nc =
        closest_faces(s.inner_outside, s.outer_bore, bp.candidate_pairs(), o);
    int beyond = 0, along = 0;
    for (const NodeContact& c : nc) {
      const double z = s.inner_outside.point(static_cast<std::size_t>(c.node))[2];
      if (z > 10.0) {
        ++beyond;
        EXPECT_FALSE(c.found()) << "node " << c.node;
        EXPECT_EQ(c.projection.status, ProjectionStatus::outside);
        EXPECT_GT(c.candidates, 0);
      } else {
        ++along;
        EXPECT_TRUE(c.found()) << "node " << c.node;
        // Nodes at the bore's node angles: g = (R - r) cos(pi/16) by the closest point, as in the
        // faceted-cylinder test; R - r along the field (the node's director).
        EXPECT_NEAR(c.projection.gap, field ? 0.015 : 0.015 * std::cos(kPi / 16), 1e-12);
      }
    }
    EXPECT_EQ(beyond, 16);      // exactly the ring at z = 10.03
    EXPECT_EQ(along, 16 * 10);  // rings z = 0.03 .. 9.03
  }
  // With a fringe of 0.05 mm the ring 0.03 mm past the end keeps contact points, of weight
  // 3 t^2 - 2 t^3 at t = 1 - 0.03 / 0.05 (its nodes' feet on the faces' extension are 0.03 mm
  // beyond the end ring along the axis: exact for the straight faces).
  // On MITC6 too, where half of the end row's triangles meet the end ring at a corner only: such
  // a face can be nearer by outside_by than the face whose free edge the node has crossed, but it
  // is no fringe; the fringe face must still be found.
  ProjectionOptions o;
  o.free_edge_band = 0.05;
  const mesh::ShellMesh outer6 = straight_tube(1.22, 0.22, 10.0, 8, 4, ElementType::tri6);
  mesh::ShellMesh inner6 = straight_tube(0.875, 0.44, 15.0, 8, 6, ElementType::tri6);
  for (std::size_t i = 0; i < inner6.nodes(); ++i) inner6.x(i, 2) += 0.03;
  TubePairSurfaces s6(outer6, inner6, false);
  const BroadPhase bp6(s6.inner_outside, s6.outer_bore, {0.05, 0.0});
  for (const auto& [surfaces, broad] : {std::pair{&s, &bp}, std::pair{&s6, &bp6}}) {
    int fringe = 0;
    for (const NodeContact& c : closest_faces(surfaces->inner_outside, surfaces->outer_bore,
                                              broad->candidate_pairs(), o)) {
      if (surfaces->inner_outside.point(static_cast<std::size_t>(c.node))[2] <= 10.0) continue;
      ++fringe;
      EXPECT_TRUE(c.found()) << c.node;
      EXPECT_EQ(c.projection.status, ProjectionStatus::fringe) << c.node;
      EXPECT_NEAR(c.projection.taper, 0.4 * 0.4 * (3 - 2 * 0.4), 1e-9) << c.node;
      EXPECT_NEAR(c.projection.gap, 0.015, 1e-12) << c.node;
    }
    EXPECT_EQ(fringe, 16);  // the ring past the end: 16 around (quad4), 8 corners + 8 mid-sides
  }
}

TEST(NarrowPhase, DegenerateFacesAreReported) {
  // All nodes on one line: no tangent plane anywhere.
  Face q;
  q.type = ElementType::quad4;
  for (int a = 0; a < 4; ++a) q.y.col(a) = Vec3(a, 2.0 * a, 0.5);
  EXPECT_EQ(project_point(Vec3(0, 0, 1), q).status, ProjectionStatus::degenerate);
  Face t;
  t.type = ElementType::tri6;
  t.nodes = 6;
  for (int a = 0; a < 6; ++a) t.y.col(a) = Vec3(0.3 * a, 0.0, 0.0);
  EXPECT_EQ(project_point(Vec3(0, 1, 0), t).status, ProjectionStatus::degenerate);
  // A collapsed quad (two pairs of coincident nodes): zero tangent along xi_1.
  Face c;
  c.type = ElementType::quad4;
  c.y.col(0) = c.y.col(1) = Vec3(0, 0, 0);
  c.y.col(2) = c.y.col(3) = Vec3(0, 1, 0);
  EXPECT_EQ(project_point(Vec3(0.2, 0.5, 0.3), c).status, ProjectionStatus::degenerate);
}

TEST(NarrowPhase, ShapeFunctionsPartitionUnityAndDerivatives) {
  // sum N = 1, sum dN = 0 (rigid translations), and derivatives against central differences
  // (h = 1e-6, polynomial of degree 2: truncation 0 for d1/d2 of the quadratic; tolerance 1e-9).
  for (ElementType type : {ElementType::quad4, ElementType::tri6}) {
    const Eigen::Vector2d xi(0.23, 0.41), e1(1e-6, 0.0), e2(0.0, 1e-6);
    const ShapeValues s = shape_values(type, xi), p1 = shape_values(type, xi + e1),
                      m1 = shape_values(type, xi - e1), p2 = shape_values(type, xi + e2),
                      m2 = shape_values(type, xi - e2);
    double sum = 0.0, s1 = 0.0, s2 = 0.0;
    for (std::size_t a = 0; a < static_cast<std::size_t>(s.nodes); ++a) {
      sum += s.N[a];
      s1 += s.d1[a];
      s2 += s.d2[a];
      EXPECT_NEAR(s.d1[a], (p1.N[a] - m1.N[a]) / 2e-6, 1e-9);
      EXPECT_NEAR(s.d2[a], (p2.N[a] - m2.N[a]) / 2e-6, 1e-9);
      EXPECT_NEAR(s.d11[a], (p1.d1[a] - m1.d1[a]) / 2e-6, 1e-8);
      EXPECT_NEAR(s.d12[a], (p2.d1[a] - m2.d1[a]) / 2e-6, 1e-8);
      EXPECT_NEAR(s.d22[a], (p2.d2[a] - m2.d2[a]) / 2e-6, 1e-8);
    }
    EXPECT_NEAR(sum, 1.0, 1e-15);
    EXPECT_NEAR(s1, 0.0, 1e-14);
    EXPECT_NEAR(s2, 0.0, 1e-14);
  }
}

}  // namespace
}  // namespace ctrfe::contact
