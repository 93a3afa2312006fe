// SPDX-License-Identifier: MIT
// Memory spaces and the kernel discipline: the checked device faults on host access to device
// data outside a dispatch or deep_copy, mirrors and deep_copy move data both ways, and what a
// kernel body may not do (allocate a View or heap memory, launch a dispatch, throw, index out of
// its View) aborts. The compile-time half (captures) is tests/core/compile_fail.
#include <gtest/gtest.h>

#include <cstddef>
#include <stdexcept>
#include <vector>

#include "core/exec/execution_space.hpp"
#include "core/exec/parallel.hpp"
#include "core/exec/view.hpp"
#include "tests/core/backend_fixture.hpp"

namespace {

namespace exec = ctrfe::exec;
using exec::HostSpace;
using exec::LayoutLeft;
using exec::LayoutRight;
using exec::RangePolicy;
using exec::View;

/// The checked device on, with `Threads` threads; the state is put back afterwards.
template <int Threads>
class CheckedDevice : public exec::test::ExecStateTest {
 protected:
  void SetUp() override {
    ExecStateTest::SetUp();
    GTEST_FLAG_SET(death_test_style, "threadsafe");  // re-executes the binary: OpenMP-safe
    exec::initialize({.threads = Threads, .checked_device = true});
  }
};
using CheckedDevice1 = CheckedDevice<1>;
using CheckedDevice2 = CheckedDevice<2>;

TEST_F(CheckedDevice2, DeviceViewsAreCheckedAndHostViewsAreNot) {
  View<double*> d("d", 10);
  View<double*, LayoutRight, HostSpace> h("h", 10);
  EXPECT_TRUE(d.is_checked_device_memory());
  EXPECT_FALSE(h.is_checked_device_memory());
  h(3) = 1.5;  // host memory: the host may touch it
  EXPECT_EQ(h(3), 1.5);
  exec::initialize(2);  // checked device off: new device Views are host memory again
  View<double*> plain("plain", 10);
  EXPECT_FALSE(plain.is_checked_device_memory());
  plain(0) = 2.0;
  EXPECT_EQ(plain(0), 2.0);
  EXPECT_TRUE(d.is_checked_device_memory());  // a View keeps the memory it was allocated in
}

TEST_F(CheckedDevice2, HostReadOfDeviceDataFaults) {
  View<double*> d("d", 100);
  EXPECT_DEATH((void)*static_cast<volatile double*>(&d(7)), "");
}

TEST_F(CheckedDevice2, HostWriteOfDeviceDataFaults) {
  View<double**> d("d", 4, 5);
  EXPECT_DEATH(d(1, 2) = 3.0, "");
}

TEST_F(CheckedDevice2, HostAccessFaultsAgainAfterADispatch) {
  View<double*> d("d", 64);
  exec::parallel_for(
      "fill", RangePolicy<>(0, 64), CTRFE_LAMBDA(d)(std::size_t i) { d(i) = double(i); });
  EXPECT_DEATH((void)*static_cast<volatile double*>(&d(5)), "");
}

TEST_F(CheckedDevice2, AnOverrunHitsTheGuardPage) {
  View<double*> d("d", 8);  // 64 bytes: the next value is the guard page's first
  exec::parallel_for(
      "in_bounds", RangePolicy<>(0, 8), CTRFE_LAMBDA(d)(std::size_t i) { d(i) = 1.0; });
  EXPECT_DEATH(
      exec::parallel_for(
          "overrun", RangePolicy<>(0, 1), CTRFE_LAMBDA(d)(std::size_t) { d.data()[8] = 1.0; }),
      "");
}

TEST_F(CheckedDevice2, KernelsAndMirrorsMoveDataBothWays) {
  constexpr std::size_t n = 1000;
  View<double*> x("x", n), y("y", n);
  const auto hx = exec::create_mirror_view(x);
  EXPECT_NE(hx.data(), x.data());  // checked device memory: the mirror is a host copy
  for (std::size_t i = 0; i < n; ++i) hx(i) = 0.5 * double(i);
  exec::deep_copy(x, hx);
  exec::parallel_for(
      "axpy", RangePolicy<>(0, n), CTRFE_LAMBDA(x, y)(std::size_t i) { y(i) = 2.0 * x(i) + 1.0; });
  double sum = 0.0;
  exec::parallel_reduce(
      "sum", RangePolicy<>(0, n), CTRFE_LAMBDA(y)(std::size_t i, double& s) { s += y(i); }, sum);
  const auto hy = exec::create_mirror_view(y);
  exec::deep_copy(hy, y);
  for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(hy(i), double(i) + 1.0) << i;
  EXPECT_EQ(sum, double(n) * double(n - 1) / 2.0 + double(n));  // exact: integers below 2^53
  exec::deep_copy(y, 4.0);                                      // a fill reaches device memory too
  exec::deep_copy(hy, y);
  EXPECT_EQ(hy(n - 1), 4.0);
}

TEST_F(CheckedDevice1, DeepCopyBetweenLayoutsAndSpaces) {
  View<int**, LayoutLeft> d("d", 3, 4);
  View<int**, LayoutRight, HostSpace> h("h", 3, 4);
  for (std::size_t i = 0; i < 3; ++i)
    for (std::size_t j = 0; j < 4; ++j) h(i, j) = int(10 * i + j);
  exec::deep_copy(d, h);  // host LayoutRight -> device LayoutLeft, element by element
  View<int**, LayoutLeft, HostSpace> back("back", 3, 4);
  exec::deep_copy(back, d);
  for (std::size_t i = 0; i < 3; ++i)
    for (std::size_t j = 0; j < 4; ++j) EXPECT_EQ(back(i, j), int(10 * i + j));
  View<int**, LayoutRight, HostSpace> wrong("wrong", 4, 3);
  EXPECT_THROW(exec::deep_copy(wrong, d), std::invalid_argument);
}

TEST_F(CheckedDevice1, DeviceMirrorOfHostDataIsDeviceMemory) {
  View<double*, LayoutRight, HostSpace> h("h", 16);
  for (std::size_t i = 0; i < 16; ++i) h(i) = double(i * i);
  const auto d = exec::create_device_mirror_view(h);
  EXPECT_TRUE(d.is_checked_device_memory());
  exec::deep_copy(d, h);
  long sum = 0;
  exec::parallel_reduce(
      "sum", RangePolicy<>(0, 16), CTRFE_LAMBDA(d)(std::size_t i, long& s) { s += long(d(i)); },
      sum);
  EXPECT_EQ(sum, 1240);  // sum of i^2, i < 16
}

class HostDevice : public exec::test::ExecStateTest {};

TEST_F(HostDevice, MirrorsOfHostAccessibleDataShareIt) {
  exec::initialize(2);
  View<double*> d("d", 8);
  const auto h = exec::create_mirror_view(d);
  EXPECT_EQ(h.data(), d.data());  // no copy on a host build: deep_copy is then a no-op
  h(2) = 7.0;
  exec::deep_copy(d, h);
  EXPECT_EQ(d(2), 7.0);
  View<double*, LayoutRight, HostSpace> hh("hh", 8);
  EXPECT_EQ(exec::create_device_mirror_view(hh).data(), hh.data());
}

// --- what a kernel body may not do ----------------------------------------------------------

TEST_F(CheckedDevice2, AViewAllocatedInAKernelAborts) {
  EXPECT_DEATH(exec::parallel_for(
                   "alloc", RangePolicy<>(0, 4),
                   CTRFE_LAMBDA()(std::size_t) {
                     View<double*> scratch("scratch", 3);
                     (void)scratch;
                   }),
               "View 'scratch' allocated inside a kernel");
}

TEST_F(CheckedDevice2, AHeapAllocationInAKernelAborts) {
  // tests/support/kernel_allocation_guard.cpp replaces operator new in this program.
  EXPECT_DEATH(exec::parallel_for(
                   "vector", RangePolicy<>(0, 4),
                   CTRFE_LAMBDA()(std::size_t i) {
                     std::vector<double> v(i + 100);
                     (void)v;
                   }),
               "heap allocation of [0-9]+ bytes inside a kernel");
}

TEST_F(CheckedDevice1, ADispatchFromAKernelAborts) {
  EXPECT_DEATH(exec::parallel_for(
                   "outer", RangePolicy<>(0, 2),
                   CTRFE_LAMBDA()(std::size_t) {
                     exec::parallel_for("inner", RangePolicy<>(0, 2),
                                        CTRFE_LAMBDA()(std::size_t){});
                   }),
               "dispatch 'inner' from inside a kernel");
}

TEST_F(CheckedDevice1, AnExceptionInAKernelTerminates) {
  EXPECT_DEATH(exec::parallel_for(
                   "throw", RangePolicy<>(0, 2),
                   CTRFE_LAMBDA()(std::size_t i) {
                     if (i == 1) throw std::runtime_error("no");
                   }),
               "");
}

TEST_F(CheckedDevice2, HostTasksDoNotOpenDeviceMemory) {
  View<double*> d("d", 4);
  EXPECT_DEATH(
      exec::host_parallel_for("host_task", 4,
                              [=](std::size_t i) { (void)*static_cast<volatile double*>(&d(i)); }),
      "");
}

}  // namespace
