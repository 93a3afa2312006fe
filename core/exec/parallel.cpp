// SPDX-License-Identifier: MIT
#include "core/exec/parallel.hpp"

#include <cstdio>

namespace ctrfe::exec {

namespace {
thread_local std::uint64_t t_dispatches = 0;
}

std::uint64_t dispatch_count() { return t_dispatches; }

namespace detail {
void count_dispatch() { ++t_dispatches; }

void dispatch_in_kernel(const char* label) {
  char message[256];
  std::snprintf(message, sizeof message,
                "dispatch '%s' from inside a kernel (a device kernel cannot launch one)", label);
  abort_with(message);
}
}  // namespace detail

}  // namespace ctrfe::exec
