// SPDX-License-Identifier: MIT
#pragma once
/// @file robot_run.hpp
/// The shell fidelity of a two-tube scene (a robot): assembly by alignment-relaxation
/// (robot_assembly.hpp), then the actuation in time through the scene's sweep
/// (robot_actuation.hpp), as a RunResult: per sweep the sampled states (every accepted time
/// step), the snaps, the tip poses; the time series of energies, the motor's torque and work,
/// contact forces and iteration counts; the inner tube's centreline and both tubes' surfaces
/// (displacements from the assembled state) every shell.backbone_every_deg.

#include <functional>
#include <stdexcept>
#include <string>

#include "apps/drivers/robot_actuation.hpp"
#include "apps/drivers/shell_run.hpp"
#include "core/model/run_result.hpp"
#include "core/model/scene.hpp"

namespace ctrfe::drivers {

/// What a robot run needs to go on from an accepted step of its actuation (the assembly is
/// repeated on resume: it is deterministic and short beside the actuation), with the results
/// gathered so far.
struct RobotCheckpoint {
  std::string scene_text;  ///< the resolved scene: a run resumes only its own checkpoint
  ActuationResume actuation;
  double last_backbone = 0.0;  ///< the motor angle of the last stored centreline
  RunResult partial;
};

struct RobotRunControl {
  /// Called at the start of each phase ("straighten", "release", "actuate") with a line that
  /// says what it does, and after each load step of the release.
  std::function<void(const std::string&)> phase;
  /// After every accepted time step of the actuation (Krylov iterations: 0, a direct solve).
  std::function<void(const ShellProgress&)> progress;
  /// Polled after every load step of the release and every accepted time step: true ends the
  /// run. In the release, or without `checkpoint`, with RobotRunCancelled; in the actuation
  /// with a checkpoint there, as stop_after_steps does.
  std::function<bool()> cancelled;
  /// Every checkpoint_every_s of wall time in the actuation (after the step that passes it),
  /// and where the run stops early; never after the last step.
  std::function<void(const RobotCheckpoint&)> checkpoint;
  double checkpoint_every_s = 30.0;
  /// Go on from here instead of the assembled state (its scene_text must be the scene's).
  const RobotCheckpoint* resume = nullptr;
  /// Stop after this many accepted time steps (from the actuation's start, resumed or not),
  /// with a checkpoint there, and return the partial results; *stopped is then set. < 0: none.
  long stop_after_steps = -1;
  bool* stopped = nullptr;
};

/// The run ended before its end because control.cancelled said so; nothing of it is kept.
struct RobotRunCancelled : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Runs `scene` (two tubes, fidelity shell; the actuated tube the inner one, its base behind the
/// plate). Throws std::invalid_argument for a scene it cannot run (named), ShellRunError when the
/// assembly or a time step fails for good (with the diagnosis).
RunResult run_robot(const Scene& scene, const RobotRunControl& control = {});

}  // namespace ctrfe::drivers
