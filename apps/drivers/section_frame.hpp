// SPDX-License-Identifier: MIT
#pragma once
/// @file section_frame.hpp
/// A tube's cross-section as a frame: what the relative twist alpha(L) of DESIGN.md section 4 is
/// measured with at the shell fidelity.

#include <Eigen/Core>
#include <array>
#include <vector>

#include "kernels/shell/rod_coarse_space.hpp"
#include "kernels/shell/shell_system.hpp"

namespace ctrfe::drivers {

/// The frame (columns t, n, t x n) of a ring of shell nodes: t the ring plane's normal (Newell's
/// sum over the ring in its order, so the same ring gives the same orientation rule at every
/// state), n the direction from the ring's centroid to `marker`, made normal to t. Of the current
/// state, or of the reference if `reference`.
Eigen::Matrix3d section_frame(const kernels::ShellSystem& shell, const std::vector<int>& ring,
                              int marker, bool reference);

/// The centroid of ring `ring` (its nodes ring * nodes_per_ring onwards, build_tube_mesh's
/// numbering) in the current state.
Eigen::Vector3d ring_centre(const kernels::ShellSystem& shell, const kernels::TubeRings& rings,
                            std::size_t ring);

/// Every ring's centroid, base to tip: the tube's centreline as the backbones store it.
std::vector<std::array<double, 3>> ring_centres(const kernels::ShellSystem& shell,
                                                const kernels::TubeRings& rings);

}  // namespace ctrfe::drivers
