// SPDX-License-Identifier: MIT
#pragma once
/// @file increment_control.hpp
/// Load or time stepping around the Newton iteration (newton.hpp), the same for statics (a load
/// factor from 0 to 1) and dynamics (time from t0 to t_end): a nominal increment, halved when a
/// step fails (the caller restores its state and retries), doubled back towards the nominal one
/// after a run of easy steps, and given up after more than max_cuts failures in a row. The last
/// step of a range is clipped so that it ends exactly on the range's end.

#include <functional>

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

/// One try at a step of size `step` from the current position (`last`: the step ends on the
/// range's end, which the caller lands on exactly). The caller saves its state, takes the step
/// (load level or time), iterates, and restores the state if it failed. Returns whether the step
/// converged; `iterations`: the most Newton iterations one of its solves took (for the growth
/// rule).
using StepAttempt = std::function<bool(double step, bool last, int& iterations)>;

struct PathOutcome {
  bool completed = false;
  double position = 0.0;     ///< reached: the end, or the last accepted step's end
  double failed_step = 0.0;  ///< the step of the last failed try (when not completed)
};

/// Steps from `position` to `end` (load factor or time) by attempt(), cutting failed steps and
/// growing back after easy ones, until `end` (within 1e-12 of the nominal increment: no
/// round-off sliver is stepped) or a step fails more than max_cuts times in a row.
PathOutcome follow_path(IncrementControl& control, double position, double end,
                        const StepAttempt& attempt);

}  // namespace ctrfe::solvers
