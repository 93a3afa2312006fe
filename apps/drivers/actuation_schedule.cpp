// SPDX-License-Identifier: MIT
#include "apps/drivers/actuation_schedule.hpp"

#include <algorithm>

namespace ctrfe::drivers {

std::vector<ActuationLeg> actuation_schedule(const ActuationSweep& act, double rate_deg_per_s) {
  const double span = act.to_deg - act.from_deg, duration = span / rate_deg_per_s;
  std::vector<ActuationLeg> legs;
  if (act.cw) legs.push_back({"cw", act.from_deg, act.to_deg, 0.0, duration});
  const double t0 = legs.empty() ? 0.0 : legs.back().t1;
  if (act.ccw) legs.push_back({"ccw", act.to_deg, act.from_deg, t0, t0 + duration});
  return legs;
}

double motor_angle_at(const std::vector<ActuationLeg>& legs, double t) {
  for (const ActuationLeg& l : legs)
    if (t <= l.t1 || &l == &legs.back()) {
      const double f = std::clamp((t - l.t0) / (l.t1 - l.t0), 0.0, 1.0);
      return l.a0_deg + f * (l.a1_deg - l.a0_deg);
    }
  return legs.back().a1_deg;
}

}  // namespace ctrfe::drivers
