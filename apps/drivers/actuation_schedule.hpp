// SPDX-License-Identifier: MIT
#pragma once
/// @file actuation_schedule.hpp
/// The motor's schedule in time for the dynamic fidelities: the scene's sweep (CW from_deg ->
/// to_deg, then CCW back, or one of them) at a constant turning rate, as legs of linear motion.

#include <string>
#include <vector>

#include "core/model/scene.hpp"

namespace ctrfe::drivers {

/// One leg of the schedule: the base angle goes linearly from a0_deg to a1_deg over [t0, t1].
struct ActuationLeg {
  std::string direction;  ///< "cw" | "ccw"
  double a0_deg = 0.0, a1_deg = 0.0, t0 = 0.0, t1 = 0.0;
};

/// The scene's sweep at rate_deg_per_s (> 0), starting at t = 0.
std::vector<ActuationLeg> actuation_schedule(const ActuationSweep& sweep, double rate_deg_per_s);

/// The base angle at time t [deg]: held at the ends outside [legs.front().t0, legs.back().t1].
double motor_angle_at(const std::vector<ActuationLeg>& legs, double t);

}  // namespace ctrfe::drivers
