// SPDX-License-Identifier: MIT
#pragma once
/// @file contact_cases.hpp
/// Verification cases of tube-tube contact (contact/, docs/contact.md;
/// cases/contact.cpp): two nested tubes, one pre-curved, settling to beam theory's
/// stiffness-weighted curvature without penetration; and the FCL broad phase against the
/// brute-force search on robot C's meshes; contact in the dynamics (damping, friction, a
/// collision). Each is documented at its definition.

#include <vector>

#include "apps/verification/verification.hpp"

namespace ctrfe::verification {

std::vector<Row> tube_pair_curvature(const CaseInput& in);
std::vector<Row> contact_broad_phase(const CaseInput& in);
std::vector<Row> contact_dynamics(const CaseInput& in);

}  // namespace ctrfe::verification
