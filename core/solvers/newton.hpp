// SPDX-License-Identifier: MIT
#pragma once
/// @file newton.hpp
/// The one Newton-Raphson iteration of ctrfe, shared by the shell statics, the tube-pair statics
/// and every sub-step of the time integrator (DESIGN.md section 8). The problem keeps the iterate,
/// its residual R and tangent K, and solves K delta = -R; this file owns the order of the steps,
/// the iteration limit, the moves along delta (a first fraction the problem admits, then a
/// halving search the problem judges) and the diagnosis of a failure. Load or time stepping
/// around it is IncrementControl (increment_control.hpp).
///
/// One iteration, from the iterate u_k:
///   1. evaluate R(u_k) (and K). Where the problem rejects u_k (a contact gap closed through), u
///      moves back along the last correction, halving it, up to max_backtracks times (at u_0:
///      along the guess's correction, guess_fraction(), then onto its admitted origin);
///   2. record ||R|| / scale; stop on a non-finite residual or constraint measure, on the
///      problem's convergence test, or at max_iterations corrections;
///   3. solve K delta = -R;
///   4. s = admissible_step() (a barrier keeps its gaps open; 1 for most), then the search: try
///      u_k + s delta, and while the problem finds the trial unacceptable (a line search's
///      residual did not fall, a penetration), halve s, at most search_halvings() times — the
///      last trial is kept unjudged, so that Newton goes on from there;
///   5. commit u_{k+1} = u_k + s delta.

#include <string>
#include <vector>

namespace ctrfe::solvers {

/// A residual's size at an iterate: converged is the problem's own test of it.
struct NewtonMeasure {
  double norm = 0.0;        ///< ||R|| in the problem's norm
  double scale = 1.0;       ///< the force scale it is judged against (relative = norm / scale)
  double constraint = 0.0;  ///< a second measure that must be finite (max |w| of contact), or 0
  double relative() const { return scale > 0.0 ? norm / scale : norm; }
};

/// What the iteration asks of the problem it solves.
class NewtonProblem {
 public:
  virtual ~NewtonProblem() = default;
  /// R (and K) at the current iterate. False where the configuration is rejected.
  virtual bool evaluate(NewtonMeasure& m) = 0;
  /// Why the last evaluate() rejected its configuration (may be empty).
  virtual std::string rejection() const { return {}; }
  /// Is the last evaluation converged?
  virtual bool converged(const NewtonMeasure& m) = 0;
  /// delta = -K^{-1} R at the last evaluation; false, with the reason in `why`, on failure.
  virtual bool solve(std::string& why) = 0;
  /// The largest fraction of delta the problem admits, in (0, 1]; <= 0: none at all.
  virtual double admissible_step() { return 1.0; }
  /// How many halvings of the step the search may try (0: the admissible step is taken).
  virtual int search_halvings(const NewtonMeasure& /*m*/) { return 0; }
  /// Places a trial iterate at u_k + step delta (u_k: the iterate of the last evaluation, whatever
  /// trials were placed since).
  virtual void place(double step) = 0;
  /// Is the trial placed last acceptable? `m`: the measure at u_k.
  virtual bool acceptable(double /*step*/, const NewtonMeasure& /*m*/) { return true; }
  /// The search ends on the trial at `step`: it becomes the iterate.
  virtual void commit(double step) = 0;
  /// Moves the iterate back by `step` delta (after a rejected configuration). Problems whose
  /// evaluate() never rejects need not override it.
  virtual void retreat(double /*step*/) {}
  /// The fraction of the last correction delta that the first iterate holds: a problem whose
  /// first iterate is a guess made as a correction from a state it evaluated and admitted (a
  /// time step's extrapolated predictor) returns it, so that a rejected guess moves back towards
  /// that state as a rejected correction does, and last onto it. 0: no such state (a rejected
  /// first iterate ends the iteration).
  virtual double guess_fraction() const { return 0.0; }
};

struct NewtonSettings {
  int max_iterations = 25;  ///< corrections per solve
  int max_backtracks = 6;   ///< halvings back along a correction whose configuration is rejected
};

struct NewtonOutcome {
  bool converged = false;
  int iterations = 0;               ///< corrections taken (solved and committed)
  std::vector<double> residuals;    ///< ||R|| / scale at each evaluation
  std::vector<double> constraints;  ///< the constraint measure at each evaluation
  double smallest_step = 1.0;       ///< the least committed fraction of a correction
  std::string why;                  ///< the failure, empty when converged
};

/// Runs the iteration from the problem's current iterate; `outcome` is cleared first (its
/// vectors keep their capacity, so that a sub-step loop allocates nothing).
void newton_iterate(NewtonProblem& problem, const NewtonSettings& settings, NewtonOutcome& outcome);

}  // namespace ctrfe::solvers
