// SPDX-License-Identifier: MIT
#include "core/solvers/newton.hpp"

#include <algorithm>
#include <cmath>

namespace ctrfe::solvers {

void newton_iterate(NewtonProblem& problem, const NewtonSettings& settings, NewtonOutcome& out) {
  out.converged = false;
  out.iterations = 0;
  out.residuals.clear();
  out.constraints.clear();
  out.smallest_step = 1.0;
  out.why.clear();
  // The fraction of the last correction the iterate holds (of the guess's, at the first).
  double applied = problem.guess_fraction();
  for (int it = 0;; ++it) {
    out.iterations = it;
    NewtonMeasure m;
    bool admitted = problem.evaluate(m);
    const bool can_retreat = it > 0 || applied > 0.0;
    for (int b = 0; !admitted && can_retreat && b < settings.max_backtracks; ++b) {
      applied *= 0.5;
      problem.retreat(applied);
      admitted = problem.evaluate(m);
    }
    if (!admitted && it == 0 && applied > 0.0) {
      // Last, the guess's origin itself: admitted when it was evaluated.
      problem.retreat(applied);
      applied = 0.0;
      admitted = problem.evaluate(m);
    }
    if (!admitted) {
      const std::string reason = problem.rejection();
      out.why = "the system rejected the configuration (evaluate returned false" +
                (reason.empty() ? std::string() : ": " + reason) + ")" +
                (it > 0 ? " after " + std::to_string(settings.max_backtracks) +
                              " halvings of the correction"
                        : std::string());
      return;
    }
    out.residuals.push_back(m.relative());
    out.constraints.push_back(m.constraint);
    if (!std::isfinite(m.norm) || !std::isfinite(m.constraint)) {
      out.why = "non-finite residual";
      return;
    }
    if (problem.converged(m)) {
      out.converged = true;
      return;
    }
    if (it == settings.max_iterations) {
      out.why =
          "no convergence in " + std::to_string(settings.max_iterations) + " Newton iterations";
      return;
    }
    std::string why;
    if (!problem.solve(why)) {
      out.why = "linear solve failed: " + why;
      return;
    }
    double step = problem.admissible_step();
    if (!(step > 0.0)) {
      out.why = "the system admits no step along the correction";
      return;
    }
    const int halvings = problem.search_halvings(m);
    for (int trial = 0;; ++trial) {
      problem.place(step);
      if (trial >= halvings || problem.acceptable(step, m)) break;
      step *= 0.5;
    }
    problem.commit(step);
    applied = step;
    out.smallest_step = std::min(out.smallest_step, step);
  }
}

}  // namespace ctrfe::solvers
