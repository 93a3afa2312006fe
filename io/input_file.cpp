// SPDX-License-Identifier: MIT
#include "io/input_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "io/file_kind.hpp"

namespace ctrfe {

namespace {

[[noreturn]] void not_regular(const std::string& path, mode_t mode) {
  throw InputFileError(path, std::string("is ") + file_kind(mode) + ", not a regular file");
}

}  // namespace

void require_regular_file(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw InputFileError(path, std::string("cannot open (") + std::strerror(errno) + ")");
  if (!S_ISREG(st.st_mode)) not_regular(path, st.st_mode);
}

std::string read_regular_file(const std::string& path, std::size_t max_bytes) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw InputFileError(path, std::string("cannot open (") + std::strerror(errno) + ")");
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    const mode_t mode = st.st_mode;
    ::close(fd);
    not_regular(path, mode);
  }
  if (static_cast<std::size_t>(st.st_size) > max_bytes) {
    ::close(fd);
    throw InputFileError(path, "is " + std::to_string(st.st_size) + " bytes; the limit is " +
                                   std::to_string(max_bytes));
  }
  // Read to the limit and one byte past it: a file that grows meanwhile is refused too.
  std::string text(max_bytes + 1, '\0');
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::read(fd, text.data() + done, text.size() - done);
    if (n == 0) break;
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string why = std::strerror(errno);
      ::close(fd);
      throw InputFileError(path, "read failed (" + why + ")");
    }
    done += static_cast<std::size_t>(n);
  }
  ::close(fd);
  if (done > max_bytes)
    throw InputFileError(path,
                         "is larger than the limit of " + std::to_string(max_bytes) + " bytes");
  text.resize(done);
  return text;
}

}  // namespace ctrfe
