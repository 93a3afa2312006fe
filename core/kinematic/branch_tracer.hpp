// SPDX-License-Identifier: MIT
#pragma once
/// @file branch_tracer.hpp
/// Follows the solution branch of F(x, p) = 0 (twist_bvp.hpp) as the motor input p sweeps from one
/// angle to another, the way a slowly turned robot does: along its branch until the branch folds
/// back (a snap), then onto the branch the robot snaps to, then on.
///
/// Method (Keller's pseudo-arclength continuation; e.g. Allgower & Georg, "Introduction to
/// Numerical Continuation Methods", 2003, ch. 2):
/// - tangent t of the branch from the bordered system [F_x F_p; t_prev^T] t = [0; 1], so it stays
///   defined through folds and keeps its orientation;
/// - where the branch is not steep (|t_p| >= 0.5) the states on the output grid are solved directly
///   at fixed p from the tangent predictor (one Newton solve per state); a step is rejected, and
///   the tracer falls back to arclength steps, when Newton fails, lands far from the predictor, or
///   the sign of det F_x changes (a fold was stepped over);
/// - elsewhere, arclength steps: predictor z + h t, corrector on F = 0 and t^T (z' - z) = h; grid
///   states crossed are then solved at fixed p;
/// - a fold is where t_p changes sign within a step; it is located to round-off by the Illinois
///   (regula falsi) method on t_p along the step's arclength. The snap target is found by following
///   the branch on, past the unstable part, until it crosses the fold's input again moving forward;
///   the state there is the one the robot lands in.

#include <functional>
#include <stdexcept>
#include <vector>

#include "core/kinematic/twist_bvp.hpp"

namespace ctrfe::kinematic {

/// One converged configuration on the traced path.
struct TracedState {
  double motor = 0.0;  ///< p [rad]
  Vec x;               ///< tip angles [rad]
  double alpha = 0.0;  ///< relative distal twist (TubeSet::measure_position) [rad]
};

struct TracedSnap {
  double motor = 0.0;  ///< fold input [rad]
  double alpha_before = 0.0, alpha_after = 0.0;
};

struct SweepTrace {
  std::vector<TracedState>
      states;  ///< in sweep order; a snap adds its two states at the fold input
  std::vector<TracedSnap> snaps;
  long newton_iterations = 0;
  long continuation_steps = 0;  ///< arclength steps (natural steps are counted as states)
};

/// Thrown by a sweep whose `cancelled` callback said so (checked before every step).
class SweepCancelled : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class BranchTracer {
 public:
  /// `cancelled`, when set, is asked before every continuation step; true stops the sweep with
  /// SweepCancelled (a signal handler's flag, read from any thread).
  explicit BranchTracer(const TwistBvp& bvp, std::function<bool()> cancelled = {})
      : bvp_(&bvp), cancelled_(std::move(cancelled)) {}

  /// Sweeps p from `from` to `to` [rad] (either order), recording states every `step` [rad] and at
  /// `to`, starting from the branch through the solution nearest `start_guess` at `from`. Throws
  /// std::runtime_error with the input and the diagnosis when the branch cannot be followed.
  SweepTrace sweep(double from, double to, double step, const Vec& start_guess) const;

 private:
  const TwistBvp* bvp_;
  std::function<bool()> cancelled_;
};

}  // namespace ctrfe::kinematic
