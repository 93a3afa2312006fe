// SPDX-License-Identifier: MIT
// parallel_for / parallel_reduce on every backend (one typed body per backend, as Kokkos' unit
// tests do), the determinism and nesting claims of parallel.hpp, and initialize().
#include <gtest/gtest.h>
#include <omp.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <set>
#include <stdexcept>
#include <thread>
#include <type_traits>

#include "core/exec/execution_space.hpp"
#include "core/exec/parallel.hpp"
#include "core/exec/view.hpp"
#include "tests/core/backend_fixture.hpp"

namespace {

using ctrfe::exec::Backend;
using ctrfe::exec::DefaultExecutionSpace;
using ctrfe::exec::Max;
using ctrfe::exec::Min;
using ctrfe::exec::OpenMP;
using ctrfe::exec::parallel_for;
using ctrfe::exec::parallel_reduce;
using ctrfe::exec::RangePolicy;
using ctrfe::exec::Serial;
using ctrfe::exec::Sum;
using ctrfe::exec::View;

std::uint64_t bits(double x) { return std::bit_cast<std::uint64_t>(x); }

// A term whose sum depends on the order of additions (mixed signs and magnitudes), so that any
// change of the reduction order shows in the last bits.
double term(std::size_t i) {
  return std::sin(static_cast<double>(i)) * static_cast<double>(1 + i % 1000);
}

// term() plus a large first chunk: partials of unlike magnitudes, so that joining them in
// another order rounds differently (checked: reversing the join changes the last bit).
double skewed_term(std::size_t i) { return (i < 50'000 ? 20.0 : 0.0) + term(i); }

// Threads a dispatch of this case really uses: Serial ignores the thread count.
template <class Case>
constexpr int effective_threads() {
#ifdef CTRFE_KOKKOS
  return 1;  // every kernel runs on Kokkos' Serial space, which reduces in index order
#else
  return std::is_same_v<typename Case::space, Serial> ? 1 : Case::threads;
#endif
}

#ifdef CTRFE_KOKKOS
constexpr bool kKokkos = true;  // Debian's Kokkos: the Serial backend only
#else
constexpr bool kKokkos = false;
#endif
/// The threads a kernel dispatch uses after initialize(threads).
constexpr int kernel_threads(int threads) { return kKokkos ? 1 : threads; }

// The documented reduction order: thread t sums its static chunk from the identity, the chunks
// are joined in thread order. libgomp's schedule(static) gives thread t ceil/floor(n / nt) indices,
// the first n % nt threads one more.
double chunked_reference_sum(std::size_t n, int nt, double (*f)(std::size_t) = term) {
  const auto threads = static_cast<std::size_t>(nt);
  const std::size_t q = n / threads;
  const std::size_t r = n % threads;
  double total = 0.0;
  std::size_t begin = 0;
  for (std::size_t t = 0; t < threads; ++t) {
    const std::size_t len = q + (t < r ? 1 : 0);
    double local = 0.0;
    for (std::size_t i = begin; i < begin + len; ++i) local += f(i);
    total += local;
    begin += len;
  }
  return total;
}

template <class Case>
class ParallelBackends : public ctrfe::exec::test::BackendTest<Case> {};
TYPED_TEST_SUITE(ParallelBackends, ctrfe::exec::test::AllBackends,
                 ctrfe::exec::test::BackendCaseNames);

// --- parallel_for ----------------------------------------------------------------------------

TYPED_TEST(ParallelBackends, ForCoversEveryIndexExactlyOnce) {
  using Space = typename TestFixture::space;
  constexpr std::size_t n = 100'003;  // odd, so that the chunks are uneven
  View<int*> hits("hits", n);
  parallel_for(
      "cover", RangePolicy<Space>(0, n), CTRFE_LAMBDA(hits)(std::size_t i) { hits(i) += 1; });
  std::size_t wrong = 0;
  for (std::size_t i = 0; i < n; ++i) wrong += hits(i) != 1 ? 1u : 0u;
  EXPECT_EQ(wrong, 0u);
}

TYPED_TEST(ParallelBackends, ForHonoursNonZeroBegin) {
  using Space = typename TestFixture::space;
  constexpr std::size_t n = 100;
  View<int*> hits("hits", n);
  parallel_for(
      "offset", RangePolicy<Space>(17, 83), CTRFE_LAMBDA(hits)(std::size_t i) { hits(i) += 1; });
  for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(hits(i), (i >= 17 && i < 83) ? 1 : 0) << i;
}

TYPED_TEST(ParallelBackends, EmptyRangeRunsNothing) {
  using Space = typename TestFixture::space;
  View<int*> calls("calls", 1);
  parallel_for(
      "empty", RangePolicy<Space>(5, 5), CTRFE_LAMBDA(calls)(std::size_t) { ++calls(0); });
  parallel_for(
      "reversed", RangePolicy<Space>(10, 3), CTRFE_LAMBDA(calls)(std::size_t) { ++calls(0); });
  EXPECT_EQ(calls(0), 0);
  const RangePolicy<Space> reversed(10, 3);  // end <= begin is clamped to an empty range
  EXPECT_EQ(reversed.begin, 10u);
  EXPECT_EQ(reversed.end, 10u);

  // An empty reduction yields the identity; the old value of result is overwritten.
  std::int64_t sum = 42;
  parallel_reduce(
      "empty_sum", RangePolicy<Space>(7, 2),
      CTRFE_LAMBDA(calls)(std::size_t, std::int64_t & u) {
        ++calls(0);
        u += 1;
      },
      sum);
  EXPECT_EQ(sum, 0);
  double mx = 0.0;
  parallel_reduce(
      "empty_max", RangePolicy<Space>(3, 3), CTRFE_LAMBDA()(std::size_t, double& u) { u = 1.0; },
      Max<double>(mx));
  EXPECT_EQ(mx, std::numeric_limits<double>::lowest());
  EXPECT_EQ(calls(0), 0);
}

TYPED_TEST(ParallelBackends, ForOverCountUsesTheDefaultSpace) {
  constexpr std::size_t n = 1000;
  View<int*> hits("hits", n);
  parallel_for(
      "count", n, CTRFE_LAMBDA(hits)(std::size_t i) { hits(i) += static_cast<int>(i); });
  for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(hits(i), static_cast<int>(i));
}

// --- parallel_reduce -------------------------------------------------------------------------

TYPED_TEST(ParallelBackends, ReduceSumInt64IsExact) {
  using Space = typename TestFixture::space;
  constexpr std::size_t n = 1'000'000;
  std::int64_t sum = -7;
  parallel_reduce(
      "sum_i64", RangePolicy<Space>(0, n),
      CTRFE_LAMBDA()(std::size_t i, std::int64_t & u) { u += static_cast<std::int64_t>(i); },
      Sum<std::int64_t>(sum));
  EXPECT_EQ(sum, std::int64_t{499'999'500'000});  // n (n - 1) / 2, past 32 bits

  std::int64_t offset_sum = 0;
  parallel_reduce(
      "sum_offset", RangePolicy<Space>(1000, 2000),
      CTRFE_LAMBDA()(std::size_t i, std::int64_t & u) { u += static_cast<std::int64_t>(i); },
      Sum<std::int64_t>(offset_sum));
  EXPECT_EQ(offset_sum, std::int64_t{1'499'500});  // (1000 + 1999) * 1000 / 2
}

TYPED_TEST(ParallelBackends, ReduceMaxOfNegativeValuesAndItsPosition) {
  using Space = typename TestFixture::space;
  constexpr std::size_t n = 10'000;
  constexpr std::size_t argmax = 6543;  // in the second half: the last thread's chunk
  View<double*> v("v", n);
  // All values negative: an identity of 0 instead of lowest() would give 0.
  for (std::size_t i = 0; i < n; ++i) v(i) = -1000.0 - static_cast<double>((i * 7919) % n);
  v(argmax) = -3.5;
  double mx = 0.0;
  parallel_reduce(
      "max", RangePolicy<Space>(0, n),
      CTRFE_LAMBDA(v)(std::size_t i, double& u) { u = std::max(u, v(i)); }, Max<double>(mx));
  EXPECT_EQ(mx, -3.5);

  std::int64_t where = -2;
  parallel_reduce(
      "argmax", RangePolicy<Space>(0, n),
      CTRFE_LAMBDA(v, mx)(std::size_t i, std::int64_t & u) {
        if (v(i) == mx) u = std::max(u, static_cast<std::int64_t>(i));
      },
      Max<std::int64_t>(where));
  EXPECT_EQ(where, static_cast<std::int64_t>(argmax));

  int imax = 0;
  parallel_reduce(
      "max_int", RangePolicy<Space>(0, n),
      CTRFE_LAMBDA()(std::size_t i, int& u) { u = std::max(u, -static_cast<int>(i) - 1); },
      Max<int>(imax));
  EXPECT_EQ(imax, -1);
}

TYPED_TEST(ParallelBackends, ReduceMinOfMixedAndPositiveValues) {
  using Space = typename TestFixture::space;
  constexpr std::size_t n = 10'000;
  constexpr std::size_t argmin = 8191;
  View<double*> v("v", n);
  for (std::size_t i = 0; i < n; ++i) v(i) = static_cast<double>((i * 7919) % n) - 5000.0;
  v(argmin) = -1.0e6;
  double mn = 0.0;
  parallel_reduce(
      "min", RangePolicy<Space>(0, n),
      CTRFE_LAMBDA(v)(std::size_t i, double& u) { u = std::min(u, v(i)); }, Min<double>(mn));
  EXPECT_EQ(mn, -1.0e6);

  std::int64_t where = std::numeric_limits<std::int64_t>::max();
  parallel_reduce(
      "argmin", RangePolicy<Space>(0, n),
      CTRFE_LAMBDA(v, mn)(std::size_t i, std::int64_t & u) {
        if (v(i) == mn) u = std::min(u, static_cast<std::int64_t>(i));
      },
      Min<std::int64_t>(where));
  EXPECT_EQ(where, static_cast<std::int64_t>(argmin));

  // All values positive: an identity of 0 instead of max() would give 0.
  double mn_pos = 0.0;
  parallel_reduce(
      "min_pos", RangePolicy<Space>(0, n),
      CTRFE_LAMBDA()(std::size_t i, double& u) {
        u = std::min(u, i == 4321 ? 0.25 : 1.0 + static_cast<double>((i * 7919) % n));
      },
      Min<double>(mn_pos));
  EXPECT_EQ(mn_pos, 0.25);
}

TYPED_TEST(ParallelBackends, PlainScalarResultMeansSum) {
  using Space = typename TestFixture::space;
  double half_sum = -1.0;
  parallel_reduce(
      "scalar_double", RangePolicy<Space>(0, 1000),
      CTRFE_LAMBDA()(std::size_t, double& u) { u += 0.5; }, half_sum);
  EXPECT_EQ(half_sum, 500.0);
  std::int64_t isum = 99;
  parallel_reduce(
      "scalar_i64", RangePolicy<Space>(10, 20),
      CTRFE_LAMBDA()(std::size_t i, std::int64_t & u) { u += static_cast<std::int64_t>(i); }, isum);
  EXPECT_EQ(isum, 145);
}

TYPED_TEST(ParallelBackends, DoubleSumIsBitwiseReproducible) {
  using Space = typename TestFixture::space;
  constexpr std::size_t n = 1'000'000;
  auto run = [] {
    double s = 0.0;
    parallel_reduce(
        "det_sum", RangePolicy<Space>(0, n),
        CTRFE_LAMBDA()(std::size_t i, double& u) { u += 1.0 / static_cast<double>(i + 1); }, s);
    return s;
  };
  const double first = run();
  EXPECT_NEAR(first, 14.392726722864989, 1e-9);  // the harmonic number H_n
  for (int rep = 0; rep < 4; ++rep) EXPECT_EQ(bits(run()), bits(first)) << "repetition " << rep;
}

TYPED_TEST(ParallelBackends, DoubleSumFollowsTheDocumentedChunkOrder) {
  using Space = typename TestFixture::space;
  constexpr std::size_t n = 200'001;
  double s = 0.0;
  parallel_reduce(
      "chunk_sum", RangePolicy<Space>(0, n),
      CTRFE_LAMBDA()(std::size_t i, double& u) { u += term(i); }, s);
  const double expected = chunked_reference_sum(n, effective_threads<TypeParam>());
  EXPECT_EQ(bits(s), bits(expected)) << s << " vs " << expected;
}

// --- nesting ---------------------------------------------------------------------------------

TYPED_TEST(ParallelBackends, DispatchFromAHostTaskRunsSeriallyAndIsCorrect) {
  using Space = typename TestFixture::space;
  constexpr std::size_t rows = 64;
  constexpr std::size_t cols = 1000;
  View<std::int64_t*> row_sum("row_sum", rows);
  View<int**> hits("hits", rows, cols);
  // Inner iterations seen on another thread, or inside a new (even one-thread) team.
  View<int*> escaped("escaped", rows);
  ctrfe::exec::host_parallel_for("outer", rows, [=](std::size_t r) {
    const int outer_thread = omp_get_thread_num();
    const int outer_level = omp_get_level();
    parallel_for(
        "inner_for", RangePolicy<Space>(0, cols),
        CTRFE_LAMBDA(hits, escaped, r, outer_thread, outer_level)(std::size_t c) {
          hits(r, c) += 1;
          if (omp_get_thread_num() != outer_thread || omp_get_level() != outer_level)
            escaped(r) += 1;
        });
    std::int64_t s = -1;
    parallel_reduce(
        "inner_reduce", RangePolicy<Space>(0, cols),
        CTRFE_LAMBDA(escaped, r, cols, outer_level)(std::size_t c, std::int64_t & u) {
          u += static_cast<std::int64_t>(r * cols + c);
          if (omp_get_level() != outer_level) escaped(r) += 1;
        },
        Sum<std::int64_t>(s));
    row_sum(r) = s;
  });
  for (std::size_t r = 0; r < rows; ++r) {
    const auto expected = static_cast<std::int64_t>(r * cols * cols + cols * (cols - 1) / 2);
    EXPECT_EQ(row_sum(r), expected) << r;
    EXPECT_EQ(escaped(r), 0) << r;
    for (std::size_t c = 0; c < cols; ++c) ASSERT_EQ(hits(r, c), 1) << r << "," << c;
  }
}

// --- threads and backends --------------------------------------------------------------------

class ExecState : public ctrfe::exec::test::ExecStateTest {};

/// Runs a 2-thread dispatch of [0, n) on Space whose first chunk waits (up to a second) until the
/// second has started, so that both threads must take part (the pool's chunks are claimed: a
/// quick caller could otherwise take both before a sleeping worker wakes); returns the kernel
/// thread of each index and checks that no iteration ran inside an OpenMP team.
template <class Space>
std::vector<int> threads_of_two_chunks(std::size_t n) {
  View<int*> tid("tid", n), level("level", n), started("started", 2);
  parallel_for(
      "tid", RangePolicy<Space>(0, n), CTRFE_LAMBDA(tid, level, started, n)(std::size_t i) {
        __atomic_store_n(&started(i < n / 2 ? 0 : 1), 1, __ATOMIC_RELEASE);
        if (i == 0) {
          const auto t0 = std::chrono::steady_clock::now();
          while (!__atomic_load_n(&started(1), __ATOMIC_ACQUIRE) &&
                 std::chrono::steady_clock::now() - t0 < std::chrono::seconds(1)) {
          }
        }
        tid(i) = ctrfe::exec::kernel_thread();
        level(i) = omp_get_level();  // not inside an OpenMP team: the kernels' own threads
      });
  EXPECT_EQ(*std::max_element(level.data(), level.data() + n), 0);
  return std::vector<int>(tid.data(), tid.data() + n);
}

TEST_F(ExecState, OpenMPWithTwoThreadsUsesMoreThanOneThread) {
  if (omp_get_num_procs() < 2) GTEST_SKIP() << "needs at least 2 processors";
#ifdef CTRFE_KOKKOS
  GTEST_SKIP() << "kernels run on Kokkos' default space (Serial in Debian's build)";
#endif
  // Never solo (a busy machine, ctest -j2 say, would otherwise run both chunks on the caller).
  ctrfe::exec::initialize({.threads = 2, .yield_to_neighbours = false});
  constexpr std::size_t n = 1000;  // even: chunks [0, 500) and [500, 1000)
  const std::vector<int> tid = threads_of_two_chunks<OpenMP>(n);
  const std::set<int> seen(tid.begin(), tid.end());
  EXPECT_EQ(seen, (std::set<int>{0, 1}));  // both threads, no more than asked for
  // Each chunk on one thread: the static split.
  EXPECT_EQ(std::set<int>(tid.begin(), tid.begin() + n / 2).size(), 1u);
  EXPECT_EQ(std::set<int>(tid.begin() + n / 2, tid.end()).size(), 1u);
  // The default space after initialize(2) is the same dispatch.
  const std::vector<int> dtid = threads_of_two_chunks<DefaultExecutionSpace>(n);
  EXPECT_EQ(std::set<int>(dtid.begin(), dtid.end()), (std::set<int>{0, 1}));
}

TEST_F(ExecState, DispatchesRunOnTheCallerAloneWhileAnotherThreadKeepsACoreBusy) {
  // A neighbour: a thread of this process spinning (runnable, as another process's would be).
  // The pool's look at the machine's runnable threads before its first parallel dispatch sees
  // it (the caller, the spinner and any awake worker: one more than the pool's own, on as many
  // CPUs as the pool has threads) and runs the dispatch on the caller; with yield_to_neighbours =
  // false it stays on both threads. Linux procfs; elsewhere the look finds nothing and only stalls
  // send the pool solo.
  if (omp_get_num_procs() < 2) GTEST_SKIP() << "needs at least 2 processors";
#if defined(CTRFE_KOKKOS) || !defined(__linux__)
  GTEST_SKIP() << "the native pool on Linux";
#endif
  // On two CPUs of this process's own (so that one spinner oversubscribes them, however large
  // the machine); put back at the end.
  cpu_set_t before, two;
  ASSERT_EQ(sched_getaffinity(0, sizeof before, &before), 0);
  CPU_ZERO(&two);
  for (int cpu = 0, taken = 0; cpu < CPU_SETSIZE && taken < 2; ++cpu)
    if (CPU_ISSET(cpu, &before)) {
      CPU_SET(cpu, &two);
      ++taken;
    }
  if (CPU_COUNT(&two) < 2) GTEST_SKIP() << "needs 2 CPUs in the affinity mask";
  ASSERT_EQ(sched_setaffinity(0, sizeof two, &two), 0);
  std::atomic<bool> stop{false};
  std::thread spinner([&stop] {
    while (!stop.load(std::memory_order_relaxed)) {
    }
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(20));  // running by now
  ctrfe::exec::initialize(2);
  // (Solo, the first chunk's wait for the second runs out after its second: the caller runs both.)
  const std::vector<int> alone = threads_of_two_chunks<OpenMP>(1000);
  const std::set<int> solo(alone.begin(), alone.end());
  ctrfe::exec::initialize({.threads = 2, .yield_to_neighbours = false});
  const std::vector<int> both = threads_of_two_chunks<OpenMP>(1000);
  stop.store(true);
  spinner.join();
  sched_setaffinity(0, sizeof before, &before);
  EXPECT_EQ(solo, std::set<int>{0});
  EXPECT_EQ(std::set<int>(both.begin(), both.end()), (std::set<int>{0, 1}));
}

TEST_F(ExecState, FourThreadSumJoinsChunksInThreadOrder) {
  // With two partials the join order cannot show (a + b == b + a); four can. Oversubscribing
  // a smaller machine is fine: the claim is about the order, not the speed.
  ctrfe::exec::initialize(4);
  constexpr std::size_t n = 200'003;
  const double expected = chunked_reference_sum(n, kernel_threads(4), skewed_term);
  double by_default = 0.0;
  double by_openmp = 0.0;
  parallel_reduce(
      "sum4_default", RangePolicy<DefaultExecutionSpace>(0, n),
      CTRFE_LAMBDA()(std::size_t i, double& u) { u += skewed_term(i); }, by_default);
  parallel_reduce(
      "sum4_openmp", RangePolicy<OpenMP>(0, n),
      CTRFE_LAMBDA()(std::size_t i, double& u) { u += skewed_term(i); }, by_openmp);
  EXPECT_EQ(bits(by_default), bits(expected)) << by_default << " vs " << expected;
  EXPECT_EQ(bits(by_openmp), bits(expected)) << by_openmp << " vs " << expected;
}

TEST_F(ExecState, BoolReductionsLoseNoUpdateAcrossThreads) {
  // Max<bool> is "any", Min<bool> is "all". Thread 0 finds the deciding value, thread 1 does not;
  // both store their partial together, right after the loop's barrier. Storage that packs the
  // partials into one word (std::vector<bool>) races there and can drop thread 0's store. A race
  // shows only sometimes, so repeat: up to 2 s, stopping at the first lost update.
  if (omp_get_num_procs() < 2) GTEST_SKIP() << "a race needs two threads running at once";
  ctrfe::exec::initialize(2);
  using clock = std::chrono::steady_clock;
  const auto deadline = clock::now() + std::chrono::seconds(2);
  long runs = 0;
  long lost_any = 0;
  long lost_all = 0;
  while (runs < 1'000'000 && lost_any + lost_all == 0 && clock::now() < deadline) {
    bool any = false;
    bool all = true;
    parallel_reduce(
        "any", RangePolicy<OpenMP>(0, 2),
        CTRFE_LAMBDA()(std::size_t i, bool& u) { u = u || i == 0; }, Max<bool>(any));
    parallel_reduce(
        "all", RangePolicy<OpenMP>(0, 2),
        CTRFE_LAMBDA()(std::size_t i, bool& u) { u = u && i != 0; }, Min<bool>(all));
    lost_any += any ? 0 : 1;
    lost_all += all ? 1 : 0;
    ++runs;
  }
  EXPECT_EQ(lost_any, 0) << "Max<bool> lost thread 0's true after " << runs << " reductions";
  EXPECT_EQ(lost_all, 0) << "Min<bool> lost thread 0's false after " << runs << " reductions";
}

TEST_F(ExecState, DefaultSpaceAfterInitialize1RunsInTheCallingThread) {
  ctrfe::exec::initialize(1);
  constexpr std::size_t n = 1000;
  View<int*> outside("outside", n);  // iterations that ran inside an OpenMP team
  parallel_for(
      "serial_default", RangePolicy<DefaultExecutionSpace>(0, n),
      CTRFE_LAMBDA(outside)(std::size_t i) {
        outside(i) = omp_get_level() + omp_get_thread_num() + ctrfe::exec::kernel_thread();
      });
  EXPECT_EQ(*std::max_element(outside.data(), outside.data() + n), 0);
}

TEST_F(ExecState, SerialAndOpenMPOneThreadAreBitwiseIdentical) {
  ctrfe::exec::initialize(1);
  // initialize() never selects OpenMP with one thread; OpenMP::concurrency() then falls back to
  // the OpenMP default, set here (restored by the fixture).
  omp_set_num_threads(1);
  ASSERT_EQ(OpenMP::concurrency(), 1);
  constexpr std::size_t n = 300'000;
  double serial = 0.0;
  double openmp = 0.0;
  parallel_reduce(
      "serial_sum", RangePolicy<Serial>(0, n),
      CTRFE_LAMBDA()(std::size_t i, double& u) { u += term(i); }, serial);
  parallel_reduce(
      "openmp_sum", RangePolicy<OpenMP>(0, n),
      CTRFE_LAMBDA()(std::size_t i, double& u) { u += term(i); }, openmp);
  EXPECT_EQ(bits(serial), bits(openmp)) << serial << " vs " << openmp;
  double plain = 0.0;  // and both equal the plain left-to-right loop
  for (std::size_t i = 0; i < n; ++i) plain += term(i);
  EXPECT_EQ(bits(serial), bits(plain));

  int team = 0;
  parallel_reduce(
      "team", RangePolicy<OpenMP>(0, 100),
      CTRFE_LAMBDA()(std::size_t, int& u) { u = std::max(u, 1 + ctrfe::exec::kernel_thread()); },
      Max<int>(team));
  EXPECT_EQ(team, 1);
}

// --- initialize ------------------------------------------------------------------------------

class Initialize : public ctrfe::exec::test::ExecStateTest {};

TEST_F(Initialize, OneThreadSelectsSerial) {
  ctrfe::exec::initialize(2);  // from a non-default state, so the call has something to change
  ctrfe::exec::initialize(1);
  EXPECT_EQ(ctrfe::exec::default_backend(), Backend::serial);
  EXPECT_EQ(ctrfe::exec::concurrency(), 1);
  EXPECT_EQ(ctrfe::exec::backend_name(), kKokkos ? "Kokkos Serial" : "Serial");
}

TEST_F(Initialize, TwoThreadsSelectOpenMP) {
  ctrfe::exec::initialize(2);
  EXPECT_EQ(ctrfe::exec::default_backend(), Backend::openmp);
  EXPECT_EQ(ctrfe::exec::concurrency(), 2);
  EXPECT_EQ(OpenMP::concurrency(), 2);
  // Host tasks use the OpenMP threads; the kernels' backend is what backend_name() says.
  EXPECT_EQ(ctrfe::exec::backend_name(), kKokkos ? "Kokkos Serial" : "OpenMP");
}

TEST_F(Initialize, ZeroSelectsAllProcessors) {
  ctrfe::exec::initialize(0);
  // All hardware threads; by the rule for one thread, Serial on a one-processor machine.
  const Backend expected = omp_get_num_procs() > 1 ? Backend::openmp : Backend::serial;
  EXPECT_EQ(ctrfe::exec::default_backend(), expected)
      << "omp_get_num_procs() = " << omp_get_num_procs();
  EXPECT_EQ(ctrfe::exec::concurrency(), omp_get_num_procs());
  if (expected == Backend::openmp) {
    EXPECT_EQ(OpenMP::concurrency(), omp_get_num_procs());
  }
}

TEST_F(Initialize, NegativeThrowsAndKeepsTheState) {
  ctrfe::exec::initialize(2);
  EXPECT_THROW(ctrfe::exec::initialize(-1), std::invalid_argument);
  EXPECT_EQ(ctrfe::exec::default_backend(), Backend::openmp);
  EXPECT_EQ(ctrfe::exec::concurrency(), 2);
}

}  // namespace
