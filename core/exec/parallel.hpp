// SPDX-License-Identifier: MIT
#pragma once
/// @file parallel.hpp
/// Kokkos-style dispatch of kernels (kernel.hpp):
///   parallel_for(label, RangePolicy<Space>(b, e), CTRFE_LAMBDA(...)(std::size_t i) {...})
/// calls the body for every i in [b, e);
///   parallel_reduce(label, policy, CTRFE_LAMBDA(...)(std::size_t i, T& acc) {...}, Reducer(r))
/// gives each thread an accumulator and joins them into r (Sum, Max, Min; a plain scalar means
/// Sum; T may be exec::Array<double, N> for several sums in one pass).
/// Host work that is not a kernel (it reads host containers, calls FCL, ...) is a host task:
///   host_parallel_for(label, n, any_callable)
///
/// Semantics shared by both backends, so results do not depend on the backend:
/// - iterations may run in any order and concurrently: the body must not depend on order;
/// - reductions are deterministic for a given thread count: each thread reduces one contiguous
///   (static) chunk, and the chunks are joined in thread order;
/// - a dispatch from a host task's thread while another runs goes serially in that thread (no
///   nested teams); a dispatch from inside a kernel aborts (a device kernel cannot launch one).
///
/// Kernel dispatches run on exec's own thread pool (thread_pool.hpp: chunks claimed rather than
/// assigned, so a descheduled thread does not hold the dispatch up, and a solo mode when one
/// would), with the static chunks of libgomp's schedule(static): chunk t of nt is the t-th
/// contiguous piece, the first n % nt one longer. The space named OpenMP (Kokkos' name for host
/// threads) is this pool for kernels; host tasks run on OpenMP itself.
/// A dispatch allocates nothing (the reduction partials sit on the stack), takes no lock, and when
/// profiling is off costs one relaxed load beyond the loop (profiling.hpp). With the checked
/// device on, it opens device memory for the kernel's duration (memory_space.hpp).
///
/// In a Kokkos build (CTRFE_KOKKOS) every kernel dispatch, whatever space its policy names, is
/// Kokkos::parallel_for / parallel_reduce on Kokkos' default execution space, the body wrapped in
/// a functor (KokkosFor, KokkosReduce) and followed by a fence, so the semantics above hold there
/// too (Kokkos' Serial reduces in index order, as the native Serial does). Host tasks stay on
/// OpenMP: they are not kernels; a dispatch from a host task's thread runs in that thread as
/// natively (Kokkos' Serial space is not to be entered by two threads at once).

#include <omp.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "core/exec/execution_space.hpp"
#include "core/exec/kernel.hpp"
#include "core/exec/memory_space.hpp"
#include "core/exec/profiling.hpp"
#include "core/exec/thread_pool.hpp"

namespace ctrfe::exec {

/// The index range [begin, end) and the space that runs it.
template <class Space = DefaultExecutionSpace>
struct RangePolicy {
  using execution_space = Space;
  std::size_t begin = 0;
  std::size_t end = 0;
  RangePolicy(std::size_t b, std::size_t e) : begin(b), end(std::max(b, e)) {}
};

/// N values reduced together (Kokkos' array reductions): one pass, one synchronisation.
template <class T, std::size_t N>
struct Array {
  static constexpr bool kernel_value = true;
  T value[N]{};
  T& operator[](std::size_t i) { return value[i]; }
  const T& operator[](std::size_t i) const { return value[i]; }
  Array& operator+=(const Array& o) {
    for (std::size_t i = 0; i < N; ++i) value[i] += o.value[i];
    return *this;
  }
};

template <class T>
struct Sum {
  using value_type = T;
  T& result;
  explicit Sum(T& r) : result(r) {}
  static T identity() { return T{}; }
  static void join(T& a, const T& b) { a += b; }
};
template <class T>
struct Max {
  using value_type = T;
  T& result;
  explicit Max(T& r) : result(r) {}
  static T identity() { return std::numeric_limits<T>::lowest(); }
  static void join(T& a, const T& b) { a = std::max(a, b); }
};
template <class T>
struct Min {
  using value_type = T;
  T& result;
  explicit Min(T& r) : result(r) {}
  static T identity() { return std::numeric_limits<T>::max(); }
  static void join(T& a, const T& b) { a = std::min(a, b); }
};

/// Dispatches (parallel_for and parallel_reduce) this thread has issued: the count of parallel
/// regions a solver iteration costs, as perf/ reports it.
std::uint64_t dispatch_count();

/// Inside a kernel body: which of the dispatch's threads runs it (0: the thread that dispatched,
/// 1 .. concurrency() - 1: the pool's workers, thread_pool.hpp).
inline int kernel_thread() { return detail::pool_thread_index(); }

namespace detail {

void count_dispatch();
[[noreturn]] void dispatch_in_kernel(const char* label);

template <class Space>
bool runs_on_openmp() {
  if (omp_in_parallel()) return false;  // from a host task's thread: run in the calling thread
  if constexpr (std::is_same_v<Space, OpenMP>) return true;
  if constexpr (std::is_same_v<Space, Serial>) return false;
  return default_backend() == Backend::openmp;
}
template <class Space>
int threads_of() {
  if constexpr (std::is_same_v<Space, OpenMP>) return OpenMP::concurrency();
  return concurrency();
}

/// Times a dispatch when profiling is on; otherwise one relaxed load.
class DispatchProfile {
 public:
  explicit DispatchProfile(const char* label) : label_(profiling::enabled() ? label : nullptr) {
    if (label_) start_ = std::chrono::steady_clock::now();
  }
  ~DispatchProfile() {
    if (label_)
      profiling::record_kernel(
          label_, std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count());
  }
  DispatchProfile(const DispatchProfile&) = delete;
  DispatchProfile& operator=(const DispatchProfile&) = delete;

 private:
  const char* label_;
  std::chrono::steady_clock::time_point start_;
};

/// What every dispatch does first: refuse to run inside a kernel, count, profile, open device
/// memory.
class Dispatch {
 public:
  explicit Dispatch(const char* label) : profile_(label) {
    if (in_kernel()) dispatch_in_kernel(label);
    count_dispatch();
  }

 private:
  DispatchProfile profile_;
  DeviceAccess access_;
};

template <class F>
void require_kernel() {
  static_assert(is_kernel_v<F>,
                "a dispatch takes a kernel written as CTRFE_LAMBDA(captures...)(args) {...} "
                "(kernel.hpp); host work over host data is exec::host_parallel_for");
}

/// Chunk c of nt static chunks of [b, e) (libgomp's schedule(static): the first n % nt one
/// longer), the split of every dispatch and host task.
inline void chunk_range(std::int64_t b, std::int64_t e, int nt, int c, std::int64_t& lo,
                        std::int64_t& hi) {
  const std::int64_t n = e - b, chunk = n / nt, extra = n % nt, t = c;
  lo = b + t * chunk + std::min(t, extra);
  hi = lo + chunk + (t < extra ? 1 : 0);
}

/// A reduction partial in a cache line (or more) of its own: no false sharing between chunks.
template <class T>
struct alignas(64) PartialSlot {
  T value;
};

/// run(lo, hi) on contiguous chunks of [b, e), one per thread in thread order, on `threads` OpenMP
/// threads or (threads == 0) in the calling thread.
template <class Run>
void for_chunks(std::int64_t b, std::int64_t e, int threads, const Run& run) {
  if (threads == 0) {
    run(b, e);
    return;
  }
#pragma omp parallel num_threads(threads)
  {
    std::int64_t lo = 0, hi = 0;
    chunk_range(b, e, omp_get_num_threads(), omp_get_thread_num(), lo, hi);
    run(lo, hi);
  }
}

/// run(lo, hi, acc) on the chunks of for_chunks, each with its own accumulator, joined in thread
/// order into the result.
template <class T, class Reducer, class Run>
T reduce_chunks(std::int64_t b, std::int64_t e, int threads, const Run& run) {
  T total = Reducer::identity();
  if (threads == 0) {
    run(b, e, total);
    return total;
  }
  // The partials on this stack: no allocation per call.
  std::array<PartialSlot<T>, kMaxThreads> partial;
  int used = 1;
  for_chunks(b, e, threads, [&](std::int64_t lo, std::int64_t hi) {
    const int t = omp_get_thread_num();
    T local = Reducer::identity();
    run(lo, hi, local);
    partial[static_cast<std::size_t>(t)].value = local;
    if (t == 0) used = omp_get_num_threads();
  });
  for (int k = 0; k < used; ++k) Reducer::join(total, partial[static_cast<std::size_t>(k)].value);
  return total;
}

/// A kernel dispatch's chunks on the thread pool (thread_pool.hpp).
template <class Body>
struct ForJob {
  const Body* body;
  std::int64_t begin, end;
  int chunks;
  static void run(const void* self, int c) noexcept {
    const auto& job = *static_cast<const ForJob*>(self);
    std::int64_t lo = 0, hi = 0;
    chunk_range(job.begin, job.end, job.chunks, c, lo, hi);
    const KernelScope scope;
    for (std::int64_t i = lo; i < hi; ++i) (*job.body)(static_cast<std::size_t>(i));
  }
};
template <class Body, class T, class Reducer>
struct ReduceJob {
  const Body* body;
  std::int64_t begin, end;
  int chunks;
  PartialSlot<T>* partial;
  static void run(const void* self, int c) noexcept {
    const auto& job = *static_cast<const ReduceJob*>(self);
    std::int64_t lo = 0, hi = 0;
    chunk_range(job.begin, job.end, job.chunks, c, lo, hi);
    const KernelScope scope;
    T local = Reducer::identity();
    for (std::int64_t i = lo; i < hi; ++i) (*job.body)(static_cast<std::size_t>(i), local);
    job.partial[c].value = local;
  }
};

/// OpenMP threads a dispatch on Space uses from here, 0 for the calling thread alone.
template <class Space>
int dispatch_threads() {
  return runs_on_openmp<Space>() ? threads_of<Space>() : 0;
}
inline int host_task_threads() {
#ifdef CTRFE_KOKKOS
  // A Kokkos built without a parallel backend (Debian's: Serial only) makes its atomics plain
  // operations (Kokkos_Macros.hpp: KOKKOS_INTERNAL_NOT_PARALLEL, Kokkos_Atomic.hpp:
  // KOKKOS_ENABLE_SERIAL_ATOMICS), View reference counts included: host tasks copying Views on
  // two threads freed one twice. Host tasks run in the calling thread there.
  return 0;
#else
  return !omp_in_parallel() && default_backend() == Backend::openmp ? concurrency() : 0;
#endif
}

}  // namespace detail

#ifdef CTRFE_KOKKOS
namespace detail {
using KokkosPolicy =
    Kokkos::RangePolicy<Kokkos::DefaultExecutionSpace, Kokkos::IndexType<std::int64_t>>;

/// A kernel body as a Kokkos functor; each call marks its thread as running a kernel.
template <class Body>
struct KokkosFor {
  Body body;
  KOKKOS_INLINE_FUNCTION void operator()(const std::int64_t i) const noexcept {
    const KernelScope scope;
    body(static_cast<std::size_t>(i));
  }
};

/// A reduction body as a Kokkos functor, with the Reducer's identity and join (Kokkos 3.4 joins
/// through volatile references; the values are never volatile objects, so the casts are sound).
template <class Body, class T, class Reducer>
struct KokkosReduce {
  using value_type = T;
  Body body;
  KOKKOS_INLINE_FUNCTION void operator()(const std::int64_t i, T& acc) const noexcept {
    const KernelScope scope;
    body(static_cast<std::size_t>(i), acc);
  }
  KOKKOS_INLINE_FUNCTION void init(T& value) const { value = Reducer::identity(); }
  KOKKOS_INLINE_FUNCTION void join(volatile T& dst, const volatile T& src) const {
    T joined = const_cast<const T&>(dst);
    Reducer::join(joined, const_cast<const T&>(src));
    const_cast<T&>(dst) = joined;
  }
};
}  // namespace detail
#endif

template <class Space, class F>
void parallel_for(const char* label, const RangePolicy<Space>& policy, const F& kernel) {
  detail::require_kernel<F>();
  if constexpr (is_kernel_v<F>) {
    detail::Dispatch dispatch(label);
    const auto& body = kernel.body;
#ifdef CTRFE_KOKKOS
    if (!omp_in_parallel()) {  // from a host task's thread: in that thread, below
      using Functor = detail::KokkosFor<std::remove_cvref_t<decltype(body)>>;
      Kokkos::parallel_for(label,
                           detail::KokkosPolicy(static_cast<std::int64_t>(policy.begin),
                                                static_cast<std::int64_t>(policy.end)),
                           Functor{body});
      Kokkos::DefaultExecutionSpace().fence();
      return;
    }
#endif
    using Body = std::remove_cvref_t<decltype(body)>;
    const int nt = detail::dispatch_threads<Space>();
    const auto b = static_cast<std::int64_t>(policy.begin),
               e = static_cast<std::int64_t>(policy.end);
    if (nt == 0) {  // the calling thread alone
      const detail::KernelScope scope;
      for (std::int64_t i = b; i < e; ++i) body(static_cast<std::size_t>(i));
      return;
    }
    const detail::ForJob<Body> job{&body, b, e, nt};
    detail::ThreadPool::instance().run({&detail::ForJob<Body>::run, &job, nt});
  }
}

/// parallel_for over [0, n) in the default space.
template <class F>
void parallel_for(const char* label, std::size_t n, const F& kernel) {
  parallel_for(label, RangePolicy<>(0, n), kernel);
}

template <class Space, class F, template <class> class Reducer, class T>
void parallel_reduce(const char* label, const RangePolicy<Space>& policy, const F& kernel,
                     Reducer<T> reducer) {
  detail::require_kernel<F>();
  if constexpr (is_kernel_v<F>) {
    detail::Dispatch dispatch(label);
    const auto& body = kernel.body;
#ifdef CTRFE_KOKKOS
    if (!omp_in_parallel()) {  // from a host task's thread: in that thread, below
      using Functor = detail::KokkosReduce<std::remove_cvref_t<decltype(body)>, T, Reducer<T>>;
      T result = Reducer<T>::identity();
      Kokkos::parallel_reduce(label,
                              detail::KokkosPolicy(static_cast<std::int64_t>(policy.begin),
                                                   static_cast<std::int64_t>(policy.end)),
                              Functor{body}, result);
      reducer.result = result;
      return;
    }
#endif
    using Body = std::remove_cvref_t<decltype(body)>;
    const int nt = detail::dispatch_threads<Space>();
    const auto b = static_cast<std::int64_t>(policy.begin),
               e = static_cast<std::int64_t>(policy.end);
    T total = Reducer<T>::identity();
    if (nt == 0) {  // the calling thread alone
      const detail::KernelScope scope;
      for (std::int64_t i = b; i < e; ++i) body(static_cast<std::size_t>(i), total);
      reducer.result = total;
      return;
    }
    // The partials on this stack (no allocation per call), joined in chunk order.
    using Job = detail::ReduceJob<Body, T, Reducer<T>>;
    std::array<detail::PartialSlot<T>, kMaxThreads> partial;
    const Job job{&body, b, e, nt, partial.data()};
    detail::ThreadPool::instance().run({&Job::run, &job, nt});
    for (int c = 0; c < nt; ++c)
      Reducer<T>::join(total, partial[static_cast<std::size_t>(c)].value);
    reducer.result = total;
  }
}

/// A plain scalar (or exec::Array) result means Sum, as in Kokkos.
template <class Space, class F, class T>
requires(std::is_arithmetic_v<T> || is_kernel_value<T>::value) void parallel_reduce(
    const char* label, const RangePolicy<Space>& policy, const F& kernel, T& result) {
  parallel_reduce(label, policy, kernel, Sum<T>(result));
}

/// Host work, not a kernel: f(i) for i in [0, n) on the host threads of the default backend
/// (OpenMP when it has more than one), any callable, any data; no device access is opened, so a
/// task that touches checked device memory faults. From inside another host task it runs
/// serially in the calling thread. Labelled and profiled as a dispatch, not counted as one.
template <class F>
void host_parallel_for(const char* label, std::size_t n, const F& f) {
  detail::DispatchProfile profile(label);
  detail::for_chunks(0, static_cast<std::int64_t>(n), detail::host_task_threads(),
                     [&](std::int64_t lo, std::int64_t hi) {
                       for (std::int64_t i = lo; i < hi; ++i) f(static_cast<std::size_t>(i));
                     });
}

/// The host task's reduction: f(i, acc) with the semantics of parallel_reduce.
template <class F, template <class> class Reducer, class T>
void host_parallel_reduce(const char* label, std::size_t n, const F& f, Reducer<T> reducer) {
  detail::DispatchProfile profile(label);
  reducer.result = detail::reduce_chunks<T, Reducer<T>>(
      0, static_cast<std::int64_t>(n), detail::host_task_threads(),
      [&](std::int64_t lo, std::int64_t hi, T& acc) {
        for (std::int64_t i = lo; i < hi; ++i) f(static_cast<std::size_t>(i), acc);
      });
}
template <class F, class T>
requires(std::is_arithmetic_v<T> ||
         is_kernel_value<T>::value) void host_parallel_reduce(const char* label, std::size_t n,
                                                              const F& f, T& result) {
  host_parallel_reduce(label, n, f, Sum<T>(result));
}

}  // namespace ctrfe::exec
