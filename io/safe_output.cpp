// SPDX-License-Identifier: MIT
/// @file safe_output.cpp
/// POSIX calls behind io/safe_output.hpp. Every check that matters is made on what the system
/// reports (lstat, fstat), not on names, and the last one just before the rename.

#include "io/safe_output.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "io/file_kind.hpp"

namespace ctrfe {

namespace {

namespace fs = std::filesystem;

std::string system_reason() { return std::strerror(errno); }

/// The target itself: a regular file or absent; anything else (links included) refused. True when
/// it exists.
bool check_target(const std::string& path, const std::string& key) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) {
    if (errno == ENOENT) return false;
    throw OutputPathError(path, key, "cannot be examined (" + system_reason() + ")");
  }
  if (!S_ISREG(st.st_mode))
    throw OutputPathError(path, key,
                          std::string("is ") + file_kind(st.st_mode) +
                              "; ctrfe replaces only regular files (or writes new ones)");
  return true;
}

/// The folders on the way: each that exists must be a folder (for a scene's path, a real one,
/// not a link to one).
void check_parents(const fs::path& path, const std::string& key, PathOrigin origin) {
  fs::path prefix;
  const fs::path parent = path.parent_path();
  for (const fs::path& part : parent) {
    prefix /= part;
    if (part == "/" || part.empty()) continue;
    struct stat st {};
    const int rc =
        origin == PathOrigin::scene ? ::lstat(prefix.c_str(), &st) : ::stat(prefix.c_str(), &st);
    if (rc != 0) {
      if (errno == ENOENT) return;  // created when written
      throw OutputPathError(
          path.string(), key,
          "folder " + prefix.string() + " cannot be examined (" + system_reason() + ")");
    }
    if (origin == PathOrigin::scene && S_ISLNK(st.st_mode))
      throw OutputPathError(path.string(), key,
                            "folder " + prefix.string() +
                                " is a symbolic link; paths in a scene file stay inside the "
                                "working directory (use --out to write elsewhere)");
    if (!S_ISDIR(st.st_mode))
      throw OutputPathError(path.string(), key,
                            prefix.string() + " is " + file_kind(st.st_mode) + ", not a folder");
  }
}

/// mkdir -p, each step checked: a component that appears as something else is refused.
void create_parents(const fs::path& path) {
  fs::path prefix;
  for (const fs::path& part : path.parent_path()) {
    prefix /= part;
    if (part == "/" || part.empty()) continue;
    if (::mkdir(prefix.c_str(), 0777) == 0 || errno == EEXIST) {
      struct stat st {};
      if (::stat(prefix.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
        throw OutputPathError(path.string(), "output",
                              prefix.string() + " exists and is not a folder");
      continue;
    }
    throw OutputWriteError(
        path.string(), "cannot create folder " + prefix.string() + " (" + system_reason() + ")");
  }
}

void write_all(int fd, std::string_view bytes, const std::string& path) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw OutputWriteError(path, "write failed (" + system_reason() + ")");
    }
    done += static_cast<std::size_t>(n);
  }
}

/// Moves `from` onto `to`; where `to` is absent, without replacing anything that appears there
/// meanwhile (RENAME_NOREPLACE, where the file system has it).
int rename_onto(const std::string& from, const std::string& to, bool target_absent) {
#ifdef RENAME_NOREPLACE
  if (target_absent) {
    if (::renameat2(AT_FDCWD, from.c_str(), AT_FDCWD, to.c_str(), RENAME_NOREPLACE) == 0) return 0;
    if (errno != EINVAL && errno != ENOSYS) return -1;
  }
#else
  (void)target_absent;
#endif
  return std::rename(from.c_str(), to.c_str());
}

/// The folder that holds `path` ("." for a bare name).
std::string folder_of(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  return parent.empty() ? std::string(".") : parent.string();
}

}  // namespace

std::string scene_path_problem(const std::string& path) {
  const fs::path p(path);
  if (path.empty()) return "must be a non-empty path";
  if (p.is_absolute())
    return "must be a relative path inside the working directory; --out on the command line may "
           "name any path";
  for (const fs::path& part : p)
    if (part == "..")
      return "may not climb out of the working directory with \"..\"; --out on the command line "
             "may name any path";
  if (!p.has_filename() || p.filename() == "." || p.filename() == "..")
    return "must name a file, not a folder";
  return "";
}

void check_output_path(const std::string& path, const std::string& key, PathOrigin origin) {
  if (path.empty()) throw OutputPathError(path, key, "an empty path");
  const fs::path p(path);
  if (origin == PathOrigin::scene) {
    if (const std::string why = scene_path_problem(path); !why.empty())
      throw OutputPathError(path, key, why);
  }
  if (!p.has_filename() || p.filename() == "." || p.filename() == "..")
    throw OutputPathError(path, key, "names a folder, not a file");
  check_parents(p, key, origin);
  check_target(path, key);
}

void write_file_atomically(const std::string& path, std::string_view bytes) {
  create_parents(fs::path(path));
  check_target(path, "output");
  std::string temporary = path + ".partial-XXXXXX";
  const int fd = ::mkostemp(temporary.data(), O_CLOEXEC);
  if (fd < 0)
    throw OutputWriteError(path,
                           "cannot create a temporary file beside it (" + system_reason() + ")");
  const auto discard = [&temporary] { ::unlink(temporary.c_str()); };
  try {
    write_all(fd, bytes, path);
    // Readable like any file the user makes (mkostemp creates 0600), masked by the umask.
    const mode_t mask = ::umask(0);
    ::umask(mask);
    if (::fchmod(fd, 0666 & ~mask) != 0 || ::fsync(fd) != 0)
      throw OutputWriteError(path, "cannot flush it to disk (" + system_reason() + ")");
  } catch (...) {
    ::close(fd);
    discard();
    throw;
  }
  if (::close(fd) != 0) {
    const std::string why = system_reason();
    discard();
    throw OutputWriteError(path, "close failed (" + why + ")");
  }
  // Last look at the target: it may have changed since the run's start.
  bool absent = false;
  try {
    absent = !check_target(path, "output");
  } catch (...) {
    discard();
    throw;
  }
  if (rename_onto(temporary, path, absent) != 0) {
    const std::string why = system_reason();
    discard();
    throw OutputWriteError(path, "cannot move the complete file into place (" + why + ")");
  }
  // The rename itself reaches the disk with the folder's entry.
  const int dir = ::open(folder_of(path).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
}

OutputLock::OutputLock(const std::string& path) : lock_path_(path + ".lock") {
  create_parents(fs::path(path));
  // A lock file that another process removes (its holder finishing) between our open and our
  // flock is not the claim any more: try again on the new one.
  for (int attempt = 0; attempt < 8; ++attempt) {
    fd_ = ::open(lock_path_.c_str(), O_RDWR | O_CREAT | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC, 0666);
    if (fd_ < 0) {
      if (errno == ELOOP)
        throw OutputPathError(lock_path_, "output lock", "is a symbolic link; remove it");
      throw OutputWriteError(lock_path_,
                             "cannot open the output's lock file (" + system_reason() + ")");
    }
    struct stat st {};
    if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode) || st.st_nlink != 1) {
      ::close(fd_);
      fd_ = -1;
      throw OutputPathError(lock_path_, "output lock",
                            "is not a regular file of its own (a device, FIFO or hard link); "
                            "remove it");
    }
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      char pid[32] = {};
      const ssize_t n = ::pread(fd_, pid, sizeof(pid) - 1, 0);
      ::close(fd_);
      fd_ = -1;
      const std::string holder = n > 0 ? std::string(pid, std::size_t(n)) : std::string("?");
      throw OutputWriteError(path, "is being written by another ctrfe run (pid " + holder +
                                       ", lock " + lock_path_ +
                                       "); wait for it or choose "
                                       "another --out");
    }
    struct stat now {};
    if (::lstat(lock_path_.c_str(), &now) == 0 && now.st_dev == st.st_dev &&
        now.st_ino == st.st_ino)
      break;
    ::close(fd_);
    fd_ = -1;
  }
  if (fd_ < 0) throw OutputWriteError(path, "cannot claim the output's lock " + lock_path_);
  const std::string pid = std::to_string(::getpid());
  if (::ftruncate(fd_, 0) == 0) {
    [[maybe_unused]] const ssize_t ignored = ::pwrite(fd_, pid.data(), pid.size(), 0);
  }

  // Holding the claim, every `<name>.partial-*` beside the target was left by a run that no
  // longer holds it: killed before it could clean up. unlink removes a link, never its target.
  const std::string folder = folder_of(path);
  // "<name>.partial" alone is the name earlier versions of ctrfe wrote to.
  const std::string old_name = fs::path(path).filename().string() + ".partial";
  const std::string prefix = old_name + "-";
  if (DIR* d = ::opendir(folder.c_str())) {
    while (const dirent* e = ::readdir(d)) {
      const std::string name = e->d_name;
      if (name != old_name && name.rfind(prefix, 0) != 0) continue;
      const std::string stale = (fs::path(folder) / name).string();
      if (::unlink(stale.c_str()) == 0) removed_.push_back(stale);
    }
    ::closedir(d);
  }
}

OutputLock::~OutputLock() {
  if (fd_ < 0) return;
  // Removed while still held, so no other run can claim this file and then lose it.
  ::unlink(lock_path_.c_str());
  ::close(fd_);
}

}  // namespace ctrfe
