// SPDX-License-Identifier: MIT
#pragma once
/// @file candidate_pair.hpp
/// What the broad phase hands the narrow phase: a contactor node and a target face that may touch.

#include <compare>

namespace ctrfe::contact {

/// A contactor node and a target face (indices into their ContactSurfaces).
struct CandidatePair {
  int node = 0;
  int face = 0;
  friend auto operator<=>(const CandidatePair&, const CandidatePair&) = default;
};

}  // namespace ctrfe::contact
