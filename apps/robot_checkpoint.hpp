// SPDX-License-Identifier: MIT
#pragma once
/// @file robot_checkpoint.hpp
/// A robot run's checkpoint as a file (`ctrfe run` of a two-tube scene at the shell fidelity
/// writes it every --checkpoint-every seconds and where it stops early, `--resume` goes on from
/// it; beside the results as shell_checkpoint.hpp's checkpoint_path says): the partial results,
/// readable and plottable like any results file, plus the actuation's state in
/// io/results_writer.hpp's /checkpoint group: both shells' configurations, the rates, the
/// contact's multipliers and the accepted steps' angles, torque and input work.

#include <string>

#include "apps/drivers/robot_run.hpp"

namespace ctrfe::app {

/// Writes `c` atomically (throws std::runtime_error naming the path).
void save_robot_checkpoint(const std::string& path, const drivers::RobotCheckpoint& c);

/// Reads a checkpoint written by save_robot_checkpoint (throws std::runtime_error naming the
/// path and what is missing or inconsistent).
drivers::RobotCheckpoint load_robot_checkpoint(const std::string& path);

}  // namespace ctrfe::app
