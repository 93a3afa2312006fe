// SPDX-License-Identifier: MIT
// Contact surfaces: the offset y = x + sigma (t/2) V against the closed-form radii of a straight
// tube (bore R - t/2, outside r + t/2), the contact normals' directions (bore: toward the axis;
// outside: away from it), update() after a rigid motion, the roles of a tube pair, and the face
// bounds containing the whole (curved) face.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "contact/contact_surface.hpp"
#include "contact/face_shape.hpp"
#include "contact/narrow_phase.hpp"
#include "core/mesh/faceting.hpp"
#include "core/mesh/tube_mesh.hpp"

namespace ctrfe::contact {
namespace {

using mesh::ElementType;
using Vec3 = Eigen::Vector3d;

mesh::ShellMesh straight_tube(double mid_radius, double wall, int n_circ, ElementType type) {
  mesh::TubeMeshSpec spec;
  spec.mid_radius = mid_radius;
  spec.thickness = wall;
  spec.segments = {{SegmentKind::straight, 20.0, 0.0}};
  spec.n_axial = {8};
  spec.n_circ = n_circ;
  spec.type = type;
  return mesh::build_tube_mesh(spec);
}

double radius(const Vec3& p) { return std::hypot(p[0], p[1]); }

// The tributary areas tile the faceted surface: the offset nodes of a straight tube lie on a
// circle of radius rho = r -/+ t/2 at equal angles, so the quad4 faces are flat rectangles of the
// n-gon prism (area n 2 rho sin(pi / n) L) and the flat sub-triangles of the tri6 faces, whose
// mid-side nodes are on the exact cylinder, lie on the 2n-gon prism (2n 2 rho sin(pi / 2n) L).
// To round-off (1e-12: sums of a few hundred terms). Each quad4 node's share is a quarter of its
// faces' areas, so every interior node has the same area and an end-ring node half of it.
TEST(ContactSurface, TributaryAreasTileTheFacetedSurface) {
  constexpr double r = 1.22, t = 0.22, L = 20.0, pi = std::numbers::pi;
  for (ElementType type : {ElementType::quad4, ElementType::tri6}) {
    const int n = 12;
    const mesh::ShellMesh m = straight_tube(r, t, n, type);
    for (SurfaceSide side : {SurfaceSide::inner, SurfaceSide::outer}) {
      const ContactSurface s(m, side);
      const double rho = r + static_cast<int>(side) * t / 2;
      const int flats = type == ElementType::quad4 ? n : 2 * n;
      const double exact = flats * 2 * rho * std::sin(pi / flats) * L;
      EXPECT_NEAR(s.area(), exact, 1e-12 * exact);
      double sum = 0.0;
      for (std::size_t a = 0; a < s.nodes(); ++a) {
        EXPECT_GT(s.tributary_area(a), 0.0);
        sum += s.tributary_area(a);
      }
      EXPECT_NEAR(sum, exact, 1e-12 * exact);
      if (type == ElementType::quad4) {
        const double cell = 2 * rho * std::sin(pi / n) * (L / 8);
        EXPECT_NEAR(s.tributary_area(0), cell / 2, 1e-12 * cell);                   // base ring
        EXPECT_NEAR(s.tributary_area(std::size_t(4 * n + 3)), cell, 1e-12 * cell);  // interior
      }
    }
  }
}

// mesh::faceting_deviation against the faces themselves: every face of a straight tube's bore,
// evaluated by its own shape functions (face_shape.hpp) on a 41 x 41 grid of parametric points,
// lies no further inside the bore's circle than the stated deviation (plus 1e-12 round-off), and
// the grid finds a point within 1 % of it (the deepest point is on a parametric grid line for
// quad4: the edge midpoints; for tri6 near the edges' quarter points, which a 41-point grid
// passes within 1/80 of a side).
TEST(ContactSurface, FacesStayWithinTheFacetingDeviation) {
  constexpr double r = 1.22, t = 0.22;
  for (ElementType type : {ElementType::quad4, ElementType::tri6})
    for (const int n : {8, 17}) {
      const mesh::ShellMesh m = straight_tube(r, t, n, type);
      const ContactSurface s(m, SurfaceSide::inner);
      const double rho = r - t / 2;
      const mesh::FacetingDeviation d = mesh::faceting_deviation(type, n, rho);
      double deepest = 0.0, highest = 0.0;
      for (std::size_t f = 0; f < s.faces(); ++f)
        for (int i = 0; i <= 40; ++i)
          for (int k = 0; k <= 40; ++k) {
            Eigen::Vector2d xi = type == ElementType::quad4
                                     ? Eigen::Vector2d(-1 + i / 20.0, -1 + k / 20.0)
                                     : Eigen::Vector2d(i / 40.0, k / 40.0);
            if (type == ElementType::tri6 && i + k > 40) continue;
            const ShapeValues N = shape_values(type, xi);
            Vec3 y = Vec3::Zero();
            for (int a = 0; a < N.nodes; ++a) y += N.N[std::size_t(a)] * s.point(s.face_node(f, a));
            deepest = std::max(deepest, rho - radius(y));
            highest = std::max(highest, radius(y) - rho);
          }
      EXPECT_LE(deepest, d.inward + 1e-12) << n;
      EXPECT_GE(deepest, 0.99 * d.inward) << n;
      EXPECT_LE(highest, d.outward + 1e-12) << n;
    }
}

TEST(ContactSurface, OffsetRadiiAndNormals) {
  // The mesh nodes are on the exact cylinder of radius r with radial directors, so the offset nodes
  // are at r -/+ t/2 to round-off (1e-14 on O(1) radii).
  for (ElementType type : {ElementType::quad4, ElementType::tri6}) {
    const mesh::ShellMesh outer = straight_tube(1.22, 0.22, 12, type);
    const mesh::ShellMesh inner = straight_tube(0.875, 0.44, 12, type);
    const TubePairSurfaces s(outer, inner, true);
    for (std::size_t i = 0; i < s.outer_bore.nodes(); ++i) {
      EXPECT_NEAR(radius(s.outer_bore.point(i)), 1.11, 1e-14);
      EXPECT_NEAR(s.outer_bore.offset(i), -0.11, 1e-16);
    }
    for (std::size_t i = 0; i < s.inner_outside.nodes(); ++i)
      EXPECT_NEAR(radius(s.inner_outside.point(i)), 1.095, 1e-14);
    // A point on the axis is on the open side of every bore face (g > 0, n toward the axis) and a
    // point outside the inner tube's outside surface is on its open side too.
    for (std::size_t f = 0; f < s.outer_bore.faces(); f += 7) {
      const Face face = s.outer_bore.face(f);
      const Vec3 c = face.y.col(0);
      const Projection p = project_point(Vec3(0.0, 0.0, c[2]), face);
      EXPECT_GT(p.gap, 1.0);
      EXPECT_LT(p.normal.dot(Vec3(c[0], c[1], 0.0)), 0.0);
      const Face fi = s.inner_outside.face(f);
      const Vec3 ci = fi.y.col(0);
      const Projection q = project_point(Vec3(2.0 * ci[0], 2.0 * ci[1], ci[2]), fi);
      EXPECT_GT(q.gap, 0.0);
      EXPECT_GT(q.normal.dot(Vec3(ci[0], ci[1], 0.0)), 0.0);
    }
    ASSERT_EQ(s.roles().size(), 2u);
    EXPECT_EQ(s.roles()[0].contactor, &s.inner_outside);
    EXPECT_EQ(s.roles()[0].target, &s.outer_bore);
    EXPECT_EQ(s.roles()[1].contactor, &s.outer_bore);
    EXPECT_EQ(TubePairSurfaces(outer, inner, false).roles().size(), 1u);
  }
}

TEST(ContactSurface, UpdateFollowsTheState) {
  // A rigid rotation and translation of (x, V): the surface nodes move rigidly (1e-14).
  mesh::ShellMesh m = straight_tube(0.875, 0.44, 8, ElementType::quad4);
  ContactSurface s(m, SurfaceSide::outer);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.4, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  const Vec3 t(0.5, -0.1, 2.0);
  std::vector<Vec3> before;
  for (std::size_t i = 0; i < s.nodes(); ++i) before.push_back(s.point(i));
  for (std::size_t i = 0; i < m.nodes(); ++i) {
    const Vec3 x = R * Vec3(m.x(i, 0), m.x(i, 1), m.x(i, 2)) + t;
    const Vec3 v = R * Vec3(m.director(i, 0), m.director(i, 1), m.director(i, 2));
    for (std::size_t d = 0; d < 3; ++d) {
      m.x(i, d) = x[static_cast<Eigen::Index>(d)];
      m.director(i, d) = v[static_cast<Eigen::Index>(d)];
    }
  }
  s.update(m.x, m.director);
  for (std::size_t i = 0; i < s.nodes(); ++i)
    EXPECT_LT((s.point(i) - (R * before[i] + t)).norm(), 1e-14);
  EXPECT_THROW(s.update(exec::View<double**>("short", 3, 3), m.director), std::invalid_argument);
}

TEST(ContactSurface, FaceBoundsContainTheWholeFace) {
  // The quadratic faces of a coarse MITC6 tube (5 cells around: strongly curved faces; with node
  // angles every 36 deg the circle's extremes at 90 and 270 deg fall between nodes, so some faces
  // bulge beyond their nodes' box) sampled on a 40 x 40 grid: every sample inside face_bounds
  // (exact containment; 1e-13 slack for the round-off of samples with coordinates up to 20 mm,
  // ~4e-15 per operation).
  const mesh::ShellMesh m = straight_tube(1.22, 0.22, 5, ElementType::tri6);
  const ContactSurface s(m, SurfaceSide::inner);
  int bulging = 0;
  for (std::size_t f = 0; f < s.faces(); ++f) {
    const Face face = s.face(f);
    Vec3 lo, hi, nlo = face.y.col(0), nhi = face.y.col(0);
    face_bounds(face, lo, hi);
    for (int a = 1; a < 6; ++a) {
      nlo = nlo.cwiseMin(Vec3(face.y.col(a)));
      nhi = nhi.cwiseMax(Vec3(face.y.col(a)));
    }
    bool outside_node_box = false;
    for (int i = 0; i <= 40; ++i)
      for (int j = 0; i + j <= 40; ++j) {
        const Vec3 p = face.combine(shape_values(face.type, Eigen::Vector2d(i / 40.0, j / 40.0)).N);
        EXPECT_TRUE(((p - lo).array() >= -1e-13).all() && ((hi - p).array() >= -1e-13).all());
        outside_node_box |=
            ((p - nlo).array() < -1e-12).any() || ((nhi - p).array() < -1e-12).any();
      }
    bulging += outside_node_box;
  }
  EXPECT_GT(bulging, 0);  // the nodes' own box would not do
}

TEST(ContactSurface, BadInput) {
  mesh::ShellMesh m = straight_tube(1.0, 0.2, 4, ElementType::quad4);
  m.thickness(3) = 0.0;
  EXPECT_THROW(ContactSurface(m, SurfaceSide::inner), std::invalid_argument);
}

}  // namespace
}  // namespace ctrfe::contact
