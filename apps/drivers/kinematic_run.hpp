// SPDX-License-Identifier: MIT
#pragma once
/// @file kinematic_run.hpp
/// Fidelity `kinematic` end to end: a Scene in, a RunResult out. The CW sweep (from -> to) and the
/// CCW sweep (to -> from) are traced independently, in parallel (one per thread): each starts from
/// the untwisted state at its first input (for a sweep over whole turns that is the state the other
/// sweep ends in, so together they are the loop from -> to -> from). Then the tip pose of every
/// state and a set of backbone curves (every 45 deg of input, and both sides of each snap).

#include <functional>

#include "core/model/run_result.hpp"
#include "core/model/scene.hpp"

namespace ctrfe::drivers {

/// Runs the scene's actuation sweeps. Throws std::invalid_argument for scenes the model cannot take
/// and std::runtime_error, naming the input, when a branch cannot be followed. `cancelled`, when
/// set, is polled before every continuation step; true stops the run with SweepCancelled
/// (core/kinematic/branch_tracer.hpp).
RunResult run_kinematic(const Scene& scene, const std::function<bool()>& cancelled = {});

}  // namespace ctrfe::drivers
