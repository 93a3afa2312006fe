// SPDX-License-Identifier: MIT
/// @file bench_machine.cpp
/// Google Benchmark of this machine's own limits, the yardsticks that kernel benchmarks quote
/// "fraction of peak" and "fraction of bandwidth" against (perf/README.md, "Machine limits").
///
/// - BM_PeakFma/threads:{1,2}: double-precision FLOP/s of independent AVX2 FMA chains (ymm).
/// - BM_PeakFmaScalar, BM_PeakFmaAvx512, BM_PeakMulAddSse2 /threads:{1,2}: the same with scalar
///   FMA, with AVX-512 FMA (the machine's real peak where it has AVX-512), and with the separate
///   128-bit multiply and add that code built for plain x86-64 (the project's default) can use.
/// - BM_CoreClock/threads:{1,2}: the running core clock, from a chain of dependent integer adds;
///   the VM exposes no counters and /proc/cpuinfo shows the nominal (TSC) frequency only.
/// - BM_StreamCopy, BM_StreamTriad /threads:{1,2}: STREAM Copy and Triad on 3 x 64 MiB.
///
/// The wide kernels are compiled for their ISA with target attributes and registered only where
/// __builtin_cpu_supports says the CPU has it, so the binary itself stays plain x86-64 and runs on
/// any x86-64 CI machine. All benchmarks use real time: the default CPU time is the main thread's
/// only. Threads come from the project's own backend (exec::initialize + exec::parallel_for), so
/// the 2-thread numbers include whatever that backend costs.

#include <benchmark/benchmark.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "core/exec/execution_space.hpp"
#include "core/exec/parallel.hpp"

#if defined(__x86_64__)
#include <immintrin.h>

namespace {

namespace exec = ctrfe::exec;

// ---------------------------------------------------------------------------------------------
// Peak FLOP/s
//
// Each kernel runs K independent chains acc_k <- acc_k * m + a. A chain can issue one FMA per FMA
// latency (4 cycles on current x86 cores); with 2 FMA pipes, at least 2 x 4 = 8 chains are needed
// to keep both busy. K is larger than that so that a longer latency or a third pipe would still be
// covered, but small enough that every chain stays in a register (16 ymm/xmm registers, 32 zmm).
// m < 1 makes every chain converge to a / (1 - m) = 1: no overflow and no denormals, which would
// take a slow microcode path. m is not 1 so that the compiler cannot turn the FMA into an add.

constexpr double kMul = 1.0 - 1.0 / 1048576.0;
constexpr double kAdd = 1.0 / 1048576.0;
constexpr int kAccYmm = 12;  // + m + a = 14 of 16 ymm registers
constexpr int kAccXmm = 12;  // scalar and SSE2: the same 16 registers
constexpr int kAccZmm = 24;  // + m + a = 26 of 32 zmm registers

/// Chain steps per kernel call: about 1-3 ms per call at 2-4 GHz, long against the dispatch.
constexpr std::int64_t kSteps = std::int64_t{1} << 20;

__attribute__((target("avx2,fma"))) double fma_chains_avx2(std::int64_t steps, double x0) {
  const __m256d m = _mm256_set1_pd(kMul);
  const __m256d a = _mm256_set1_pd(kAdd);
  __m256d acc[kAccYmm];
  for (int k = 0; k < kAccYmm; ++k) acc[k] = _mm256_set1_pd(x0 + k);
  for (std::int64_t i = 0; i < steps; ++i) {
    // Fully unrolled, so that the array is scalarised into registers (checked with objdump: the
    // loop body is 12 vfmadd on ymm and no load or store).
#pragma GCC unroll 32
    for (int k = 0; k < kAccYmm; ++k) acc[k] = _mm256_fmadd_pd(acc[k], m, a);
  }
  __m256d s = acc[0];
  for (int k = 1; k < kAccYmm; ++k) s = _mm256_add_pd(s, acc[k]);
  alignas(32) double lanes[4];
  _mm256_store_pd(lanes, s);
  return lanes[0] + lanes[1] + lanes[2] + lanes[3];
}

__attribute__((target("avx512f"))) double fma_chains_avx512(std::int64_t steps, double x0) {
  const __m512d m = _mm512_set1_pd(kMul);
  const __m512d a = _mm512_set1_pd(kAdd);
  __m512d acc[kAccZmm];
  for (int k = 0; k < kAccZmm; ++k) acc[k] = _mm512_set1_pd(x0 + k);
  for (std::int64_t i = 0; i < steps; ++i) {
#pragma GCC unroll 32
    for (int k = 0; k < kAccZmm; ++k) acc[k] = _mm512_fmadd_pd(acc[k], m, a);
  }
  __m512d s = acc[0];
  for (int k = 1; k < kAccZmm; ++k) s = _mm512_add_pd(s, acc[k]);
  // Not _mm512_reduce_add_pd: GCC 12's header trips its own -Wuninitialized (_mm256_undefined_pd).
  alignas(64) double lanes[8];
  _mm512_store_pd(lanes, s);
  double sum = 0.0;
  for (double v : lanes) sum += v;
  return sum;
}

/// Scalar FMA on the low lane of xmm registers. Written with _mm_fmadd_sd, not std::fma on doubles:
/// GCC's SLP vectoriser packs 12 scalar double chains into 3 ymm FMAs, and this would measure
/// BM_PeakFma again; it leaves intrinsics on vector types alone.
__attribute__((target("fma"))) double fma_chains_scalar(std::int64_t steps, double x0) {
  const __m128d m = _mm_set_sd(kMul);
  const __m128d a = _mm_set_sd(kAdd);
  __m128d acc[kAccXmm];
  for (int k = 0; k < kAccXmm; ++k) acc[k] = _mm_set_sd(x0 + k);
  for (std::int64_t i = 0; i < steps; ++i) {
#pragma GCC unroll 32
    for (int k = 0; k < kAccXmm; ++k) acc[k] = _mm_fmadd_sd(acc[k], m, a);
  }
  double s = 0.0;
  for (int k = 0; k < kAccXmm; ++k) s += _mm_cvtsd_f64(acc[k]);
  return s;
}

/// Plain x86-64 (SSE2, no FMA): what the project's kernels can reach as they are built today.
/// A chain step is a dependent mulpd then addpd (2 x 2 flops); the multiplies and the adds go to
/// different pipes, so at best 2 multiplies and 2 adds per cycle.
double mul_add_chains_sse2(std::int64_t steps, double x0) {
  const __m128d m = _mm_set1_pd(kMul);
  const __m128d a = _mm_set1_pd(kAdd);
  __m128d acc[kAccXmm];
  for (int k = 0; k < kAccXmm; ++k) acc[k] = _mm_set1_pd(x0 + k);
  for (std::int64_t i = 0; i < steps; ++i) {
#pragma GCC unroll 32
    for (int k = 0; k < kAccXmm; ++k) acc[k] = _mm_add_pd(_mm_mul_pd(acc[k], m), a);
  }
  __m128d s = acc[0];
  for (int k = 1; k < kAccXmm; ++k) s = _mm_add_pd(s, acc[k]);
  alignas(16) double lanes[2];
  _mm_store_pd(lanes, s);
  return lanes[0] + lanes[1];
}

/// One result per thread, each on its own cache line: the threads write them once per call, and
/// sharing a line would add coherence traffic to a benchmark that should have none.
struct alignas(64) Slot {
  double value = 0.0;
};

using ChainKernel = double (*)(std::int64_t, double);

/// Each of `threads` threads (one parallel_for index each, static schedule) runs its own chains.
/// flops_per_step: flops of one step of all chains of one thread.
void bm_peak(benchmark::State& state, int threads, ChainKernel kernel, double flops_per_step) {
  exec::initialize({.threads = threads, .yield_to_neighbours = false});  // as asked, always
  const auto nt = static_cast<std::size_t>(threads);
  std::vector<Slot> out(nt);
  for (auto _ : state) {
    exec::host_parallel_for("bench_machine/peak", nt, [&](std::size_t t) {
      out[t].value = kernel(kSteps, 1.0 + static_cast<double>(t));
    });
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  const double flops = static_cast<double>(state.iterations()) * static_cast<double>(threads) *
                       static_cast<double>(kSteps) * flops_per_step;
  state.counters["flop_per_s"] = benchmark::Counter(flops, benchmark::Counter::kIsRate);
  exec::initialize(1);
}

// ---------------------------------------------------------------------------------------------
// Core clock
//
// A dependent integer add has a latency of one cycle on every x86 core of the last 20 years and
// cannot be eliminated by register renaming (unlike a mov), so a chain of n adds takes n cycles:
// n / time is the clock the core actually runs at, boost included. The chain is written in asm so
// that the compiler cannot fold it into one add.

constexpr std::int64_t kClockSteps = std::int64_t{1} << 22;
constexpr int kAddsPerStep = 16;

std::uint64_t add_chain(std::int64_t steps, std::uint64_t x) {
  for (std::int64_t i = 0; i < steps; ++i) {
    __asm__ volatile(
        "add $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\t"
        "add $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\t"
        "add $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\t"
        "add $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\tadd $1, %0"
        : "+r"(x));
  }
  return x;
}

struct alignas(64) USlot {
  std::uint64_t value = 0;
};

void bm_core_clock(benchmark::State& state, int threads) {
  exec::initialize({.threads = threads, .yield_to_neighbours = false});  // as asked, always
  const auto nt = static_cast<std::size_t>(threads);
  std::vector<USlot> out(nt);
  for (auto _ : state) {
    exec::host_parallel_for("bench_machine/clock", nt,
                            [&](std::size_t t) { out[t].value = add_chain(kClockSteps, t); });
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  // Cycles of one thread: with 2 threads this is the clock each core holds while both run.
  const double cycles =
      static_cast<double>(state.iterations()) * static_cast<double>(kClockSteps) * kAddsPerStep;
  state.counters["cycle_per_s"] = benchmark::Counter(cycles, benchmark::Counter::kIsRate);
  exec::initialize(1);
}

// ---------------------------------------------------------------------------------------------
// STREAM
//
// Three arrays of 64 MiB, 8 Mi doubles each, 192 MiB in all: far beyond any last-level cache this
// code will meet (32 MiB per CCD on the EPYC of perf/README.md), so every pass streams from DRAM.
// Bytes are counted as STREAM counts them: the bytes the kernel names, Copy 16 and Triad 24 per
// element. The write-allocate read of the destination line that an ordinary store causes is NOT
// counted (the DRAM traffic is then 24 and 32 bytes per element, 3/2 and 4/3 of the figure).

constexpr std::size_t kStreamBytes = std::size_t{64} << 20;
constexpr std::size_t kStreamN = kStreamBytes / sizeof(double);
constexpr double kTriadScalar = 3.0;

struct FreeDeleter {
  void operator()(void* p) const { std::free(p); }
};

/// The three arrays live in one block, each 1088 bytes (17 lines) further from a 4 KiB boundary
/// than the one before. A load whose low 12 address bits match an older store in flight waits for
/// it (4K aliasing), which would slow the kernel for a reason that is not bandwidth. With these
/// offsets a[i], b[i] and c[i] never match, and the nearest later load that matches the store to
/// a[i] is b[i + 376] or c[i + 240], further ahead than the stores a core keeps in flight. STREAM
/// gets the same from its array sizes.
class StreamArrays {
 public:
  /// Allocates fresh pages and first-touches them with the same parallel_for over [0, n) (static
  /// schedule) that the kernels use, so each page is first written by the thread that streams it.
  /// On one NUMA node this changes nothing; on several it decides where the pages live.
  explicit StreamArrays(int threads) : threads_(threads) {
    exec::initialize({.threads = threads, .yield_to_neighbours = false});  // as asked, always
    constexpr std::size_t stride = kStreamBytes + 1088;
    // 2 MiB alignment: the block starts on a huge-page boundary, so the layout does not depend on
    // where malloc happens to place it; glibc maps a block this large with mmap, so the pages are
    // new and untouched. aligned_alloc wants the size as a multiple of the alignment.
    constexpr std::size_t align = std::size_t{2} << 20;
    constexpr std::size_t size = (3 * stride + align - 1) / align * align;
    void* p = std::aligned_alloc(align, size);
    if (p == nullptr) return;
    block_.reset(p);
    auto* base = static_cast<unsigned char*>(p);
    a_ = reinterpret_cast<double*>(base);
    b_ = reinterpret_cast<double*>(base + stride);
    c_ = reinterpret_cast<double*>(base + 2 * stride);
    double* a = a_;
    double* b = b_;
    double* c = c_;
    exec::host_parallel_for("bench_machine/first_touch", kStreamN, [=](std::size_t i) {
      a[i] = 0.0;
      b[i] = 1.0;
      c[i] = 2.0;
    });
  }
  bool ok() const { return block_ != nullptr; }
  int threads() const { return threads_; }
  double* a() const { return a_; }
  double* b() const { return b_; }
  double* c() const { return c_; }

 private:
  int threads_;
  std::unique_ptr<void, FreeDeleter> block_;
  double* a_ = nullptr;
  double* b_ = nullptr;
  double* c_ = nullptr;
};

/// One set of arrays for the whole program, made again when the thread count changes so that
/// the first touch always matches the partition of the benchmark that streams them.
StreamArrays& stream_arrays(int threads) {
  static std::unique_ptr<StreamArrays> arrays;
  if (!arrays || arrays->threads() != threads) {
    arrays.reset();  // return the old 192 MiB before taking the new
    arrays = std::make_unique<StreamArrays>(threads);
  }
  return *arrays;
}

enum class StreamKernel { copy, triad };

void bm_stream(benchmark::State& state, int threads, StreamKernel kernel) {
  StreamArrays& arr = stream_arrays(threads);
  if (!arr.ok()) {
    state.SkipWithError("cannot allocate the STREAM arrays");
    return;
  }
  exec::initialize({.threads = threads, .yield_to_neighbours = false});  // as asked, always
  double* a = arr.a();
  const double* b = arr.b();
  const double* c = arr.c();
  const double s = kTriadScalar;
  // Both kernels write a only, from b and c that never change: every pass does the same work and
  // the result can be checked at the end. The per-element lambda is the project's ordinary way to
  // write a kernel; GCC vectorises the loop it is inlined into (SSE2 movupd/mulpd/addpd).
  for (auto _ : state) {
    if (kernel == StreamKernel::copy)
      exec::host_parallel_for("bench_machine/copy", kStreamN, [=](std::size_t i) { a[i] = b[i]; });
    else
      exec::host_parallel_for("bench_machine/triad", kStreamN,
                              [=](std::size_t i) { a[i] = b[i] + s * c[i]; });
    benchmark::ClobberMemory();
  }
  const double expect = kernel == StreamKernel::copy ? 1.0 : 1.0 + s * 2.0;
  if (a[0] != expect || a[kStreamN / 2] != expect || a[kStreamN - 1] != expect)
    state.SkipWithError("STREAM result check failed");
  const double bytes_per_elem = kernel == StreamKernel::copy ? 16.0 : 24.0;
  const double bytes =
      static_cast<double>(state.iterations()) * static_cast<double>(kStreamN) * bytes_per_elem;
  state.counters["byte_per_s"] = benchmark::Counter(bytes, benchmark::Counter::kIsRate);
  exec::initialize(1);
}

// ---------------------------------------------------------------------------------------------

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  std::string model = "unknown", family, number;
  while (std::getline(in, line)) {
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    const std::string key = line.substr(0, line.find_last_not_of(" \t", colon - 1) + 1);
    const std::string value = colon + 2 <= line.size() ? line.substr(colon + 2) : "";
    if (key == "model name") model = value;
    if (key == "cpu family") family = value;
    if (key == "model") number = value;
    if (key == "processor" && value != "0") break;  // the first processor describes them all
  }
  return model + " (family " + family + ", model " + number + ")";
}

void register_all() {
  const bool has_fma = __builtin_cpu_supports("fma");
  const bool has_avx2 = __builtin_cpu_supports("avx2") && has_fma;
  const bool has_avx512 = __builtin_cpu_supports("avx512f");
  benchmark::AddCustomContext("cpu_model", cpu_model());
  benchmark::AddCustomContext("isa", std::string("sse2") + (has_fma ? " fma" : "") +
                                         (has_avx2 ? " avx2" : "") +
                                         (has_avx512 ? " avx512f" : ""));
  benchmark::AddCustomContext("stream_array_mib", std::to_string(kStreamBytes >> 20));

  struct Peak {
    const char* name;
    bool supported;
    ChainKernel kernel;
    double flops_per_step;  // chains x lanes x 2 (an FMA, or a multiply and an add)
  };
  const Peak peaks[] = {
      {"BM_PeakFma", has_avx2, fma_chains_avx2, kAccYmm * 4 * 2.0},
      {"BM_PeakFmaScalar", has_fma, fma_chains_scalar, kAccXmm * 1 * 2.0},
      {"BM_PeakFmaAvx512", has_avx512, fma_chains_avx512, kAccZmm * 8 * 2.0},
      {"BM_PeakMulAddSse2", true, mul_add_chains_sse2, kAccXmm * 2 * 2.0},
  };
  for (const Peak& p : peaks) {
    if (!p.supported) {
      std::fprintf(stderr, "bench_machine: %s skipped, the CPU lacks its ISA\n", p.name);
      continue;
    }
    for (int threads : {1, 2})
      benchmark::RegisterBenchmark(
          (std::string(p.name) + "/threads:" + std::to_string(threads)).c_str(),
          [p, threads](benchmark::State& s) { bm_peak(s, threads, p.kernel, p.flops_per_step); })
          ->UseRealTime()
          ->Unit(benchmark::kMillisecond);
  }
  for (int threads : {1, 2})
    benchmark::RegisterBenchmark(("BM_CoreClock/threads:" + std::to_string(threads)).c_str(),
                                 [threads](benchmark::State& s) { bm_core_clock(s, threads); })
        ->UseRealTime()
        ->Unit(benchmark::kMillisecond);
  for (StreamKernel k : {StreamKernel::copy, StreamKernel::triad})
    for (int threads : {1, 2})
      benchmark::RegisterBenchmark(
          (std::string(k == StreamKernel::copy ? "BM_StreamCopy" : "BM_StreamTriad") +
           "/threads:" + std::to_string(threads))
              .c_str(),
          [threads, k](benchmark::State& s) { bm_stream(s, threads, k); })
          ->UseRealTime()
          ->Unit(benchmark::kMillisecond);
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  register_all();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

#else  // not x86-64

int main() {
  std::fprintf(stderr, "bench_machine: the kernels are written for x86-64; nothing to run here\n");
  return 0;
}

#endif
