// SPDX-License-Identifier: MIT
#pragma once
/// @file input_file.hpp
/// Files ctrfe reads (scene files, results and checkpoints): only regular files, so that a FIFO
/// cannot hang a run and a device cannot feed it without end, and only up to a size limit.

#include <cstddef>
#include <stdexcept>
#include <string>

namespace ctrfe {

/// An input that is not a readable regular file of acceptable size. The message names the path.
class InputFileError : public std::runtime_error {
 public:
  InputFileError(std::string path, const std::string& why)
      : std::runtime_error(path + ": " + why), path_(std::move(path)) {}
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

/// Throws InputFileError unless `path` (links followed) is a regular file.
void require_regular_file(const std::string& path);

/// The bytes of the regular file `path`, at most `max_bytes` of them; opened without blocking
/// (a FIFO is refused, not waited on). Throws InputFileError.
std::string read_regular_file(const std::string& path, std::size_t max_bytes);

}  // namespace ctrfe
