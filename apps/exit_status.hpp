// SPDX-License-Identifier: MIT
#pragma once
/// @file exit_status.hpp
/// The exit-code convention of every `ctrfe` subcommand (README, `ctrfe --help`), and how an error
/// maps onto it. Each command throws; main() prints the one message (and, with --json, one JSON
/// error object as the last line of standard output) and exits with the status.
///
///   0    success (results NaN-free and complete)
///   1    a model or solver failure (Newton did not converge, a NaN in a result, a check failed)
///   2    bad input: the scene file, a --set override, a command-line option, an input file or an
///        output path ctrfe refuses to write
///   3    an I/O failure while writing (disk full, permissions, the output claimed by another run)
///   130  interrupted by SIGINT, 143 by SIGTERM (128 + the signal, as shells report it); a shell
///        run leaves its checkpoint for --resume

#include <stdexcept>
#include <string>

namespace ctrfe::app {

enum ExitStatus : int {
  exit_success = 0,
  exit_model_failure = 1,
  exit_bad_input = 2,
  exit_io_failure = 3,
  exit_interrupted = 128,  ///< + the signal number
};

/// A command line ctrfe cannot act on (bad option combination, unknown subcommand): exit 2.
class UsageError : public std::runtime_error {
 public:
  UsageError(std::string key, const std::string& message)
      : std::runtime_error((key.empty() ? std::string() : key + ": ") + message),
        key_(std::move(key)) {}
  const std::string& key() const { return key_; }

 private:
  std::string key_;
};

/// A run that failed for a reason of the model or the solver: exit 1.
class ModelFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A run stopped by SIGINT or SIGTERM after it ended cleanly: exit 128 + signal.
class Interrupted : public std::runtime_error {
 public:
  Interrupted(int signal, const std::string& message)
      : std::runtime_error(message), signal_(signal) {}
  int signal() const { return signal_; }

 private:
  int signal_;
};

/// What main() reports of an error: the exit status, a kind word for scripts ("scene", "usage",
/// "path", "input", "io", "model", "interrupted"), and the file and key where known.
struct ErrorReport {
  int status = exit_model_failure;
  std::string kind = "model";
  std::string message;
  std::string file;
  std::string key;
};

/// Classifies the exception in flight (call inside a catch block).
ErrorReport report_current_exception();

/// {"error": message, "kind": kind, "exit": status, "file": file|null, "key": key|null}
std::string json_error(const ErrorReport& report);

}  // namespace ctrfe::app
