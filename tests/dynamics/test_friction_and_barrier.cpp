// SPDX-License-Identifier: MIT
// The integrator's two hooks for contact (core/dynamics/second_order_system.hpp): a damping force
// nonlinear in the velocity (damping_force, constant_damping) and a feasible fraction of each
// Newton correction for a barrier-kept constraint (admissible_step, with halving where a
// configuration is rejected all the same). Each on a point mass with a closed-form motion.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "core/dynamics/reference_systems.hpp"
#include "core/dynamics/schemes.hpp"
#include "core/dynamics/time_integrator.hpp"

namespace ctrfe::dynamics {
namespace {

/// A block of mass m sliding on a floor with regularised Coulomb friction (contact/contact_laws.hpp,
/// regularized_friction): d(v) = mu m g v / sqrt(v^2 + eps^2), no spring. Its tangent dd/dv =
/// mu m g eps^2 / (v^2 + eps^2)^(3/2) changes with v, so the integrator must ask for it at every
/// solve (constant_damping false) and use d(v), not C v, in the residual.
class SlidingBlock final : public reference::VectorSystem {
 public:
  SlidingBlock(double m, double mu_g, double eps) : VectorSystem(1), mu_g_(mu_g), eps_(eps) {
    m_ = Eigen::MatrixXd::Constant(1, 1, m);
    k_ = Eigen::MatrixXd::Zero(1, 1);
    c_ = Eigen::MatrixXd::Zero(1, 1);
    f_ = Eigen::VectorXd::Zero(1);
    damping_ = true;
  }
  bool constant_damping() const override { return false; }
  bool evaluate(bool) override { return true; }
  void external_force(double, const Vector& r) const override { r(0) = 0.0; }
  void damping_force(const Vector& v, const Vector& d) override {
    const double q = std::sqrt(v(0) * v(0) + eps_ * eps_);
    d(0) = m_(0, 0) * mu_g_ * v(0) / q;
    c_(0, 0) = m_(0, 0) * mu_g_ * eps_ * eps_ / (q * q * q);
  }

 private:
  double mu_g_, eps_;
};

/// The closed form of m v' = -mu m g v / sqrt(v^2 + eps^2) (separable): with s = sqrt(v^2 +
/// eps^2), t(v) = (F(v0) - F(v)) / (mu g), F(v) = s + (eps / 2) ln((s - eps) / (s + eps)), and
/// x(v) = (G(v0) - G(v)) / (mu g), G(v) = (v s + eps^2 ln(v + s)) / 2 (dF/dv = s / v, dG/dv = s:
/// differentiate to check). v(t) by bisection on the monotone t(v).
struct CoulombClosedForm {
  double v0, mu_g, eps;
  double F(double v) const {
    const double s = std::hypot(v, eps);
    return s + 0.5 * eps * std::log((s - eps) / (s + eps));
  }
  double G(double v) const {
    const double s = std::hypot(v, eps);
    return 0.5 * (v * s + eps * eps * std::log(v + s));
  }
  double velocity(double t) const {
    double lo = 0.0, hi = v0;  // t(v) decreases in v
    for (int i = 0; i < 200; ++i) {
      const double mid = 0.5 * (lo + hi);
      ((F(v0) - F(mid)) / mu_g > t ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  }
  double position(double v) const { return (G(v0) - G(v)) / mu_g; }
};

// From v0 the block decelerates at about mu g and stops near x_stop = v0^2 / (2 mu g) at t_stop =
// v0 / (mu g); the regularised law then creeps to rest (v' = -(mu g / eps) v for v << eps).
// eps = 0.02: the stick's viscosity mu m g / eps against the inertia 2 m / h of a trapezoidal
// step is 0.375 here; with eps << mu g h / 2 Newton on the near-sign function cycles between its two branches
// at the stop (measured with eps = 1e-6: residuals 1.08, 1.99, 1.08, ...), a limit of the
// regularised law that the friction option documents. Against the closed form above:
// - at 0.6 t_stop (v ~ 0.4 v0) x and v to 1e-6 of x_stop and v0: the schemes' global error
//   T h^2 |x'''| / 12 with x''' = (mu g)^2 eps^2 v / s^4 <= 0.05 here is ~3e-8 x_stop;
// - at 2 t_stop the block has stopped: x to 1e-4 x_stop of the closed form's final position
//   (the steps over the stop do not resolve the creep's time constant eps / (mu g) ~ h: measured
//   1.1e-5 Bathe, 2.2e-5 trapezoidal), v < 1e-3 v0;
// - the friction's work (the integrator's damping work) equals the kinetic energy lost, to 1e-3.
TEST(NonlinearDamping, CoulombBlockFollowsTheClosedFormAndStops) {
  constexpr double m = 2.0, mu_g = 3.0, v0 = 1.5, eps = 0.02;
  const double t_stop = v0 / mu_g;
  const CoulombClosedForm exact{v0, mu_g, eps};
  const double x_stop = exact.position(0.0);
  for (const std::string scheme : {"bathe", "trapezoidal"}) {
    SlidingBlock block(m, mu_g, eps);
    DynamicOptions o;
    o.dt = t_stop / 100.0;
    o.newton.tolerance = 1e-12;
    o.newton.max_iterations = 40;
    TimeIntegrator ti(block, make_scheme(scheme), o);
    Vector v("v0", 1);
    v(0) = v0;
    ti.initialize(0.0, v);
    const DynamicReport r1 = ti.advance_to(0.6 * t_stop);
    ASSERT_TRUE(r1.completed) << scheme << ": " << r1.message;
    const double t = ti.time(), v_exact = exact.velocity(t);
    const double x_exact = exact.position(v_exact);
    std::printf("  %s: x(%.3f) = %.12f, exact %.12f (rel. x_stop %+.1e), v rel. %+.1e, Newton %ld\n",
                scheme.c_str(), t, block.u()[0], x_exact, (block.u()[0] - x_exact) / x_stop,
                (ti.velocity()(0) - v_exact) / v0, r1.newton_iterations);
    EXPECT_NEAR(block.u()[0], x_exact, 1e-6 * x_stop) << scheme;
    EXPECT_NEAR(ti.velocity()(0), v_exact, 1e-6 * v0) << scheme;
    const DynamicReport r2 = ti.advance_to(2.0 * t_stop);
    ASSERT_TRUE(r2.completed) << scheme << ": " << r2.message;
    const double x_end = exact.position(exact.velocity(ti.time()));
    std::printf("  %s: x(2 t_stop) = %.9f, exact %.9f (rel. %+.2e), v %.2e, cuts %ld, Newton %ld\n",
                scheme.c_str(), block.u()[0], x_end, (block.u()[0] - x_end) / x_stop,
                ti.velocity()(0), r2.cuts, r2.newton_iterations);
    EXPECT_NEAR(block.u()[0], x_end, 1e-4 * x_stop) << scheme;
    EXPECT_LT(std::abs(ti.velocity()(0)), 1e-3 * v0) << scheme;
    const double ke0 = 0.5 * m * v0 * v0;
    EXPECT_NEAR(ti.last_record().damping_work, ke0 - ti.last_record().kinetic_energy, 1e-3 * ke0);
  }
}

/// A ball of mass m over a floor at x = 0, under gravity, held off the floor by the barrier
/// force eps / x (the local solution of the constraint function w(x, lambda) = 0, lambda =
/// eps / x; contact/contact_laws.hpp), whose potential -eps log x is infinite at the floor:
/// x <= 0 is rejected (evaluate returns false) and admissible_step keeps each Newton correction
/// to at most half the remaining height (the fraction to the boundary), as the tube contact does.
class BallOnBarrier final : public reference::VectorSystem {
 public:
  BallOnBarrier(double m, double g, double eps, bool limit)
      : VectorSystem(1), m_g_(m * g), eps_(eps), limit_(limit) {
    m_ = Eigen::MatrixXd::Constant(1, 1, m);
    k_ = Eigen::MatrixXd::Zero(1, 1);
    c_ = Eigen::MatrixXd::Zero(1, 1);
    f_ = Eigen::VectorXd::Zero(1);
  }
  bool evaluate(bool) override {
    ++evaluations_;
    const double x = u_[0];
    if (!(x > 0.0)) {
      rejection_ = "ball below the floor: x = " + std::to_string(x);
      ++rejections_;
      return false;
    }
    f_(0) = -eps_ / x;
    k_(0, 0) = eps_ / (x * x);
    energy_ = -eps_ * std::log(x);
    return true;
  }
  void external_force(double, const Vector& r) const override { r(0) = -m_g_; }
  std::string rejection() const override { return rejection_; }
  double admissible_step(const Vector& delta) const override {
    const double x = u_[0];
    if (!limit_ || delta(0) >= -0.5 * x) return 1.0;
    return 0.5 * x / -delta(0);
  }
  long rejections() const { return rejections_; }

 private:
  double m_g_, eps_;
  bool limit_;
  std::string rejection_;
  long rejections_ = 0;
};

/// Drops the ball from rest at height 1 and runs the trapezoidal rule for 3 free-fall times at
/// step t_fall / 400: the height after the bounce (its maximum until it falls again), the
/// smallest height, the rejected configurations and the cuts.
struct Bounce {
  double x_min = 1.0, x_after = 0.0;
  bool fell_again = false;
  long rejections = 0, cuts = 0;
};
Bounce drop_ball(double eps, bool limit) {
  constexpr double m = 1.0, g = 9.81, H = 1.0;
  const double t_fall = std::sqrt(2.0 * H / g);
  BallOnBarrier ball(m, g, eps, limit);
  ball.u()[0] = H;
  DynamicOptions o;
  o.dt = t_fall / 400.0;
  o.newton.tolerance = 1e-10;
  o.newton.max_iterations = 30;
  TimeIntegrator ti(ball, make_scheme("trapezoidal"), o);
  Bounce b;
  bool bounced = false;
  ti.on_step = [&](const StepRecord&) {
    const double x = ball.u()[0], v = ti.velocity()(0);
    b.x_min = std::min(b.x_min, x);
    if (v > 0.0) bounced = true;
    if (bounced && v < 0.0) b.fell_again = true;
    if (bounced && !b.fell_again) b.x_after = std::max(b.x_after, x);
  };
  ti.initialize(0.0);
  const DynamicReport r = ti.advance_to(3.0 * t_fall);
  EXPECT_TRUE(r.completed) << r.message;
  b.rejections = ball.rejections();
  b.cuts = r.cuts;
  std::printf(
      "  eps %.1f, step limit %s: x_min %.3e, height after the bounce %.7f (rel. %+.2e), "
      "rejected configurations %ld, cuts %ld, Newton %ld\n",
      eps, limit ? "on " : "off", b.x_min, b.x_after, b.x_after - H, b.rejections, b.cuts,
      r.newton_iterations);
  return b;
}

// The barrier is conservative (potential m g x - eps log x), so the ball comes back to its
// height; its closest approach solves m g x - eps log x = m g H: x_min ~ H exp(-m g H / eps).
// - A soft barrier (eps = 2: x_min 7.7e-3, the encounter's stiffness eps / x_min^2 resolved by the
//   step, omega h ~ 0.2): the trapezoidal rule's energy error is O((omega h)^2) per encounter
//   without drift: height after the bounce to 1e-5 (measured 7e-7); the ball never at the floor.
// - A hard barrier (eps = 1: x_min ~ 9e-5, omega h ~ 10, unresolved): the constant-velocity
//   predictor and Newton's first corrections go through the floor. With the step limit
//   (admissible_step: each correction and each sub-step's guess keeps at least half the height)
//   no configuration is rejected and no step cut; without it the run needs rejections and cuts
//   (counted). Both stay above the floor. The height after an unresolved impact is off by a few
//   per cent either way (printed, not asserted: the trapezoidal rule's error in an impact it
//   does not resolve).
TEST(BarrierConstraint, BallBouncesBackToItsHeightWithoutTouchingTheFloor) {
  const Bounce soft = drop_ball(2.0, true);
  EXPECT_GT(soft.x_min, 0.0);
  EXPECT_TRUE(soft.fell_again);
  EXPECT_NEAR(soft.x_after, 1.0, 1e-5);
  const Bounce limited = drop_ball(1.0, true), unlimited = drop_ball(1.0, false);
  EXPECT_GT(limited.x_min, 0.0);
  EXPECT_GT(unlimited.x_min, 0.0);
  EXPECT_EQ(limited.rejections, 0);
  EXPECT_EQ(limited.cuts, 0);
  EXPECT_GT(unlimited.rejections, 0);
}

// A rejection that halving cannot cure ends the step with the system's reason in the diagnosis:
// one step of 3 fall times from rest, no step limit, no halvings and no cuts allowed, so Newton's
// first correction (about -2 H) goes through the floor.
TEST(BarrierConstraint, RejectionReasonReachesTheDiagnosis) {
  constexpr double g = 9.81, H = 1.0;
  BallOnBarrier ball(1.0, g, 1e-4, false);
  ball.u()[0] = H;
  DynamicOptions o;
  o.dt = 3.0 * std::sqrt(2.0 * H / g);
  o.newton.max_backtracks = 0;
  o.stepping.max_cuts = 0;
  TimeIntegrator ti(ball, make_scheme("trapezoidal"), o);
  ti.initialize(0.0);
  const DynamicReport r = ti.advance_to(o.dt);
  EXPECT_FALSE(r.completed);
  EXPECT_NE(r.message.find("ball below the floor"), std::string::npos) << r.message;
}

}  // namespace
}  // namespace ctrfe::dynamics
