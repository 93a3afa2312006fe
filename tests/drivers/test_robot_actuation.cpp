// SPDX-License-Identifier: MIT
// The robot actuated in time (apps/drivers/robot_actuation.hpp) against an independent second
// method and a conservation law, on robot C cut to a 40 mm overlap (coarse mesh):
// - turned slowly (36 deg/s; the tubes' lowest bending mode is near 500 Hz, so the inertial
//   share of the forces is (omega / omega_1)^2 ~ 1e-8), the dynamic alpha(L) is the static
//   turn's (turn_statically) at the same motor angle;
// - the motor's work (the reaction torque integrated over the turn) is the energy stored and
//   dissipated: W_in = dU + dU_c + K + D.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "apps/drivers/robot_actuation.hpp"
#include "apps/drivers/robot_assembly.hpp"
#include "apps/drivers/robot_turn.hpp"
#include "io/scene_loader.hpp"

namespace ctrfe::drivers {
namespace {

AssembledRobot short_robot_c() {
  const Scene scene = load_scene(std::string(CTRFE_SOURCE_DIR) + "/scenes/robot_c.toml",
                                 {{"scene.fidelity", "\"shell\""},
                                  {"tubes[0].segments[0].length", "40.0"},
                                  {"tubes[1].segments[1].length", "40.0"}});
  AssembledRobot r = straighten_robot(scene);
  release_robot(r);
  return r;
}

TEST(RobotActuation, SlowTurnFollowsTheStaticTurnAndTheMotorsWorkIsTheEnergy) {
  constexpr double kTo = 20.0;
  AssembledRobot stat = short_robot_c();
  StaticTurnOptions so;
  so.to_deg = kTo;
  so.step_deg = 5.0;
  const std::vector<StaticTurnStep> s = turn_statically(stat, so);
  ASSERT_TRUE(s.back().converged);

  AssembledRobot dyn = short_robot_c();
  RobotActuationOptions o;
  o.legs = {{"cw", 0.0, kTo, 0.0, kTo / 36.0}};
  o.dt = 2.0 / 36.0;
  const ActuationReport rep = actuate_robot(dyn, o);
  ASSERT_TRUE(rep.completed) << rep.message;
  const ActuationStep& first = rep.steps.front();
  const ActuationStep& last = rep.steps.back();
  const double stored = (last.strain_energy + last.contact_energy) -
                        (first.strain_energy + first.contact_energy) + last.kinetic_energy +
                        last.damping_work;
  std::printf(
      "  alpha(L) at %g deg: dynamic %.6f, static %.6f deg; W_in %.6g, dU %.6g, dU_c %.6g, K %.3g, "
      "D %.3g mJ; %ld steps, %ld cuts, %ld Newton\n",
      kTo, last.alpha_L_deg, s.back().alpha_L_deg, last.input_work,
      last.strain_energy - first.strain_energy, last.contact_energy - first.contact_energy,
      last.kinetic_energy, last.damping_work, rep.totals.steps, rep.totals.cuts,
      rep.totals.newton_iterations);
  EXPECT_DOUBLE_EQ(last.alpha_m_deg, kTo);
  EXPECT_NEAR(last.alpha_L_deg, s.back().alpha_L_deg, 1e-3 * s.back().alpha_L_deg);
  EXPECT_NEAR(last.input_work, stored, 1e-2 * last.input_work);
  EXPECT_TRUE(rep.snaps.empty());
}

}  // namespace
}  // namespace ctrfe::drivers
