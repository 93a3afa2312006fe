// SPDX-License-Identifier: MIT
#pragma once
/// @file shell_run.hpp
/// The shell fidelity of `ctrfe run` (docs/scenes.md, [shell]): a scene's tube meshed as MITC4 or
/// MITC6 shells (core/mesh/tube_mesh.hpp), its base ring clamped and turned about the base tangent
/// through the actuation sweep at a constant rate (CW from_deg -> to_deg, then CCW back, as the
/// scene's directions ask), in time by the implicit dynamics of core/dynamics, the distal end free.
///
/// What it reports, in the RunResult every fidelity fills:
/// - sweeps: per direction and accepted step, the input alpha_m (the base's angle) and alpha_L,
///   the distal cross-section's angle about the base tangent (unwrapped, from the same start), the
///   distal ring's centroid and the section's frame (quaternion); one tube, so
///   tube_tip_angle_deg is alpha_L;
/// - time_series: time, step, input, alpha_L, the lag alpha_m - alpha_L, kinetic and strain
///   energy, Newton and Krylov iterations and step cuts per step;
/// - backbones: the ring centroids (the centreline) every backbone_every_deg of input, for
///   ParaView (io/xdmf_writer.hpp).
///
/// One tube per scene: the tubes of a robot interact through contact (contact/), which this
/// driver does not set up. A free tube turned slowly turns almost rigidly: alpha_L follows
/// alpha_m with a lag set by its rotary inertia and torsional stiffness, which is what the run
/// measures (perf/tube_turn.cpp is the same run as a benchmark, with the time split).

#include <Eigen/Core>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/model/run_result.hpp"
#include "core/model/scene.hpp"
#include "kernels/shell/shell_system.hpp"

namespace ctrfe::drivers {

/// A run that cannot go on: a step failed after max_cuts halvings. The message is the
/// integrator's diagnosis (scheme, time, step, Newton history).
class ShellRunError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What a progress callback sees after each accepted step.
struct ShellProgress {
  long step = 0;               ///< accepted steps so far
  long nominal_steps = 0;      ///< steps of the whole run at the nominal step size
  double time = 0.0;           ///< [s]
  double end_time = 0.0;       ///< [s]
  double alpha_m_deg = 0.0;    ///< input
  double alpha_L_deg = 0.0;    ///< distal angle
  int newton_iterations = 0;   ///< this step
  long krylov_iterations = 0;  ///< this step
  int cuts = 0;                ///< this step
  std::string cut_reason;      ///< why the last failed attempt failed (cuts > 0)
  double elapsed_s = 0.0;      ///< wall time so far
};

/// What a shell run needs to go on from an accepted step. The time schemes are one-step methods:
/// the configuration and the rates v, a at t_n determine the rest, so a resumed run repeats the
/// uninterrupted one (to the bit, when no step was cut before the checkpoint: the adaptive step
/// size restarts at nominal). With it, the results gathered so far.
struct ShellCheckpoint {
  std::string scene_text;  ///< the resolved scene: a run resumes only its own checkpoint
  double time = 0.0;
  std::size_t leg = 0;  ///< the sweep being run (index into RunResult::sweeps)
  long steps = 0;       ///< accepted steps so far
  double unwrapped = 0.0, last_backbone = 0.0;
  kernels::ShellSystem::State state;
  std::vector<double> velocity, acceleration;
  RunResult partial;
};

/// How a shell run reports and where it starts.
struct ShellRunControl {
  /// After every accepted step.
  std::function<void(const ShellProgress&)> progress;
  /// Every checkpoint_every_s of wall time (after the step that passes it), and never after the
  /// last step (the run's results then replace it).
  std::function<void(const ShellCheckpoint&)> checkpoint;
  double checkpoint_every_s = 30.0;
  /// Go on from here instead of the start (its scene_text must be the scene's).
  const ShellCheckpoint* resume = nullptr;
  /// Stop after this many accepted steps (counted from the run's start, resumed or not), with a
  /// checkpoint there, and return the partial results; *stopped is then set. < 0: run to the end.
  long stop_after_steps = -1;
  bool* stopped = nullptr;
  /// Polled after every accepted step: true stops the run there as stop_after_steps does (with a
  /// checkpoint, *stopped set), unless the run is complete (a signal handler's flag).
  std::function<bool()> cancelled;
};

/// Runs the shell fidelity of `scene` (fidelity shell, one tube). Throws std::invalid_argument
/// for a scene it cannot run (more than one tube: robot_run.hpp runs two) or a checkpoint of
/// another scene, ShellRunError when a step fails for good.
RunResult run_shell(const Scene& scene, const ShellRunControl& control = {});

}  // namespace ctrfe::drivers
