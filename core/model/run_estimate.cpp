// SPDX-License-Identifier: MIT
#include "core/model/run_estimate.hpp"

#include <algorithm>
#include <cmath>

#include "core/model/shell_mesh_plan.hpp"

namespace ctrfe {

namespace {

constexpr double kKinematicBytesPerState = 400.0;
constexpr double kKinematicBackboneSpacingDeg = 45.0;  // apps/drivers/kinematic_run.cpp
/// The process itself: code, libraries, the scene, the HDF5 library's buffers.
constexpr double kProcessBytes = 32.0 * 1024.0 * 1024.0;
/// Per shell node: the tangent's blocks, the element data, the Krylov and integrator vectors, plus
/// a part that grows with the nodes around (the rod coarse space's ring operators). Fitted as an
/// upper bound to the peak RSS of the tube turn (MITC4 16 and 64 around: 19.6 and 37 KB per node,
/// MITC6 32 and 128 nodes around: 24.5 and 62 KB; docs/scenes.md, [limits]).
constexpr double kShellBytesPerNode = 16.0 * 1024.0;
constexpr double kShellBytesPerNodePerAround = 512.0;
constexpr double kShellDofsPerNode = 6.0;
constexpr double kBytesPerDouble = 8.0;
/// Per stored state: alpha_m, alpha_L, tip position (3) and quaternion (4) and the time-series
/// columns (11 at most), as doubles.
constexpr double kStoredDoublesPerState = 20.0;

double directions(const ActuationSweep& a) { return (a.cw ? 1.0 : 0.0) + (a.ccw ? 1.0 : 0.0); }

/// States per sweep: the output grid, its end, and two snaps (each adds the state it jumps to and
/// the fold's; robot C has one per sweep).
double grid_states(const ActuationSweep& a) {
  return std::floor((a.to_deg - a.from_deg) / a.step_deg) + 2.0 + 4.0;
}

RunEstimate kinematic(const Scene& scene) {
  const ActuationSweep& a = scene.actuation;
  RunEstimate e;
  e.states = directions(a) * grid_states(a);
  const double tubes = double(scene.tubes.size());
  const double backbones =
      directions(a) * ((a.to_deg - a.from_deg) / kKinematicBackboneSpacingDeg + 4.0);
  const double backbone_bytes = backbones * scene.kinematic.backbone_points * 3 * kBytesPerDouble;
  e.memory_bytes = kProcessBytes +
                   e.states * (kKinematicBytesPerState + 2 * tubes * kBytesPerDouble) +
                   2 * backbone_bytes;
  e.output_bytes = e.states * (kStoredDoublesPerState + tubes) * kBytesPerDouble + backbone_bytes;
  return e;
}

RunEstimate shell(const Scene& scene) {
  const ActuationSweep& a = scene.actuation;
  const ShellOptions& o = scene.shell;
  const bool quadratic = o.element == "mitc6";
  const double around = quadratic ? 2.0 * o.n_circ : double(o.n_circ);
  RunEstimate e;
  e.nodes = double(plan_shell_mesh(scene).nodes);  // all tubes
  const double stations = e.nodes / around;        // rings (quad4) or stations (tri6)
  e.states = directions(a) * grid_states(a);
  // A banded factor: each node's DOFs couple to two stations of DOFs on either side.
  const double factor_bytes = o.linear_solver == "direct" ? kShellDofsPerNode * 2.0 * around *
                                                                kShellDofsPerNode * kBytesPerDouble
                                                          : 0.0;
  e.memory_bytes = kProcessBytes + e.nodes * (kShellBytesPerNode +
                                              kShellBytesPerNodePerAround * around + factor_bytes);
  const double backbones = directions(a) * ((a.to_deg - a.from_deg) / o.backbone_every_deg + 2.0);
  const double backbone_bytes = backbones * stations * 3 * kBytesPerDouble;
  // The checkpoint: configuration, directors' frames, velocity and acceleration.
  const double checkpoint_bytes = e.nodes * 24.0 * kBytesPerDouble;
  const double results_bytes = e.states * kStoredDoublesPerState * kBytesPerDouble + backbone_bytes;
  e.output_bytes = 2.0 * results_bytes + checkpoint_bytes;
  // The run keeps its results in memory until it writes them.
  e.memory_bytes += 2.0 * results_bytes;
  return e;
}

}  // namespace

RunEstimate estimate_run(const Scene& scene) {
  return scene.fidelity == Fidelity::shell ? shell(scene) : kinematic(scene);
}

}  // namespace ctrfe
