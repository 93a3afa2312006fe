// SPDX-License-Identifier: MIT
// Load and time stepping (core/solvers/increment_control.hpp): the increments a sequence of
// accepted and failed steps produces, worked out by hand from the rules in the header.
#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

#include "core/solvers/increment_control.hpp"

namespace ctrfe::solvers {
namespace {

TEST(IncrementControl, HalvesOnFailureAndGrowsBackAfterEasySteps) {
  IncrementControl c(0.25, StepControl{.max_cuts = 3, .easy_iterations = 4, .grow_after = 2});
  bool last = false;
  EXPECT_EQ(c.next(0.0, 1.0, last), 0.25);
  EXPECT_FALSE(last);
  ASSERT_TRUE(c.cut(0.25));
  EXPECT_EQ(c.increment(), 0.125);
  ASSERT_TRUE(c.cut(0.125));
  EXPECT_EQ(c.increment(), 0.0625);
  c.accepted(3);  // easy, 1 in a row: not yet
  EXPECT_EQ(c.increment(), 0.0625);
  c.accepted(9);  // hard: the run of easy steps starts again
  c.accepted(2);
  EXPECT_EQ(c.increment(), 0.0625);
  c.accepted(4);  // two easy in a row: doubles
  EXPECT_EQ(c.increment(), 0.125);
  c.accepted(1);
  c.accepted(1);
  EXPECT_EQ(c.increment(), 0.25);
  c.accepted(1);
  c.accepted(1);
  EXPECT_EQ(c.increment(), 0.25);  // never above nominal
  EXPECT_EQ(c.cuts(), 2);
}

TEST(IncrementControl, GivesUpAfterMoreThanMaxCutsInARowOnly) {
  IncrementControl c(1.0, StepControl{.max_cuts = 2, .easy_iterations = 4, .grow_after = 1});
  EXPECT_TRUE(c.cut(1.0));
  EXPECT_TRUE(c.cut(0.5));
  c.accepted(10);  // an accepted step ends the run of failures
  EXPECT_EQ(c.cuts_in_row(), 0);
  EXPECT_TRUE(c.cut(0.25));
  EXPECT_TRUE(c.cut(0.125));
  EXPECT_FALSE(c.cut(0.0625));  // the third in a row
  EXPECT_EQ(c.cuts(), 5);
}

TEST(IncrementControl, TheLastStepLandsOnTheEnd) {
  // Ten steps of 0.1 from 0 sum to 0.9999999999999999 in binary floating point; the clip takes
  // what is left so that the caller lands on 1 exactly.
  IncrementControl c(0.1, StepControl{});
  double x = 0.0;
  int steps = 0;
  for (bool last = false; !last; ++steps) {
    const double h = c.next(x, 1.0, last);
    x = last ? 1.0 : x + h;
    c.accepted(1);
  }
  EXPECT_EQ(x, 1.0);
  EXPECT_EQ(steps, 10);
  // A failed clipped step halves what was tried, not the nominal increment.
  IncrementControl d(0.3, StepControl{});
  bool last = false;
  const double h = d.next(0.9, 1.0, last);
  EXPECT_TRUE(last);
  EXPECT_NEAR(h, 0.1, 1e-15);
  ASSERT_TRUE(d.cut(h));
  EXPECT_NEAR(d.increment(), 0.05, 1e-15);
}

TEST(IncrementControl, FollowPathCutsGrowsAndLandsOnTheEnd) {
  // Steps above 0.3 fail: 1 and 0.5 fail, 0.25 converges (2 iterations: easy), 0.25 again, then
  // with grow_after 2 the increment doubles to 0.5 and fails, 0.25 ... up to the end.
  IncrementControl c(1.0, StepControl{.max_cuts = 3, .easy_iterations = 4, .grow_after = 2});
  std::vector<double> tried;
  const PathOutcome out = follow_path(c, 0.0, 1.0, [&](double step, bool, int& iterations) {
    tried.push_back(step);
    iterations = 2;
    return step <= 0.3;
  });
  EXPECT_TRUE(out.completed);
  EXPECT_EQ(out.position, 1.0);
  EXPECT_EQ(tried, (std::vector<double>{1.0, 0.5, 0.25, 0.25, 0.5, 0.25, 0.25}));
  EXPECT_EQ(c.cuts(), 3);

  IncrementControl d(1.0, StepControl{.max_cuts = 2});
  const PathOutcome stuck = follow_path(d, 0.5, 1.0, [](double, bool, int& iterations) {
    iterations = 0;
    return false;
  });
  EXPECT_FALSE(stuck.completed);
  EXPECT_EQ(stuck.position, 0.5);
  EXPECT_EQ(stuck.failed_step, 0.125);  // 0.5 (clipped), 0.25, 0.125: the third in a row
}

TEST(IncrementControl, RejectsBadSettings) {
  EXPECT_THROW(IncrementControl(0.0, StepControl{}), std::invalid_argument);
  EXPECT_THROW(IncrementControl(1.0, StepControl{.max_cuts = -1}), std::invalid_argument);
  EXPECT_THROW(IncrementControl(1.0, StepControl{.grow_after = 0}), std::invalid_argument);
}

}  // namespace
}  // namespace ctrfe::solvers
