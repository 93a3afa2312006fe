// SPDX-License-Identifier: MIT
#pragma once
/// @file shell_checkpoint.hpp
/// A shell run's checkpoint as a file (`ctrfe run` writes it every --checkpoint-every seconds,
/// `ctrfe run --resume` goes on from it): the partial results, readable and plottable like any
/// results file, plus the state of io/results_writer.hpp's /checkpoint group.

#include <string>

#include "apps/drivers/shell_run.hpp"

namespace ctrfe::app {

/// Where the checkpoint of a run writing `results` goes: "<results stem>.checkpoint.h5".
std::string checkpoint_path(const std::string& results);

/// Writes `c` atomically (throws std::runtime_error naming the path).
void save_shell_checkpoint(const std::string& path, const drivers::ShellCheckpoint& c);

/// Reads a checkpoint written by save_shell_checkpoint (throws std::runtime_error naming the
/// path and what is missing).
drivers::ShellCheckpoint load_shell_checkpoint(const std::string& path);

}  // namespace ctrfe::app
