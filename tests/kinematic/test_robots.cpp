// SPDX-License-Identifier: MIT
// The paper's robots, run from their scene files as a user runs them, against the paper's numbers
// (section 4): robot C's kinematic snaps at 194 deg (CW) and 165 deg (CCW); robots A and B do not
// snap, so their kinematic CW and CCW curves coincide.
//
// Eq. (15) is printed with GJ_1 in the numerator, and section 4 numbers the inner tube 1 while
// section 2 numbers the outer tube 1. Torque continuity in the straight part (docs/kinematic.md)
// gives GJ_outer, the default ("derived"); the paper's section-4 reading, GJ_inner, is the scene
// option "paper". Only the paper reading reproduces the published snaps within 1 deg.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "apps/drivers/kinematic_run.hpp"
#include "io/scene_loader.hpp"

namespace ctrfe::kinematic {
namespace {

Scene robot(const std::string& name, const std::vector<Override>& overrides = {}) {
  return load_scene(std::string(CTRFE_SOURCE_DIR) + "/scenes/" + name + ".toml", overrides);
}

TEST(PaperRobots, RobotCSnapsAsPublishedWithThePaperReading) {
  const RunResult r =
      drivers::run_kinematic(robot("robot_c", {{"kinematic.motor_relation", "paper"}}));
  ASSERT_TRUE(r.first_snap_deg("cw") && r.first_snap_deg("ccw"));
  // The paper gives whole degrees, so 1 deg is the reading precision.
  EXPECT_NEAR(*r.first_snap_deg("cw"), 194.0, 1.0);
  EXPECT_NEAR(*r.first_snap_deg("ccw"), 165.0, 1.0);
}

TEST(PaperRobots, RobotCDerivedReadingSnapsLaterThanPublished) {
  // The derived relation has the larger transmission factor (GJ_outer > GJ_inner), so it snaps
  // further from 180 deg on both sides: more than 1 deg from the published CW value.
  const RunResult derived = drivers::run_kinematic(robot("robot_c"));
  const RunResult paper =
      drivers::run_kinematic(robot("robot_c", {{"kinematic.motor_relation", "paper"}}));
  const double cw = *derived.first_snap_deg("cw"), ccw = *derived.first_snap_deg("ccw");
  EXPECT_GT(std::abs(cw - 194.0), 1.0);
  EXPECT_GT(cw, *paper.first_snap_deg("cw"));
  EXPECT_LT(ccw, *paper.first_snap_deg("ccw"));
  // Both robots' tubes are mirror-symmetric in the input: alpha_m -> 360 - alpha_m maps the CW
  // branch onto the CCW one, so the snaps add up to 360 deg.
  EXPECT_NEAR(cw + ccw, 360.0, 1e-6);
  EXPECT_NEAR(*paper.first_snap_deg("cw") + *paper.first_snap_deg("ccw"), 360.0, 1e-6);
}

TEST(PaperRobots, RobotCLoopIsBistableBetweenTheSnaps) {
  const RunResult r = drivers::run_kinematic(robot("robot_c"));
  const SweepResult* cw = r.sweep("cw");
  ASSERT_NE(cw, nullptr);
  ASSERT_EQ(cw->snaps.size(), 1u);
  // The jump crosses alpha_L = 180 deg: from below it (the branch the sweep followed) to above.
  EXPECT_LT(cw->snaps[0].alpha_L_before_deg, 180.0);
  EXPECT_GT(cw->snaps[0].alpha_L_after_deg, 180.0);
  // Between the two snaps the kinematic model itself is bistable: CW and CCW differ.
  EXPECT_GT(max_hysteresis_deg(r), 90.0);
  // At the ends of the sweep the robot is untwisted.
  EXPECT_NEAR(cw->alpha_L_deg.front(), 0.0, 1e-9);
  EXPECT_NEAR(cw->alpha_L_deg.back(), 360.0, 1e-9);
}

class NoSnapRobots : public ::testing::TestWithParam<std::string> {};

TEST_P(NoSnapRobots, OneCurveBothWays) {
  const RunResult r = drivers::run_kinematic(robot(GetParam()));
  ASSERT_EQ(r.sweeps.size(), 2u);
  EXPECT_FALSE(r.first_snap_deg("cw"));
  EXPECT_FALSE(r.first_snap_deg("ccw"));
  // Without a fold the solution is unique at each input: the sweeps agree to the solver tolerance.
  EXPECT_LT(max_hysteresis_deg(r), 1e-8);
  EXPECT_EQ(r.sweep("cw")->alpha_m_deg.size(), 361u);
}

INSTANTIATE_TEST_SUITE_P(Paper, NoSnapRobots, ::testing::Values("robot_a", "robot_b"));

TEST(PaperRobots, RobotAIsNearlyTheIdentity) {
  // (1 + nu) k1 k2 L^2 = 0.465: to first order in c, eq. (7) gives alpha(0) - alpha_L =
  // (c L^2 / 2) sin(alpha_L) and eq. (15) adds lambda alpha'(0) = lambda c L sin(alpha_L), so the
  // largest deviation from the identity is c L^2 / 2 + lambda c L [rad]; the O(c^2) rest is a few
  // percent here. It vanishes at 0, 180 and 360 deg (symmetry).
  const Scene scene = robot("robot_a");
  const RunResult r = drivers::run_kinematic(scene);
  const SweepResult& cw = *r.sweep("cw");
  double worst = 0.0;
  for (std::size_t i = 0; i < cw.alpha_m_deg.size(); ++i)
    worst = std::max(worst, std::abs(cw.alpha_L_deg[i] - cw.alpha_m_deg[i]));
  const double c = 1.3 / (242.0 * 260.0), L = 150.0;
  const double go = scene.tubes[0].torsional_stiffness(), gi = scene.tubes[1].torsional_stiffness();
  const double lambda = 18.0 * go / (go + gi);
  const double first_order = (c * L * L / 2 + lambda * c * L) * 180.0 / std::numbers::pi;
  EXPECT_NEAR(worst, first_order, 0.05 * first_order);
  EXPECT_NEAR(cw.alpha_L_deg[180], 180.0, 1e-8);
}

}  // namespace
}  // namespace ctrfe::kinematic
