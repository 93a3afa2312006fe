// SPDX-License-Identifier: MIT
#pragma once
/// @file commands.hpp
/// The `ctrfe` subcommands. Each returns the process exit code of a success (or of a verification
/// check that failed: 1) and throws on every failure; main() maps the error onto the exit-code
/// convention of apps/exit_status.hpp (0 success, 1 model or solver failure, 2 bad input, 3 I/O
/// failure, 128 + signal when interrupted).

#include <memory>
#include <string>
#include <vector>

#include "io/safe_output.hpp"
#include "io/scene_loader.hpp"

namespace ctrfe::app {

struct RunOptions {
  std::string scene_path;
  std::string fidelity;  ///< "" keeps the scene's
  std::string out;       ///< "" keeps the scene's output.file
  std::vector<Override> overrides;
  int threads = 1;
  bool json = false;
  bool profile = false;
  bool plot = true;
  /// Shell runs: go on from the checkpoint beside the results file.
  bool resume = false;
  /// Shell runs: wall seconds between checkpoints (0: none).
  double checkpoint_every_s = 30.0;
  /// --checkpoint-every was given (refused for kinematic runs, which keep no checkpoint).
  bool checkpoint_every_requested = false;
  /// Shell runs: stop after this many steps with a checkpoint (< 0: run to the end).
  long stop_after_steps = -1;
};

int run_command(const RunOptions& options);

struct VerifyOptions {
  std::string directory;  ///< "" -> scenes/verification (here, else the source tree's)
  std::string filter;     ///< substring of a scene's file stem or case id; "" runs all
  std::vector<Override> overrides;
  int threads = 1;
  bool json = false;  ///< one JSON object per row instead of the table
  bool list = false;  ///< list the suite's cases instead of running scenes
};

/// `ctrfe verify`: 0 when every check passes, 1 when one fails, 2 on bad input.
int verify_command(const VerifyOptions& options);
/// Runs the given verification scenes (the common part of `verify` and `run` on such a scene).
int run_verification_scenes(const std::vector<std::string>& files, const VerifyOptions& options);
int validate_command(const std::string& scene_path, const std::vector<Override>& overrides);
/// Renders the twist-curve PNG of a results file; "" -> beside it with extension .png; a folder ->
/// into it, named after the results file.
int plot_command(const std::string& results_path, const std::string& png_path);

/// Runs the plotter script and writes the PNG it renders through the safe writer
/// (io/safe_output.hpp). Throws Interrupted when a signal stopped the plotter, OutputWriteError
/// when it failed otherwise, OutputPathError or OutputWriteError when the PNG cannot be written.
void render_plot(const std::string& results_path, const std::string& png_path);

/// Claims `path` for this process (OutputLock) and says on stderr which stale temporary files of
/// a killed run the claim removed.
std::unique_ptr<OutputLock> claim_output(const std::string& path);

}  // namespace ctrfe::app
