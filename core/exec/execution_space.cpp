// SPDX-License-Identifier: MIT
#include "core/exec/execution_space.hpp"

#include <omp.h>

#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>

#include "core/exec/memory_space.hpp"
#include "core/exec/thread_pool.hpp"
#include "core/exec/view.hpp"

namespace ctrfe::exec {

namespace {
Backend g_backend = Backend::serial;
int g_threads = 1;
}  // namespace

int OpenMP::concurrency() {
  return g_backend == Backend::openmp ? g_threads : omp_get_max_threads();
}

void initialize(int threads) { initialize(InitArguments{.threads = threads}); }

#ifdef CTRFE_KOKKOS
namespace detail {
void ensure_kokkos_initialized() {
  // Never finalized: Views in static storage would be freed after Kokkos::finalize, which Kokkos
  // reports as an error; the process's exit releases the memory.
  static const bool once = [] {
    if (!Kokkos::is_initialized()) Kokkos::initialize();
    return true;
  }();
  (void)once;
}
}  // namespace detail
#endif

void initialize(const InitArguments& arguments) {
#ifdef CTRFE_KOKKOS
  if (arguments.checked_device)
    throw std::invalid_argument(
        "the checked device is the native backend's (build with CTRFE_BACKEND=native)");
  detail::ensure_kokkos_initialized();
#endif
  int threads = arguments.threads;
  if (threads < 0) throw std::invalid_argument("threads must be >= 0 (0 = all hardware threads)");
  if (threads == 0) threads = omp_get_num_procs();
  if (threads > kMaxThreads)
    throw std::invalid_argument("threads must be <= " + std::to_string(kMaxThreads) + ", not " +
                                std::to_string(threads));
  detail::set_checked_device(arguments.checked_device);
  g_threads = threads;
  g_backend = threads == 1 ? Backend::serial : Backend::openmp;
  if (g_backend == Backend::openmp) omp_set_num_threads(threads);
  detail::ThreadPool::instance().resize(threads);  // the kernels' threads
  detail::ThreadPool::instance().reset_solo(arguments.yield_to_neighbours);
}

Backend default_backend() { return g_backend; }
int concurrency() { return g_threads; }
std::string backend_name() {
#ifdef CTRFE_KOKKOS
  return std::string("Kokkos ") + Kokkos::DefaultExecutionSpace::name();
#else
  return g_backend == Backend::serial ? "Serial" : "OpenMP";
#endif
}

namespace detail {
std::shared_ptr<const std::string> view_label(std::string label) {
  if (in_kernel()) view_allocated_in_kernel(label.c_str());
  return std::make_shared<const std::string>(std::move(label));
}

void out_of_bounds(const char* label, int dim, std::size_t index, std::size_t extent,
                   const std::source_location& where) {
  char what[256];
  std::snprintf(what, sizeof what, "View '%s': index %zu out of range [0, %zu) in dimension %d",
                label, index, extent, dim);
  kernel_abort(what, where.file_name(), where.line());
}
}  // namespace detail

}  // namespace ctrfe::exec
