// SPDX-License-Identifier: MIT
#pragma once
/// @file robot_turn.hpp
/// The assembled robot's inner base turned quasi-statically (the tube-pair statics at each motor
/// angle, the outer base fixed), and the relative twist alpha(L) of DESIGN.md section 4 measured
/// from the tubes' distal sections. A static branch ends at a fold: past the kinematic snap no
/// neighbouring equilibrium exists and the statics stop there (the dynamic actuation goes on).

#include <functional>
#include <vector>

#include "apps/drivers/robot_assembly.hpp"

namespace ctrfe::drivers {

/// alpha(L) [rad] in (-pi, pi]: the signed angle about the outer tube's distal tangent from the
/// outer tube's distal marker direction (centroid of the end ring to its marker node, which starts
/// in the curvature plane) to the inner tube's, both projected normal to that tangent.
double distal_relative_angle(const AssembledRobot& robot);

/// One station of the inner tube's mesh (a ring of nodes at one arc length) with the twists
/// there, all in the current state [rad]. A tube's own twist is the sum of the angles between
/// its consecutive rings (each about the nearer ring's axis; on a bent tube the projection
/// errs by the square of the bend between rings), from its base ring.
struct TwistStation {
  double s = 0.0;  ///< arc length from the front plate [mm] (the inner tube's base at < 0)
  double inner_twist = 0.0;  ///< the inner tube's twist from its base ring
  double outer_twist = 0.0;  ///< the outer tube's from its base ring at the plate (0 at s < 0)
  /// On the overlap: the angle from the outer tube's ring to the inner tube's at the same s (as
  /// distal_relative_angle), in (-pi, pi]; 0 behind the plate.
  double relative = 0.0;
};

/// The twists along the robot, station by station of the inner tube's mesh. Subtract the
/// profile at assembly to get what a turn changed: then, on the overlap, relative = alpha_m +
/// inner_twist - outer_twist, and alpha(s) of DESIGN.md section 4 is the relative angle.
/// Requires the outer tube's stations to lie at the inner tube's arc lengths on the overlap
/// (the scenes' meshes do: the same element length from the plate).
std::vector<TwistStation> twist_profile(const AssembledRobot& robot);

struct StaticTurnStep {
  double alpha_m_deg = 0.0;  ///< the inner base's turn
  double alpha_L_deg = 0.0;  ///< the relative twist at the distal end, unwrapped, 0 at assembly
  bool converged = false;
  long newton = 0;  ///< Newton iterations of this step, all tries
  int cuts = 0;
  double seconds = 0.0;  ///< of this step
};

struct StaticTurnOptions {
  double to_deg = 180.0;  ///< the last motor angle (from 0)
  double step_deg = 5.0;  ///< > 0
  contact::TubePairStaticOptions statics{
      .load_steps = 1, .tolerance = 1e-5, .max_iterations = 40, .on_step = {}};
  std::function<void(const StaticTurnStep&)> on_step;  ///< after each motor step
};

/// Turns the inner tube's base about the axis from 0 to to_deg in steps, each solved statically
/// (the turn prescribed within the step, the statics cutting it if needed). Returns the steps up
/// to and including the first that does not converge (converged false there: the branch's end).
/// The force scale is the robot's holding_force.
std::vector<StaticTurnStep> turn_statically(AssembledRobot& robot,
                                            const StaticTurnOptions& options);

}  // namespace ctrfe::drivers
