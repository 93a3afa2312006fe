// SPDX-License-Identifier: MIT
#pragma once
/// @file execution_space.hpp
/// Execution spaces, Kokkos-style: Serial and OpenMP, plus DefaultExecutionSpace, which dispatches
/// at run time to whichever of the two `initialize(threads)` chose (1 thread -> Serial, more ->
/// OpenMP), so that `--threads N` picks the backend without recompiling. A later Kokkos or GPU
/// backend adds a space here; kernels do not change.

#include <string>

namespace ctrfe::exec {

enum class Backend { serial, openmp };

struct Serial {
  static constexpr const char* name() { return "Serial"; }
};
struct OpenMP {
  static constexpr const char* name() { return "OpenMP"; }
  /// Threads the OpenMP backend uses (as set by initialize, or the OpenMP default).
  static int concurrency();
};
/// Resolved at dispatch time from the backend initialize() selected.
struct DefaultExecutionSpace {
  static constexpr const char* name() { return "Default"; }
};

/// The most threads a dispatch uses (reductions keep one partial per thread on the stack).
inline constexpr int kMaxThreads = 1024;

/// What initialize() sets up (Kokkos' InitializationSettings).
struct InitArguments {
  /// 1 -> Serial, > 1 -> OpenMP with that many threads, 0 -> all hardware threads (OpenMP;
  /// Serial on a one-processor machine, by the rule for 1). At most kMaxThreads.
  int threads = 1;
  /// DeviceSpace Views allocated from now on are checked device memory (memory_space.hpp): the
  /// host faults on touching them outside a dispatch or deep_copy. Tests turn it on.
  bool checked_device = false;
  /// Kernel dispatches run on the calling thread alone while another process of the machine
  /// keeps the workers' cores busy, or a worker stalled them (thread_pool.hpp's solo mode):
  /// what a busy machine wants. false keeps every dispatch on all threads (scaling
  /// measurements, tests of how the work is split).
  bool yield_to_neighbours = true;
};

/// Selects the backend, the thread count and whether device memory is checked. Throws
/// std::invalid_argument for threads < 0 or > kMaxThreads. May be called again to switch (tests
/// and benchmarks do; Views keep the kind of memory they were allocated in).
void initialize(const InitArguments& arguments);
/// initialize({.threads = threads}): the checked device off.
void initialize(int threads);

/// The backend DefaultExecutionSpace dispatches to.
Backend default_backend();
/// Threads a DefaultExecutionSpace dispatch uses.
int concurrency();
std::string backend_name();

/// All dispatches are synchronous on the host backends; fence() is kept for the Kokkos vocabulary.
inline void fence() {}

}  // namespace ctrfe::exec
