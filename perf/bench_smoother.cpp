// SPDX-License-Identifier: MIT
/// @file bench_smoother.cpp
/// The ring block-Jacobi smoother of the peer tube's two-level preconditioner, alone: 121 SPD
/// blocks of 80 x 80 (16 nodes x 5 DOF a ring, 9,680 rows) and a coupling A P dense over 13
/// columns a block (the shape tube_turn's A P has: 129,120 values, 1,614 slots), 1 thread.
///
///   build/perf/bench_smoother --benchmark_repetitions=5
///   --benchmark_enable_random_interleaving=true
///
/// - BM_Factor: VariableBlockJacobi::update (the Cholesky of every block, n^3 / 3 flops each).
/// - BM_Apply/<storage>: z = S r, 2 n^2 flops a block: 0 the packed factor (two triangular
///   sweeps), 1 the same in single precision, 2 the inverse (one mat-vec).
/// - BM_ApplyDeflated/0: z = S (r - A y) in one pass; /1 with the restriction A^T z fused in.
/// Counters: flop_per_s, and byte_per_s for the applies (the factor and A P read once, r and z).
/// Compare with bench_machine's peaks (perf/baseline_machine.json) for the fraction of the
/// machine.

#include <benchmark/benchmark.h>

#include <Eigen/Dense>
#include <random>
#include <vector>

#include "core/exec/execution_space.hpp"
#include "core/solvers/block_columns.hpp"
#include "core/solvers/two_level.hpp"

namespace {

using namespace ctrfe;
using solvers::BlockStorage;
using solvers::VariableBlockJacobi;

constexpr std::size_t kBlocks = 121, kBlockSize = 80, kCoupled = 13;

struct Smoother {
  std::vector<std::size_t> offsets;
  exec::View<double*> values;
  solvers::BlockColumns coupling;
  solvers::Vector r, y, z, slots;
};

Smoother make_smoother() {
  Smoother s;
  for (std::size_t k = 0; k <= kBlocks; ++k) s.offsets.push_back(k * kBlockSize);
  s.values = exec::View<double*>("values", solvers::packed_block_size(s.offsets));
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const auto m = Eigen::Index(kBlockSize);
  for (std::size_t k = 0; k < kBlocks; ++k) {
    const Eigen::MatrixXd g = Eigen::MatrixXd::NullaryExpr(m, m, [&] { return u(gen); });
    Eigen::Map<Eigen::MatrixXd>(s.values.data() + k * kBlockSize * kBlockSize, m, m) =
        g * g.transpose() + double(m) * Eigen::MatrixXd::Identity(m, m);
  }
  // Block k couples to coarse columns 6 (k / 4) - 3 .. + 9: the stations of its neighbourhood.
  const auto nc = Eigen::Index(6 * (kBlocks / 4 + 2));
  std::vector<Eigen::Triplet<double>> t;
  for (std::size_t k = 0; k < kBlocks; ++k) {
    const auto c0 = std::max<Eigen::Index>(0, Eigen::Index(6 * (k / 4)) - 3);
    for (std::size_t i = 0; i < kBlockSize; ++i)
      for (Eigen::Index c = c0; c < std::min(nc, c0 + Eigen::Index(kCoupled)); ++c)
        t.emplace_back(Eigen::Index(k * kBlockSize + i), c, u(gen));
  }
  solvers::CsrMatrix a(Eigen::Index(kBlocks * kBlockSize), nc);
  a.setFromTriplets(t.begin(), t.end());
  a.makeCompressed();
  s.coupling = solvers::block_columns(a, s.offsets, "coupling");
  const std::size_t n = kBlocks * kBlockSize;
  s.r = solvers::Vector("r", n);
  s.z = solvers::Vector("z", n);
  s.y = solvers::Vector("y", std::size_t(nc));
  s.slots = solvers::Vector("slots", s.coupling.num_slots());
  for (std::size_t i = 0; i < n; ++i) s.r(i) = u(gen);
  for (std::size_t i = 0; i < s.y.size(); ++i) s.y(i) = u(gen);
  return s;
}

constexpr double kFactorFlops = double(kBlocks) * kBlockSize * kBlockSize * kBlockSize / 3.0;
constexpr double kSolveFlops = double(kBlocks) * 2.0 * kBlockSize * kBlockSize;
constexpr double kFactorBytes = double(kBlocks) * kBlockSize * (kBlockSize + 1) / 2.0 * 8.0;

void BM_Factor(benchmark::State& state) {
  exec::initialize(1);
  Smoother s = make_smoother();
  VariableBlockJacobi<> m(s.offsets, s.values, BlockStorage::factor);
  for (auto _ : state) m.update(s.values);
  state.counters["flop_per_s"] =
      benchmark::Counter(kFactorFlops, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_Apply(benchmark::State& state) {
  exec::initialize(1);
  Smoother s = make_smoother();
  const auto storage = static_cast<BlockStorage>(state.range(0));
  const VariableBlockJacobi<> m(s.offsets, s.values, storage);
  for (auto _ : state) m.apply(s.r, s.z);
  state.counters["flop_per_s"] =
      benchmark::Counter(kSolveFlops, benchmark::Counter::kIsIterationInvariantRate);
  const double stored = storage == BlockStorage::inverse         ? 2.0 * kFactorBytes
                        : storage == BlockStorage::factor_single ? kFactorBytes / 2.0
                                                                 : kFactorBytes;
  state.counters["byte_per_s"] = benchmark::Counter(stored + 16.0 * double(s.r.size()),
                                                    benchmark::Counter::kIsIterationInvariantRate);
}

void BM_ApplyDeflated(benchmark::State& state) {
  exec::initialize(1);
  Smoother s = make_smoother();
  const VariableBlockJacobi<> m(s.offsets, s.values, BlockStorage::factor);
  const bool restrict_too = state.range(0) != 0;
  const solvers::Vector none;
  for (auto _ : state) m.apply_deflated(s.r, s.coupling, s.y, s.z, restrict_too ? s.slots : none);
  const double coupling = double(s.coupling.val.size());
  state.counters["flop_per_s"] =
      benchmark::Counter(kSolveFlops + (restrict_too ? 4.0 : 2.0) * coupling,
                         benchmark::Counter::kIsIterationInvariantRate);
  state.counters["byte_per_s"] =
      benchmark::Counter(kFactorBytes + 8.0 * coupling + 16.0 * double(s.r.size()),
                         benchmark::Counter::kIsIterationInvariantRate);
}

}  // namespace

BENCHMARK(BM_Factor)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Apply)
    ->Arg(int(BlockStorage::factor))
    ->Arg(int(BlockStorage::factor_single))
    ->Arg(int(BlockStorage::inverse))
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ApplyDeflated)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
