// SPDX-License-Identifier: MIT
// The quasi-static turn of an assembled robot (apps/drivers/robot_turn.hpp) where the answer is
// known exactly: two straight tubes. Turning the inner base then turns the inner tube rigidly (no
// curvature, so no bending couples and no torque across the frictionless contact), so alpha(L)
// equals alpha_m at every step, through a full turn: the measurement's sign, its unwrapping past
// 180 deg and the driver's stepping. Tolerance 1e-6 deg: the statics' residual (1e-5 of the
// force scale) leaves a twist of that order times the scale over the torsional stiffness, far
// below it; a wrong sign, a lost unwrap or a twist would show as degrees.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "apps/drivers/robot_assembly.hpp"
#include "apps/drivers/robot_turn.hpp"
#include "io/scene_loader.hpp"

namespace ctrfe::drivers {
namespace {

/// Robot C's tubes made straight (10 mm overlap behind the 18 mm transmission), assembled.
AssembledRobot straight_robot() {
  Scene scene = load_scene(std::string(CTRFE_SOURCE_DIR) + "/scenes/robot_c.toml",
                           {{"scene.fidelity", "\"shell\""}});
  scene.tubes[0].segments = {{SegmentKind::straight, 10.0, 0.0}};
  scene.tubes[1].segments = {{SegmentKind::straight, 18.0, 0.0},
                             {SegmentKind::straight, 10.0, 0.0}};
  AssembledRobot r = straighten_robot(scene);
  // Nothing to hold: the straight tubes' only forces are the barrier's across the clearance.
  r.holding_force = 1.0;
  release_robot(r);
  return r;
}

TEST(RobotTurn, StraightTubesTurnRigidlySoTheDistalTwistIsTheMotorAngle) {
  AssembledRobot r = straight_robot();
  StaticTurnOptions o;
  o.to_deg = 360.0;
  o.step_deg = 30.0;
  const std::vector<StaticTurnStep> steps = turn_statically(r, o);
  ASSERT_EQ(steps.size(), 12u);
  for (const StaticTurnStep& s : steps) {
    std::printf("  alpha_m %6.1f deg: alpha(L) %.9f deg, %ld Newton, %d cuts\n", s.alpha_m_deg,
                s.alpha_L_deg, s.newton, s.cuts);
    ASSERT_TRUE(s.converged) << s.alpha_m_deg;
    EXPECT_NEAR(s.alpha_L_deg, s.alpha_m_deg, 1e-6);
  }
}

// The twist profile of the same rigid turn: no tube twists anywhere, so every station's own
// twists are unchanged and the relative angle on the overlap has grown by the motor angle; the
// stations run from the inner base (s = -18 mm) to the tip (s = 10 mm) at the mesh's spacing.
// Tolerance as above.
TEST(RobotTurn, TwistProfileOfARigidTurnIsTheMotorAngleOnTheOverlapAndNoTwist) {
  AssembledRobot r = straight_robot();
  const std::vector<TwistStation> before = twist_profile(r);
  StaticTurnOptions o;
  o.to_deg = 100.0;
  o.step_deg = 50.0;
  ASSERT_TRUE(turn_statically(r, o).back().converged);
  const std::vector<TwistStation> after = twist_profile(r);
  ASSERT_EQ(after.size(), before.size());
  EXPECT_DOUBLE_EQ(after.front().s, -18.0);
  EXPECT_NEAR(after.back().s, 10.0, 1e-9);
  int overlap = 0;
  constexpr double kDeg = 3.141592653589793 / 180.0;
  for (std::size_t k = 0; k < after.size(); ++k) {
    EXPECT_NEAR(after[k].inner_twist - before[k].inner_twist, 0.0, 1e-6 * kDeg) << after[k].s;
    EXPECT_NEAR(after[k].outer_twist - before[k].outer_twist, 0.0, 1e-6 * kDeg) << after[k].s;
    if (after[k].s < 0.0) continue;
    ++overlap;
    EXPECT_NEAR(after[k].relative - before[k].relative, 100.0 * kDeg, 1e-6 * kDeg) << after[k].s;
  }
  EXPECT_GE(overlap, 3);  // the plate, the tip and a midside station at least
}

}  // namespace
}  // namespace ctrfe::drivers
