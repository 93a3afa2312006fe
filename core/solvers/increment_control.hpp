// SPDX-License-Identifier: MIT
#pragma once
/// @file increment_control.hpp
/// Load or time stepping around the Newton iteration (newton.hpp), the same for statics (a load
/// factor from 0 to 1) and dynamics (time from t0 to t_end): a nominal increment, halved when a
/// step fails (the caller restores its state and retries), doubled back towards the nominal one
/// after a run of easy steps, and given up after more than max_cuts failures in a row. The last
/// step of a range is clipped so that it ends exactly on the range's end.

namespace ctrfe::solvers {

struct StepControl {
  int max_cuts = 8;         ///< halvings in a row before the run fails
  int easy_iterations = 4;  ///< a step whose Newton solves all take <= this many is easy
  int grow_after = 2;       ///< easy steps in a row before the increment doubles (to nominal)
};

class IncrementControl {
 public:
  /// nominal > 0: the first and the largest increment.
  IncrementControl(double nominal, const StepControl& control);

  /// The next step from `position` towards `end`: the current increment, or what is left of the
  /// range where that is at most (1 + 1e-9) times the increment (`last` set: the caller lands on
  /// `end` itself, not on position + step, so that no round-off sliver is left).
  double next(double position, double end, bool& last) const;
  /// The step just tried was accepted; its Newton solves took at most `iterations` each.
  void accepted(int iterations);
  /// The step of size `tried` failed: the increment becomes tried / 2. False when that makes more
  /// than max_cuts failures in a row (the run gives up).
  bool cut(double tried);

  double increment() const { return increment_; }
  double nominal() const { return nominal_; }
  int cuts_in_row() const { return cuts_in_row_; }
  long cuts() const { return cuts_; }  ///< all failures so far
  const StepControl& control() const { return control_; }

 private:
  double nominal_;
  StepControl control_;
  double increment_;
  int easy_ = 0;  // easy steps in a row
  int cuts_in_row_ = 0;
  long cuts_ = 0;
};

}  // namespace ctrfe::solvers
