// SPDX-License-Identifier: MIT
#pragma once
/// @file profiling.hpp
/// Time and call count per dispatch label (every parallel_for / parallel_reduce carries one, as in
/// Kokkos) and per phase (a named region, nested regions joined with '/'), for `ctrfe run
/// --profile` and the benchmarks.
///
/// Off by default; set_enabled(true) turns it on. Off, a dispatch pays one relaxed atomic load
/// and a region nothing more. On, a dispatch pays two clock reads and an update of its thread's
/// own table (keyed by the label's address): no lock, no allocation after a
/// label's first call. Labels must therefore be strings with static storage (literals).
/// Reading or resetting the records takes a lock and must not race with dispatches.

#include <atomic>
#include <chrono>
#include <string>
#include <vector>

namespace ctrfe::exec::profiling {

struct Record {
  std::string name;
  double seconds = 0.0;
  long calls = 0;
};

namespace detail {
extern std::atomic<bool> g_enabled;
}
inline bool enabled() { return detail::g_enabled.load(std::memory_order_relaxed); }
void set_enabled(bool on);

/// Adds one call of `seconds` to the kernel label (a string with static storage).
void record_kernel(const char* label, double seconds);
/// Adds one call of `seconds` to the phase path.
void record_phase(const std::string& path, double seconds);

/// Kernel labels and phases of all threads, each sorted by descending time.
std::vector<Record> kernel_records();
std::vector<Record> phase_records();
/// Forgets all records (the start of a run, or between benchmark repetitions).
void reset();

/// A phase: times its scope and records it under the path of enclosing regions, e.g. "run/solve".
/// Does nothing while profiling is off.
class ScopedRegion {
 public:
  explicit ScopedRegion(const char* name);
  ~ScopedRegion();
  ScopedRegion(const ScopedRegion&) = delete;
  ScopedRegion& operator=(const ScopedRegion&) = delete;

 private:
  bool active_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace ctrfe::exec::profiling
