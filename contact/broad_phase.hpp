// SPDX-License-Identifier: MIT
#pragma once
/// @file broad_phase.hpp
/// Broad phase of tube-tube contact: which (contactor node, target face) pairs are close enough to
/// be worth a closest-point projection.
///
/// Candidate definition (the same for the FCL search and the brute-force reference):
///   (node i, face f) is a candidate  <=>  dist(y_i, B_f) <= r_s,
/// with y_i the contactor's surface node, r_s the search radius, and B_f the face's bounding box
/// (face_bounds(): the box of its Bezier control net, so it contains the whole curved face)
/// inflated by the face margin m on every side. The margin covers the motion of a face within
/// one step; r_s is the distance at which a node starts being watched.
///
/// FCL (0.7) is used as a broad phase only: one small object per contactor node (a sphere of radius
/// r_s) in one fcl::DynamicAABBTreeCollisionManager, one box per target face (B_f) in another, and
/// the two-manager collide() callback tests each AABB-overlapping (sphere, box) pair with the exact
/// predicate above. As the meshes move, update() moves and resizes the objects and refits the
/// trees (manager update(), no rebuild). A whole-mesh BVHModel is the wrong tool: it reports only
/// intersecting triangles, and a nested tube always lies inside the outer one's bounding volume
/// (fcl issues 491, 492).
///
/// The FCL objects are padded by a relative 1e-10 so that FCL's AABB test, done in its own
/// rounding, can only report a superset: the exact predicate then makes the two searches agree
/// pair for pair.

#include <compare>
#include <cstddef>
#include <memory>
#include <vector>

#include "contact/candidate_pair.hpp"
#include "contact/contact_surface.hpp"

namespace ctrfe::contact {

struct BroadPhaseOptions {
  double search_radius = 0.0;  ///< r_s [mm], >= 0
  double face_margin = 0.0;    ///< m [mm], >= 0
};

/// The exact candidate predicate: squared distance from p to the box [lo - m, hi + m] <= r_s^2.
bool is_candidate(const Eigen::Vector3d& p, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                  const BroadPhaseOptions& options);

/// FCL dynamic-AABB-tree broad phase between a contactor surface's nodes and a target surface's
/// faces. The surfaces must outlive it; it reads their current points at construction and at
/// every update().
class BroadPhase {
 public:
  /// Registers one sphere per contactor node and one box per target face and finds the
  /// candidates at the surfaces' current geometry.
  /// @throws std::invalid_argument for a negative radius or margin
  BroadPhase(const ContactSurface& contactor, const ContactSurface& target,
             BroadPhaseOptions options);
  ~BroadPhase();
  BroadPhase(const BroadPhase&) = delete;
  BroadPhase& operator=(const BroadPhase&) = delete;

  /// Moves every sphere to its node, resizes and moves every face box, refits both trees
  /// (DynamicAABBTreeCollisionManager::update) and collects the candidates.
  void update();

  /// The candidates of the last update, sorted by (node, face), no duplicates.
  const std::vector<CandidatePair>& candidate_pairs() const;
  /// How many AABB-overlapping (sphere, box) pairs FCL reported in the last update (the exact
  /// predicate kept candidate_pairs().size() of them).
  std::size_t fcl_overlaps() const;
  const BroadPhaseOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Brute-force reference: every (node, face) pair of the two surfaces tested with is_candidate,
/// O(nodes x faces). Sorted by (node, face).
std::vector<CandidatePair> brute_force_candidates(const ContactSurface& contactor,
                                                  const ContactSurface& target,
                                                  const BroadPhaseOptions& options);

}  // namespace ctrfe::contact
