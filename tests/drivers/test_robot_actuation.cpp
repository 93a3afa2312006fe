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
#include <vector>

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

// Snap detection on a synthetic loop whose answer is known: CW, alpha(L) follows alpha_m / 3 to
// 200 deg, jumps to 260 deg over three short steps (the event the step bound resolves), then
// follows alpha_m + 60; CCW back the same way with its jump at 160 deg; a steep but short wobble
// of 2 deg at 100 deg CW is the smaller run and must not be taken for the snap.
TEST(RobotActuation, SnapsAreTheLargestSteepRunOfEachLeg) {
  std::vector<ActuationStep> steps;
  const auto add = [&](const char* dir, double m, double l) {
    ActuationStep s;
    s.direction = dir;
    s.alpha_m_deg = m;
    s.alpha_L_deg = l;
    steps.push_back(s);
  };
  for (int m = 0; m <= 200; ++m) {
    add("cw", m, m / 3.0);
    if (m == 100) add("cw", 100.01, 100.0 / 3.0 + 2.0);  // the wobble: one steep step of 2 deg
  }
  add("cw", 200.0, 66.7);  // no motor turn between states: steep by definition
  for (double l : {120.0, 200.0, 260.0}) add("cw", 200.01, l);
  for (int m = 201; m <= 360; ++m) add("cw", m, m + 60.0);
  for (int m = 359; m >= 160; --m) add("ccw", m, m + 60.0);
  for (double l : {150.0, 100.0, 53.3}) add("ccw", 159.99, l);
  for (int m = 159; m >= 0; --m) add("ccw", m, m / 3.0);
  const std::vector<TipSnap> snaps = find_snaps(steps, 10.0);
  ASSERT_EQ(snaps.size(), 2u);
  EXPECT_EQ(snaps[0].direction, "cw");
  EXPECT_DOUBLE_EQ(snaps[0].alpha_m_deg, 200.01);
  EXPECT_NEAR(snaps[0].alpha_L_before_deg, 200.0 / 3.0, 1e-12);
  EXPECT_DOUBLE_EQ(snaps[0].alpha_L_after_deg, 260.0);
  EXPECT_EQ(snaps[1].direction, "ccw");
  EXPECT_DOUBLE_EQ(snaps[1].alpha_m_deg, 159.99);
  EXPECT_DOUBLE_EQ(snaps[1].alpha_L_before_deg, 220.0);
  EXPECT_DOUBLE_EQ(snaps[1].alpha_L_after_deg, 53.3);
  // A smooth S-curve (slope below 10 everywhere) has none.
  std::vector<ActuationStep> smooth;
  for (int m = 0; m <= 360; ++m) {
    ActuationStep s;
    s.direction = "cw";
    s.alpha_m_deg = m;
    s.alpha_L_deg = m - 40.0 * std::sin(m * 3.141592653589793 / 180.0);
    smooth.push_back(s);
  }
  EXPECT_TRUE(find_snaps(smooth, 10.0).empty());
}

}  // namespace
}  // namespace ctrfe::drivers
