// SPDX-License-Identifier: MIT
#pragma once
/// @file file_kind.hpp
/// What a path that is not a regular file is, in the words of ctrfe's messages ("a FIFO").

#include <sys/stat.h>

namespace ctrfe {

inline const char* file_kind(mode_t mode) {
  if (S_ISLNK(mode)) return "a symbolic link";
  if (S_ISDIR(mode)) return "a folder";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

}  // namespace ctrfe
