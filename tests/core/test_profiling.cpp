// SPDX-License-Identifier: MIT
// Profiling: every labelled dispatch is timed and counted; ScopedRegion phases nest with '/'.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "core/exec/execution_space.hpp"
#include "core/exec/parallel.hpp"
#include "core/exec/profiling.hpp"
#include "tests/core/backend_fixture.hpp"

namespace {

namespace profiling = ctrfe::exec::profiling;
using ctrfe::exec::Max;
using ctrfe::exec::OpenMP;
using ctrfe::exec::parallel_for;
using ctrfe::exec::parallel_reduce;
using ctrfe::exec::RangePolicy;
using ctrfe::exec::Serial;
using profiling::Record;
using profiling::ScopedRegion;

constexpr double sleep_s = 0.002;

std::optional<Record> find(const std::vector<Record>& records, const std::string& name) {
  for (const Record& r : records)
    if (r.name == name) return r;
  return std::nullopt;
}

// Measurable work: a busy loop the optimiser cannot drop, plus a 2 ms sleep in one iteration,
// which bounds the dispatch time from below.
void busy_iteration(std::size_t i, std::size_t sleeping_index) {
  volatile double sink = 0.0;
  for (int k = 0; k < 200; ++k) sink = sink + static_cast<double>(k) * 0.5;
  if (i == sleeping_index) std::this_thread::sleep_for(std::chrono::duration<double>(sleep_s));
}

void sleep_for_s(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

// The registry is process-wide and every dispatch in the program records into it: start clean.
class Profiling : public ctrfe::exec::test::ExecStateTest {
 protected:
  void SetUp() override {
    ExecStateTest::SetUp();
    profiling::reset();
    profiling::set_enabled(true);
  }
  void TearDown() override {
    profiling::set_enabled(false);
    profiling::reset();
    ExecStateTest::TearDown();
  }
};

TEST_F(Profiling, LabelledForIsCountedAndTimed) {
  for (int call = 0; call < 3; ++call)
    parallel_for(
        "prof_busy", RangePolicy<Serial>(0, 1000),
        CTRFE_LAMBDA()(std::size_t i) { busy_iteration(i, 500); });
  const auto records = profiling::kernel_records();
  ASSERT_EQ(records.size(), 1u);
  const auto busy = find(records, "prof_busy");
  ASSERT_TRUE(busy.has_value());
  EXPECT_EQ(busy->calls, 3);
  EXPECT_GT(busy->seconds, 0.0);
  EXPECT_GE(busy->seconds, 3 * sleep_s);  // one 2 ms sleep per call
  EXPECT_LT(busy->seconds, 10.0);         // and not a garbage (e.g. nanoseconds) unit
}

TEST_F(Profiling, OpenMPDispatchCountsOncePerCallNotPerThread) {
  ctrfe::exec::initialize(2);
  for (int call = 0; call < 3; ++call)
    parallel_for(
        "prof_omp", RangePolicy<OpenMP>(0, 1000),
        CTRFE_LAMBDA()(std::size_t i) { busy_iteration(i, 999); });
  const auto omp = find(profiling::kernel_records(), "prof_omp");
  ASSERT_TRUE(omp.has_value());
  EXPECT_EQ(omp->calls, 3);
  EXPECT_GE(omp->seconds, 3 * sleep_s);
}

TEST_F(Profiling, ReduceLabelsAreRecorded) {
  for (int call = 0; call < 2; ++call) {
    std::int64_t sum = 0;
    parallel_reduce(
        "prof_sum", RangePolicy<Serial>(0, 100),
        CTRFE_LAMBDA()(std::size_t i, std::int64_t & u) { u += static_cast<std::int64_t>(i); },
        sum);
    EXPECT_EQ(sum, 4950);
  }
  double mx = 0.0;
  parallel_reduce(
      "prof_max", RangePolicy<Serial>(0, 10),
      CTRFE_LAMBDA()(std::size_t i, double& u) {
        if (i == 3) sleep_for_s(sleep_s);
        u = std::max(u, static_cast<double>(i));
      },
      Max<double>(mx));
  EXPECT_EQ(mx, 9.0);
  const auto records = profiling::kernel_records();
  EXPECT_EQ(records.size(), 2u);
  const auto sum = find(records, "prof_sum");
  const auto max = find(records, "prof_max");
  ASSERT_TRUE(sum.has_value());
  ASSERT_TRUE(max.has_value());
  EXPECT_EQ(sum->calls, 2);
  EXPECT_EQ(max->calls, 1);
  EXPECT_GE(max->seconds, sleep_s);
  EXPECT_TRUE(profiling::phase_records().empty());  // dispatches are kernels, not phases
}

TEST_F(Profiling, DispatchesFromAHostTaskAreRecordedUnderTheirOwnLabel) {
  ctrfe::exec::host_parallel_for("prof_outer", 4, [](std::size_t) {
    parallel_for("prof_inner", RangePolicy<Serial>(0, 2), CTRFE_LAMBDA()(std::size_t){});
  });
  const auto records = profiling::kernel_records();
  const auto outer = find(records, "prof_outer");
  const auto inner = find(records, "prof_inner");
  ASSERT_TRUE(outer.has_value());
  ASSERT_TRUE(inner.has_value());
  EXPECT_EQ(outer->calls, 1);
  EXPECT_EQ(inner->calls, 4);
  EXPECT_GE(outer->seconds, inner->seconds);
}

TEST_F(Profiling, ScopedRegionsNestWithSlash) {
  for (int o = 0; o < 2; ++o) {
    ScopedRegion outer("outer");
    for (int i = 0; i < 3; ++i) {
      ScopedRegion inner("inner");
      sleep_for_s(sleep_s);
      if (i == 0) {
        ScopedRegion deepest("deepest");
      }
    }
  }
  {
    ScopedRegion after("after");  // the stack was popped: a top-level phase again
  }
  const auto phases = profiling::phase_records();
  ASSERT_EQ(phases.size(), 4u);
  const auto outer = find(phases, "outer");
  const auto inner = find(phases, "outer/inner");
  const auto deepest = find(phases, "outer/inner/deepest");
  const auto after = find(phases, "after");
  ASSERT_TRUE(outer.has_value());
  ASSERT_TRUE(inner.has_value());
  ASSERT_TRUE(deepest.has_value());
  ASSERT_TRUE(after.has_value());
  EXPECT_FALSE(find(phases, "inner").has_value());
  EXPECT_EQ(outer->calls, 2);
  EXPECT_EQ(inner->calls, 6);
  EXPECT_EQ(deepest->calls, 2);
  EXPECT_EQ(after->calls, 1);
  EXPECT_GE(inner->seconds, 6 * sleep_s);
  EXPECT_GE(outer->seconds, inner->seconds);         // a region contains its children
  EXPECT_TRUE(profiling::kernel_records().empty());  // phases are not kernels
}

TEST_F(Profiling, RecordsAreSortedByDescendingTime) {
  // Alphabetical (map) order is the reverse of time order, so an unsorted table shows.
  parallel_for("a_fast", RangePolicy<Serial>(0, 1), CTRFE_LAMBDA()(std::size_t){});
  parallel_for(
      "b_mid", RangePolicy<Serial>(0, 1), CTRFE_LAMBDA()(std::size_t) { sleep_for_s(0.003); });
  parallel_for(
      "c_slow", RangePolicy<Serial>(0, 1), CTRFE_LAMBDA()(std::size_t) { sleep_for_s(0.010); });
  const auto kernels = profiling::kernel_records();
  ASSERT_EQ(kernels.size(), 3u);
  EXPECT_EQ(kernels[0].name, "c_slow");
  EXPECT_EQ(kernels[1].name, "b_mid");
  EXPECT_EQ(kernels[2].name, "a_fast");
  EXPECT_TRUE(std::is_sorted(kernels.begin(), kernels.end(), [](const Record& a, const Record& b) {
    return a.seconds > b.seconds;
  }));

  { ScopedRegion a("p_a"); }
  {
    ScopedRegion b("p_b");
    sleep_for_s(sleep_s);
  }
  const auto phases = profiling::phase_records();
  ASSERT_EQ(phases.size(), 2u);
  EXPECT_EQ(phases[0].name, "p_b");
  EXPECT_EQ(phases[1].name, "p_a");
}

TEST_F(Profiling, RecordFunctionsAccumulateExactly) {
  profiling::record_kernel("k", 0.5);
  profiling::record_kernel("k", 0.25);
  profiling::record_phase("p", 1.5);
  const auto k = find(profiling::kernel_records(), "k");
  const auto p = find(profiling::phase_records(), "p");
  ASSERT_TRUE(k.has_value());
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(k->seconds, 0.75);  // exact in binary
  EXPECT_EQ(k->calls, 2);
  EXPECT_EQ(p->seconds, 1.5);
  EXPECT_EQ(p->calls, 1);
  EXPECT_FALSE(find(profiling::phase_records(), "k").has_value());
}

TEST_F(Profiling, ResetEmptiesBothTables) {
  parallel_for("prof_gone", RangePolicy<Serial>(0, 10), CTRFE_LAMBDA()(std::size_t){});
  { ScopedRegion r("phase_gone"); }
  ASSERT_FALSE(profiling::kernel_records().empty());
  ASSERT_FALSE(profiling::phase_records().empty());
  profiling::reset();
  EXPECT_TRUE(profiling::kernel_records().empty());
  EXPECT_TRUE(profiling::phase_records().empty());
  // Counting starts again from zero after a reset.
  parallel_for("prof_gone", RangePolicy<Serial>(0, 10), CTRFE_LAMBDA()(std::size_t){});
  const auto again = find(profiling::kernel_records(), "prof_gone");
  ASSERT_TRUE(again.has_value());
  EXPECT_EQ(again->calls, 1);
}

}  // namespace
