// SPDX-License-Identifier: MIT
#pragma once
/// @file faceting.hpp
/// How far a tube mesh's faces stray from the circle its nodes lie on. The mesher (tube_mesh.hpp)
/// puts every node, mid-side nodes included, on the exact surface; between the nodes a 4-node
/// face is flat and a 6-node face quadratic, so the discrete wall lies inside the circle by up
/// to the faceting's sag. For contact between nested tubes that sag is taken off the clearance
/// where a contactor node faces the middle of a bore face: a mesh resolves a clearance only when
/// the sag is a small part of it (docs/scenes.md, [shell] mesh presets).

#include "core/mesh/tube_mesh.hpp"

namespace ctrfe::mesh {

/// The largest radial distances between a cell's circumferential edge and the circle of radius
/// rho through its nodes, n_circ cells around: inside (toward the axis) and outside.
/// quad4: the chord, rho (1 - cos(pi / n_circ)) inside, 0 outside. tri6: the quadratic through
/// the corners and the mid-side node (at the half angle), sampled at 4096 points along the edge.
/// (The diagonal edges of a tri6 cell span the same angle, its faces' interiors lie between;
/// tests/contact/test_contact_surface.cpp checks the bound over the faces.)
struct FacetingDeviation {
  double inward = 0.0;   ///< [length of rho]
  double outward = 0.0;  ///< [length of rho]
};
FacetingDeviation faceting_deviation(ElementType type, int n_circ, double rho);

}  // namespace ctrfe::mesh
