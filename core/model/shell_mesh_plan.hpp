// SPDX-License-Identifier: MIT
#pragma once
/// @file shell_mesh_plan.hpp
/// What the shell fidelity meshes (docs/scenes.md, [shell]): each tube's mesh spec from the
/// scene's [shell] options, the element and node counts, and, for nested tubes, the clearance
/// between each tube and the next one inside it against the faceting of the outer one's bore.
///
/// Mesh presets, chosen by the one key `shell.mesh` (element, n_circ and element_length stay
/// overridable; "custom" takes them as given). All are MITC6: its mid-side nodes lie on the
/// exact surface, so its faces stray from the bore's circle by a small part of what a 4-node
/// face's chord does (mesh/faceting.hpp): robot C's 0.015 mm clearance (bore radius 1.11 mm) is
/// resolved from 7 around with MITC6 (8 around: 0.0008 mm) and from 61 around with MITC4. The
/// rule: the bore's faceting sag is at most a tenth of the clearance (kSagPerClearance), so that
/// the gap a contactor node sees where it faces the middle of a bore face is within 10 % of the
/// true one. Robot C's counts (outer 150 mm; inner 18 + 150 mm, the segments meshed apart):
///   coarse  mitc6,  8 around, 5 mm along    480 + 544 elements, 2,080 nodes, 10,400 DOF
///   medium  mitc6, 12 around, 3.5 mm along  1,032 + 1,176 elements, 4,464 nodes, 22,320 DOF
///   paper   mitc6, 17 around, 2.5 mm along  2,040 + 2,312 elements, 8,772 nodes, 43,860 DOF;
///           the paper's ADINA model has 1,912 + 2,386 MITC6 elements and 51,984 DOF (8,664
///           nodes at 6 DOF per node): the structured mesher's closest at one element size.

#include <string>
#include <vector>

#include "core/mesh/tube_mesh.hpp"
#include "core/model/scene.hpp"

namespace ctrfe {

struct ShellMeshPreset {
  const char* name;
  const char* element;  ///< "mitc4" | "mitc6"
  int n_circ;
  double element_length;  ///< [mm]
};
/// coarse, medium, paper, in that order.
const std::vector<ShellMeshPreset>& shell_mesh_presets();
/// The preset of that name, or nullptr ("custom" and unknown names).
const ShellMeshPreset* find_shell_mesh_preset(const std::string& name);

/// The bore's faceting sag may be at most this fraction of the clearance.
constexpr double kSagPerClearance = 0.1;

/// A tube's mesh: mid-surface radius (OD - wall) / 2, n_circ around, each segment cut into
/// ceil(length / element_length) elements along.
mesh::TubeMeshSpec tube_mesh_spec(const Tube& tube, const ShellOptions& options);

struct TubeMeshCounts {
  std::string tube;
  long elements = 0, nodes = 0;
};
/// A tube and the next one inside it.
struct TubeInterface {
  std::string outer, inner;
  double clearance = 0.0;  ///< outer's ID / 2 - inner's OD / 2 [mm]
  double bore_sag = 0.0;   ///< the outer tube's bore faces inside its circle, at most [mm]
};
struct ShellMeshPlan {
  std::vector<TubeMeshCounts> tubes;
  long elements = 0, nodes = 0, dofs = 0;  ///< all tubes; 5 DOFs per node
  std::vector<TubeInterface> interfaces;
};
ShellMeshPlan plan_shell_mesh(const Scene& scene);

/// The fewest elements around with which `element` keeps the bore sag of a bore of radius rho
/// within kSagPerClearance times `clearance` (> 0).
int resolving_n_circ(const std::string& element, double rho, double clearance);

}  // namespace ctrfe
