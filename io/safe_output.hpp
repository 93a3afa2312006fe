// SPDX-License-Identifier: MIT
#pragma once
/// @file safe_output.hpp
/// The one way ctrfe writes a file (results, checkpoint, XDMF, PNG): so that no path, link or
/// device a user or a scene names can be damaged, and no reader ever sees a partial file.
///
/// - The target must be a regular file or absent. A symbolic link, a directory, a device, a FIFO
///   or a socket there is refused, with the path named (check_output_path, before a run starts;
///   write_file_atomically checks again just before it replaces the target).
/// - The bytes go to a new temporary file beside the target, created exclusively
///   (`<target>.partial-XXXXXX`, mkostemp: O_CREAT | O_EXCL, which never follows a link), are
///   flushed to disk, then renamed onto the target: the target is the old file or the complete new
///   one, never a mixture. On any failure the temporary file is removed.
/// - Paths a scene file writes (output.file, output.plot, also through --set) are relative and may
///   not climb out of the working directory: no absolute path, no "..", no symbolic link among the
///   folders on the way. Paths on the command line (--out, plot -o) may name any folder.
/// - A run claims each of its outputs with an OutputLock (`<target>.lock`, flock): a second run
///   given the same output is refused while the first holds it; the claim's holder removes the
///   temporary files that a killed run left beside the target (and says so).

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace ctrfe {

/// Where an output path was written: the command line may name any path, a scene file only
/// relative paths inside the working directory.
enum class PathOrigin { command_line, scene };

/// An output path ctrfe will not write to: a bad input (exit 2). `key` is the option or scene key
/// that named it ("--out", "output.file").
class OutputPathError : public std::runtime_error {
 public:
  OutputPathError(std::string path, std::string key, const std::string& why)
      : std::runtime_error(key + ": " + path + ": " + why),
        path_(std::move(path)),
        key_(std::move(key)) {}
  const std::string& path() const { return path_; }
  const std::string& key() const { return key_; }

 private:
  std::string path_, key_;
};

/// A write that failed on the way (disk full, permissions, an output claimed by another run): an
/// I/O failure (exit 3). The message names the path and the system's reason.
class OutputWriteError : public std::runtime_error {
 public:
  OutputWriteError(std::string path, const std::string& why)
      : std::runtime_error(path + ": " + why), path_(std::move(path)) {}
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

/// Why a path written in a scene file breaks the rule for such paths (relative, no "..", naming a
/// file), or "" when it keeps it: the lexical part of the rule, which the scene loader applies
/// too, before anything is on disk to look at.
std::string scene_path_problem(const std::string& path);

/// Refuses (OutputPathError) a target that is not a regular file or absent, a parent component
/// that exists but is not a folder, and for PathOrigin::scene an absolute path, a ".." or a
/// symbolic link on the way. Creates nothing.
void check_output_path(const std::string& path, const std::string& key, PathOrigin origin);

/// Writes `bytes` to `path` through an exclusive temporary file and a rename (see the file
/// comment); creates missing parent folders. Throws OutputPathError when the target is (or has
/// become) something other than a regular file, OutputWriteError on a failed write.
void write_file_atomically(const std::string& path, std::string_view bytes);

/// A claim on one output path for as long as it lives: an exclusive flock on `<path>.lock`
/// (a regular file with one link, opened without following links). Construction throws
/// OutputWriteError when another process holds the claim (naming its pid), OutputPathError when
/// `<path>.lock` is a link or not a regular file. Holding the claim, it removes the stale
/// `<path>.partial-*` files a killed run left, and `<path>.partial` (the name earlier versions
/// used), without following links (removed() lists them). The destructor removes the lock file.
class OutputLock {
 public:
  explicit OutputLock(const std::string& path);
  ~OutputLock();
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;

  const std::vector<std::string>& removed() const { return removed_; }

 private:
  std::string lock_path_;
  int fd_ = -1;
  std::vector<std::string> removed_;
};

}  // namespace ctrfe
