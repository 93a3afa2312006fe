// SPDX-License-Identifier: MIT
// View bounds checks (CTRFE_BOUNDS_CHECK, this program only): an index out of range aborts with
// the View's label, the index, the extent and the file and line of the access, inside a kernel
// as on the host (a kernel cannot throw).
#include <gtest/gtest.h>

#include <cstddef>
#include <string>

#include "core/exec/parallel.hpp"
#include "core/exec/view.hpp"

#ifndef CTRFE_BOUNDS_CHECK
#error "test_view_bounds is built with CTRFE_BOUNDS_CHECK"
#endif

namespace {

namespace exec = ctrfe::exec;

TEST(ViewBounds, InRangeAccessesPass) {
  exec::View<double**> a("a", 3, 4);
  a(2, 3) = 1.0;
  EXPECT_EQ(a(2, 3), 1.0);
}

TEST(ViewBounds, HostAccessOutOfRangeAbortsWithFileAndLine) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  exec::View<double*> a("short", 5);
  const int line = __LINE__ + 1;
  EXPECT_DEATH((void)a(5),
               "View 'short': index 5 out of range \\[0, 5\\) in dimension 0 at .*"
               "test_view_bounds.cpp:" +
                   std::to_string(line));
}

TEST(ViewBounds, KernelAccessOutOfRangeAbortsNamingTheDimension) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  exec::View<int***> b("cube", 2, 3, 4);
  EXPECT_DEATH(
      exec::parallel_for(
          "overrun", exec::RangePolicy<>(0, 2), CTRFE_LAMBDA(b)(std::size_t i) { b(i, 3, 0) = 1; }),
      "View 'cube': index 3 out of range \\[0, 3\\) in dimension 1 at .*"
      "test_view_bounds.cpp:[0-9]+");
}

}  // namespace
