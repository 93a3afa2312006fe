// SPDX-License-Identifier: MIT
#include "core/solvers/increment_control.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ctrfe::solvers {

IncrementControl::IncrementControl(double nominal, const StepControl& control)
    : nominal_(nominal), control_(control), increment_(nominal) {
  if (!(nominal > 0.0) || !std::isfinite(nominal))
    throw std::invalid_argument("IncrementControl: the nominal increment must be > 0");
  if (control.max_cuts < 0 || control.grow_after < 1)
    throw std::invalid_argument("IncrementControl: max_cuts >= 0 and grow_after >= 1 needed");
}

double IncrementControl::next(double position, double end, bool& last) const {
  const double left = end - position;
  last = left <= increment_ * (1.0 + 1e-9);
  return last ? left : increment_;
}

void IncrementControl::accepted(int iterations) {
  cuts_in_row_ = 0;
  easy_ = iterations <= control_.easy_iterations ? easy_ + 1 : 0;
  if (easy_ >= control_.grow_after && increment_ < nominal_) {
    increment_ = std::min(2.0 * increment_, nominal_);
    easy_ = 0;
  }
}

bool IncrementControl::cut(double tried) {
  ++cuts_;
  ++cuts_in_row_;
  easy_ = 0;
  if (cuts_in_row_ > control_.max_cuts) return false;
  increment_ = 0.5 * tried;
  return true;
}

PathOutcome follow_path(IncrementControl& control, double position, double end,
                        const StepAttempt& attempt) {
  PathOutcome out;
  out.position = position;
  const double sliver = 1e-12 * control.nominal();
  while (out.position < end - sliver) {
    bool last = false;
    const double step = control.next(out.position, end, last);
    int iterations = 0;
    if (attempt(step, last, iterations)) {
      out.position = last ? end : out.position + step;
      control.accepted(iterations);
      continue;
    }
    out.failed_step = step;
    if (!control.cut(step)) return out;
  }
  out.completed = true;
  return out;
}

}  // namespace ctrfe::solvers
