// SPDX-License-Identifier: MIT
/// @file plot_command.cpp
/// `ctrfe plot` and the plot of `ctrfe run`: runs apps/plot_twist.py with Debian's python3 (the one
/// that has matplotlib and h5py), reads the PNG it renders on its standard output and writes it
/// through the one safe writer (io/safe_output.hpp), so the plotter opens no file for writing.

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "apps/commands.hpp"
#include "apps/exit_status.hpp"
#include "apps/interrupt.hpp"
#include "io/input_file.hpp"
#include "io/results_writer.hpp"
#include "io/safe_output.hpp"

extern char** environ;

namespace ctrfe::app {

namespace {

/// A plot is a few hundred kilobytes; a plotter that writes more than this is broken.
constexpr std::size_t k_max_png_bytes = std::size_t(64) << 20;

/// The script beside the executable (build tree), else in the source tree.
std::string plot_script() {
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto beside = exe.parent_path() / "plot_twist.py";
    if (std::filesystem::exists(beside)) return beside.string();
  }
  return CTRFE_PLOT_SCRIPT_SOURCE;
}

/// Runs the plotter on `results_path`; its standard output (the PNG) is returned, its standard
/// error goes to ours. Throws OutputWriteError naming `png_path` when it fails.
std::string run_plotter(const std::string& results_path, const std::string& png_path) {
  const std::string python = CTRFE_PYTHON, script = plot_script();
  std::vector<std::string> args{python, script, results_path};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  int pipe_fd[2];
  if (::pipe2(pipe_fd, O_CLOEXEC) != 0)
    throw OutputWriteError(png_path,
                           std::string("cannot start the plotter (") + std::strerror(errno) + ")");
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipe_fd[1], STDOUT_FILENO);
  pid_t pid = 0;
  // posix_spawn, not system(): no shell, so paths need no quoting.
  const int spawned = posix_spawn(&pid, python.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(pipe_fd[1]);
  if (spawned != 0) {
    ::close(pipe_fd[0]);
    throw OutputWriteError(
        png_path, "cannot start the plotter " + python + " (" + std::strerror(spawned) + ")");
  }
  std::string png;
  char buffer[65536];
  bool too_large = false;
  while (true) {
    const ssize_t n = ::read(pipe_fd[0], buffer, sizeof buffer);
    if (n == 0) break;
    if (n < 0) {
      if (errno == EINTR) continue;
      break;
    }
    if (png.size() + std::size_t(n) > k_max_png_bytes) {
      too_large = true;
      ::kill(pid, SIGKILL);
      break;
    }
    png.append(buffer, std::size_t(n));
  }
  ::close(pipe_fd[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (too_large)
    throw OutputWriteError(
        png_path, "the plotter wrote more than " + std::to_string(k_max_png_bytes) + " bytes");
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw OutputWriteError(png_path,
                           "the plotter " + script + " failed (" +
                               (WIFEXITED(status) ? "exit " + std::to_string(WEXITSTATUS(status))
                                                  : "signal " + std::to_string(WTERMSIG(status))) +
                               "); the plot was not written");
  static const std::string signature("\x89PNG\r\n\x1a\n", 8);
  if (png.compare(0, signature.size(), signature) != 0)
    throw OutputWriteError(png_path, "the plotter's output is not a PNG; the plot was not written");
  return png;
}

}  // namespace

void render_plot(const std::string& results_path, const std::string& png_path) {
  std::cout.flush();
  std::fflush(stdout);
  std::string png;
  try {
    png = run_plotter(results_path, png_path);
  } catch (const OutputWriteError&) {
    // Ctrl-C reaches the plotter too: then the failure is the interrupt's.
    throw_if_interrupted(("the plot " + png_path + " was not written").c_str());
    throw;
  }
  write_file_atomically(png_path, png);
}

std::unique_ptr<OutputLock> claim_output(const std::string& path) {
  auto claim = std::make_unique<OutputLock>(path);
  for (const std::string& stale : claim->removed())
    std::fprintf(stderr, "removed %s, left by a run that was killed while writing %s\n",
                 stale.c_str(), path.c_str());
  return claim;
}

int plot_command(const std::string& results_path, const std::string& png_path) {
  // The C++ reader first: it refuses what is not a results file of this format_version, with
  // the reason, before the plotter is started.
  try {
    (void)read_results(results_path);
  } catch (const InputFileError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputFileError(results_path, e.what());
  }
  namespace fs = std::filesystem;
  std::string target = png_path;
  if (target.empty()) {
    target = fs::path(results_path).replace_extension(".png").string();
  } else if (fs::is_directory(target)) {
    target =
        (fs::path(target) / fs::path(results_path).filename().replace_extension(".png")).string();
  }
  check_output_path(target, png_path.empty() ? "plot" : "-o", PathOrigin::command_line);
  const auto claim = claim_output(target);
  install_interrupt_handlers();
  render_plot(results_path, target);
  throw_if_interrupted(("the plot " + target + " was written").c_str());
  std::printf("plot: %s\n", target.c_str());
  return exit_success;
}

}  // namespace ctrfe::app
