// SPDX-License-Identifier: MIT
// Broad phase: the FCL dynamic-AABB-tree search against the brute-force reference (the same
// candidate predicate, every (node, face) pair tested), on nested tube pairs of the paper's
// dimensions, straight and curved, MITC4 and MITC6 meshes, one and both roles, before and after
// rigid motions and a deformation applied through ContactSurface::update + BroadPhase::update.
// The oracle is set equality of the sorted pair lists (tolerance 0: both apply one predicate to the
// same doubles; FCL's own AABB test is padded so that it can only over-report).

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <vector>

#include "contact/broad_phase.hpp"
#include "contact/contact_surface.hpp"
#include "core/mesh/tube_mesh.hpp"

namespace ctrfe::contact {
namespace {

using mesh::ElementType;

// The paper's tubes (sec. 4): inner d = 2.19, t = 0.44 (mid radius 0.875, outer surface 1.095);
// outer d = 2.66, t = 0.22 (mid radius 1.22, bore 1.11): a radial clearance of 0.015 mm.
mesh::ShellMesh tube(double mid_radius, double wall, std::vector<Segment> segments,
                     std::vector<int> n_axial, int n_circ, ElementType type) {
  mesh::TubeMeshSpec spec;
  spec.mid_radius = mid_radius;
  spec.thickness = wall;
  spec.segments = std::move(segments);
  spec.n_axial = std::move(n_axial);
  spec.n_circ = n_circ;
  spec.type = type;
  return mesh::build_tube_mesh(spec);
}

struct Pair {
  mesh::ShellMesh outer, inner;
};

Pair straight_pair(ElementType type, int n_circ, int n_axial) {
  return {tube(1.22, 0.22, {{SegmentKind::straight, 150.0, 0.0}}, {n_axial}, n_circ, type),
          tube(0.875, 0.44, {{SegmentKind::straight, 150.0, 0.0}}, {n_axial}, n_circ, type)};
}

// Robot C: the outer tube is one arc (150 mm on radius 93); the inner tube is 18 mm straight then
// the same arc, moved back 18 mm along z so that both arcs coincide (concentric along the arc).
Pair curved_pair(ElementType type, int n_circ, int n_axial) {
  Pair p{tube(1.22, 0.22, {{SegmentKind::curved, 150.0, 93.0}}, {n_axial}, n_circ, type),
         tube(0.875, 0.44, {{SegmentKind::straight, 18.0, 0.0}, {SegmentKind::curved, 150.0, 93.0}},
              {n_axial / 8, n_axial}, n_circ, type)};
  for (std::size_t i = 0; i < p.inner.nodes(); ++i) p.inner.x(i, 2) -= 18.0;
  return p;
}

void expect_same_pairs(const BroadPhase& fcl, const ContactSurface& c, const ContactSurface& t) {
  const std::vector<CandidatePair> brute = brute_force_candidates(c, t, fcl.options());
  ASSERT_FALSE(brute.empty()) << "the configuration should have candidates";
  EXPECT_EQ(fcl.candidate_pairs().size(), brute.size());
  EXPECT_TRUE(fcl.candidate_pairs() == brute);
  EXPECT_GE(fcl.fcl_overlaps(), brute.size());  // FCL's AABB test over-reports, never misses
}

// Checks every role of the pair, then moves the inner tube (a rigid rotation about a tilted axis
// through the base, an axial slide and a lateral shift toward the wall) and squeezes the outer
// one, and checks again after update() (no rebuild).
void check_pair(Pair p, bool symmetric, const BroadPhaseOptions& opt) {
  TubePairSurfaces s(p.outer, p.inner, symmetric);
  std::vector<std::unique_ptr<BroadPhase>> bp;
  for (const ContactRole& r : s.roles()) {
    bp.push_back(std::make_unique<BroadPhase>(*r.contactor, *r.target, opt));
    expect_same_pairs(*bp.back(), *r.contactor, *r.target);
  }
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.03, Eigen::Vector3d(0.1, 0.2, 1.0).normalized()).toRotationMatrix();
  mesh::move_rigidly(p.inner, R, Eigen::Vector3d(0.012, -0.004, 0.3));
  for (std::size_t i = 0; i < p.outer.nodes(); ++i) p.outer.x(i, 0) *= 0.995;  // an ovalisation
  s.outer_bore.update(p.outer.x, p.outer.director);
  s.inner_outside.update(p.inner.x, p.inner.director);
  std::size_t k = 0;
  for (const ContactRole& r : s.roles()) {
    bp[k]->update();
    expect_same_pairs(*bp[k], *r.contactor, *r.target);
    ++k;
  }
}

// A search radius above the clearance (0.015) plus the faceting sagitta of 16 quads around (0.021)
// so that every inner node sees the wall; a face margin for the motion of a step.
constexpr BroadPhaseOptions kOptions{0.05, 0.01};

TEST(BroadPhase, StraightQuad4MatchesBruteForce) {
  check_pair(straight_pair(ElementType::quad4, 16, 120), false, kOptions);
}
TEST(BroadPhase, StraightTri6SymmetricMatchesBruteForce) {
  check_pair(straight_pair(ElementType::tri6, 12, 40), true, kOptions);
}
TEST(BroadPhase, CurvedQuad4SymmetricMatchesBruteForce) {
  check_pair(curved_pair(ElementType::quad4, 16, 120), true, kOptions);
}
TEST(BroadPhase, CurvedTri6MatchesBruteForce) {
  check_pair(curved_pair(ElementType::tri6, 16, 48), false, kOptions);
}
TEST(BroadPhase, ZeroRadiusAndLargeRadius) {
  // r_s = m = 0 keeps the nodes inside a face's box (a bore chord's box reaches in past the
  // inner tube's outer surface, so there are some); r_s = 3 mm, above the tube's diameter, makes
  // each inner node see at least the whole ring of faces of an adjacent row (8 here).
  Pair p = straight_pair(ElementType::quad4, 8, 20);
  TubePairSurfaces s(p.outer, p.inner, false);
  for (const BroadPhaseOptions opt : {BroadPhaseOptions{0.0, 0.0}, BroadPhaseOptions{3.0, 0.0}}) {
    BroadPhase bp(s.inner_outside, s.outer_bore, opt);
    EXPECT_TRUE(bp.candidate_pairs() == brute_force_candidates(s.inner_outside, s.outer_bore, opt));
  }
  BroadPhase big(s.inner_outside, s.outer_bore, {3.0, 0.0});
  EXPECT_GE(big.candidate_pairs().size(), 8 * s.inner_outside.nodes());
}

TEST(BroadPhase, CandidatePredicate) {
  // Box [0,1]^3, margin 0.1, radius 0.2: a point 0.3 beyond a face is in, 0.31 is out; at a corner
  // the distance is Euclidean (0.25 along each of two axes beyond the margin box: 0.354 > 0.2).
  const Eigen::Vector3d lo(0, 0, 0), hi(1, 1, 1);
  const BroadPhaseOptions o{0.2, 0.1};
  EXPECT_TRUE(is_candidate({0.5, 0.5, 1.29}, lo, hi, o));
  EXPECT_FALSE(is_candidate({0.5, 0.5, 1.31}, lo, hi, o));
  EXPECT_FALSE(is_candidate({1.25, 1.25, 0.5}, lo, hi, o));
  EXPECT_TRUE(is_candidate({1.2, 1.2, 0.5}, lo, hi, o));
  EXPECT_THROW(
      BroadPhase(ContactSurface(straight_pair(ElementType::quad4, 4, 2).inner, SurfaceSide::outer),
                 ContactSurface(straight_pair(ElementType::quad4, 4, 2).outer, SurfaceSide::inner),
                 {-1.0, 0.0}),
      std::invalid_argument);
}

}  // namespace
}  // namespace ctrfe::contact
