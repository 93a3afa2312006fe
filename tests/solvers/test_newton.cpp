// SPDX-License-Identifier: MIT
// The shared Newton iteration (core/solvers/newton.hpp) on scalar problems with known roots:
// quadratic convergence (Kantorovich: e_{k+1} = f'' / (2 f') e_k^2 near a simple root), the
// move back along a correction whose configuration is rejected, the halving search's trials and
// the failures' diagnoses.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <vector>

#include "core/solvers/newton.hpp"

namespace ctrfe::solvers {
namespace {

/// R(x) = f(x) = 0 for a scalar x, with f' analytic; the domain test rejects x outside it.
class ScalarProblem : public NewtonProblem {
 public:
  ScalarProblem(std::function<double(double)> f, std::function<double(double)> df, double x0,
                double tolerance)
      : f_(std::move(f)), df_(std::move(df)), x_(x0), tolerance_(tolerance) {}

  bool evaluate(NewtonMeasure& m) override {
    evaluated.push_back(x_);
    if (!domain(x_)) return false;
    r_ = f_(x_);
    m.norm = std::abs(r_);
    m.scale = 1.0;
    return true;
  }
  std::string rejection() const override { return "x outside the domain"; }
  bool converged(const NewtonMeasure& m) override { return m.norm <= tolerance_; }
  bool solve(std::string& why) override {
    const double d = df_(x_);
    if (d == 0.0) {
      why = "zero derivative";
      return false;
    }
    delta_ = -r_ / d;
    return true;
  }
  double admissible_step() override { return admissible; }
  int search_halvings(const NewtonMeasure& /*m*/) override { return halvings; }
  void place(double step) override {
    placed.push_back(step);
    trial_ = x_ + step * delta_;
  }
  bool acceptable(double step, const NewtonMeasure& /*m*/) override {
    judged.push_back(step);
    return accept_trials;
  }
  void commit(double step) override { x_ += step * delta_; }
  void retreat(double step) override {
    retreated.push_back(step);
    x_ -= step * delta_;
  }

  /// The first iterate as a guess: fraction * delta from an admitted origin (a time step's
  /// predictor from the previous stage).
  void guess(double origin, double delta, double fraction) {
    x_ = origin + fraction * delta;
    delta_ = delta;
    guess_fraction_ = fraction;
  }
  double guess_fraction() const override { return guess_fraction_; }

  double x() const { return x_; }
  std::function<bool(double)> domain = [](double) { return true; };
  double admissible = 1.0;
  int halvings = 0;
  bool accept_trials = true;
  std::vector<double> evaluated, placed, judged, retreated;

 private:
  std::function<double(double)> f_, df_;
  double x_, r_ = 0.0, delta_ = 0.0, trial_ = 0.0, guess_fraction_ = 0.0;
  double tolerance_;
};

TEST(Newton, ConvergesQuadraticallyToTheCubeRootOfTwo) {
  ScalarProblem p([](double x) { return x * x * x - 2.0; }, [](double x) { return 3.0 * x * x; },
                  2.0, 1e-14);
  NewtonOutcome out;
  newton_iterate(p, NewtonSettings{.max_iterations = 25}, out);
  ASSERT_TRUE(out.converged) << out.why;
  EXPECT_TRUE(out.why.empty());
  EXPECT_NEAR(p.x(), std::cbrt(2.0), 4.0 * std::numeric_limits<double>::epsilon());
  // Near the root e_{k+1} = (f'' / 2 f') e_k^2 = e_k^2 / x, and the residual is f' e = 3 x^2 e,
  // so r_{k+1} / r_k^2 -> 1 / (3 x*^3) = 1/6. A bound of 1 holds for quadratic convergence from
  // x0 = 2 on (the first ratio is 1.375 / 36) and fails for any linear rate c, whose ratio
  // c / r_k grows without bound (above the round-off floor, hence r_k > 1e-7).
  const std::vector<double>& r = out.residuals;
  ASSERT_GE(r.size(), 4u);
  for (std::size_t k = 1; k + 1 < r.size(); ++k)
    if (r[k] > 1e-7) {
      EXPECT_LT(r[k + 1] / (r[k] * r[k]), 1.0) << "iteration " << k;
    }
  EXPECT_EQ(out.iterations, static_cast<int>(r.size()) - 1);  // one evaluation per correction
  EXPECT_EQ(out.smallest_step, 1.0);
}

TEST(Newton, MovesBackAlongACorrectionWhoseConfigurationIsRejected) {
  // ln x = 0 from x0 = 3: the first correction -3 ln 3 = -3.296 lands at x = -0.296, outside the
  // domain; halving it (x = 3 - 1.648 = 1.352) is admitted, and Newton converges from there.
  ScalarProblem p([](double x) { return std::log(x); }, [](double x) { return 1.0 / x; }, 3.0,
                  1e-13);
  p.domain = [](double x) { return x > 0.0; };
  NewtonOutcome out;
  newton_iterate(p, NewtonSettings{.max_iterations = 25, .max_backtracks = 6}, out);
  ASSERT_TRUE(out.converged) << out.why;
  EXPECT_NEAR(p.x(), 1.0, 1e-13);
  ASSERT_EQ(p.retreated.size(), 1u);
  EXPECT_EQ(p.retreated[0], 0.5);
  EXPECT_NEAR(p.evaluated[2], 3.0 - 0.5 * 3.0 * std::log(3.0), 1e-15);
}

TEST(Newton, ARejectedGuessMovesBackTowardsItsAdmittedOriginAndLastOntoIt) {
  // ln x = 0 with the first iterate a guess 3 - 3.5 = -0.5 (outside the domain) made from the
  // admitted x = 3: halving the guess's correction gives 1.25, admitted, and Newton converges.
  ScalarProblem p([](double x) { return std::log(x); }, [](double x) { return 1.0 / x; }, 0.0,
                  1e-13);
  p.domain = [](double x) { return x > 0.0; };
  p.guess(3.0, -3.5, 1.0);
  NewtonOutcome out;
  newton_iterate(p, NewtonSettings{.max_iterations = 25, .max_backtracks = 3}, out);
  ASSERT_TRUE(out.converged) << out.why;
  EXPECT_NEAR(p.x(), 1.0, 1e-13);
  ASSERT_GE(p.evaluated.size(), 2u);
  EXPECT_DOUBLE_EQ(p.evaluated[1], 1.25);
  // Where every halving is rejected too, the origin itself is tried last (exactly: the guess's
  // whole remaining fraction taken back), and the iteration goes on from there.
  ScalarProblem q([](double x) { return std::log(x); }, [](double x) { return 1.0 / x; }, 0.0,
                  1e-13);
  q.domain = [](double x) { return x > 2.99; };  // 1.25, 2.125, 2.5625 all outside
  q.guess(3.0, -3.5, 1.0);
  newton_iterate(q, NewtonSettings{.max_iterations = 25, .max_backtracks = 3}, out);
  EXPECT_FALSE(out.converged);  // the root lies outside the domain
  ASSERT_GE(q.evaluated.size(), 5u);
  EXPECT_EQ(q.evaluated[4], 3.0);
  EXPECT_EQ(q.retreated, (std::vector<double>{0.5, 0.25, 0.125, 0.125, 0.5, 0.25, 0.125}));
  // Without a guess (guess_fraction 0) a rejected first iterate ends the iteration at once.
  ScalarProblem r([](double x) { return std::log(x); }, [](double x) { return 1.0 / x; }, -0.5,
                  1e-13);
  r.domain = [](double x) { return x > 0.0; };
  newton_iterate(r, NewtonSettings{.max_iterations = 25, .max_backtracks = 3}, out);
  EXPECT_FALSE(out.converged);
  EXPECT_TRUE(r.retreated.empty());
  EXPECT_EQ(out.why.find("halvings"), std::string::npos) << out.why;
}

TEST(Newton, GivesUpWhenTheBacktracksAreSpentAndSaysWhy) {
  ScalarProblem p([](double x) { return std::log(x); }, [](double x) { return 1.0 / x; }, 3.0,
                  1e-13);
  // The root lies outside; so does 3 - 0.125 * 3 ln 3 = 2.59, the last of three halvings back.
  p.domain = [](double x) { return x > 2.8; };
  NewtonOutcome out;
  newton_iterate(p, NewtonSettings{.max_iterations = 25, .max_backtracks = 3}, out);
  EXPECT_FALSE(out.converged);
  EXPECT_NE(out.why.find("rejected the configuration"), std::string::npos) << out.why;
  EXPECT_NE(out.why.find("x outside the domain"), std::string::npos) << out.why;
  EXPECT_NE(out.why.find("after 3 halvings"), std::string::npos) << out.why;
  EXPECT_EQ(p.retreated, (std::vector<double>{0.5, 0.25, 0.125}));
}

TEST(Newton, TheSearchHalvesUpToItsLimitAndKeepsTheLastTrialUnjudged) {
  ScalarProblem p([](double x) { return x - 1.0; }, [](double) { return 1.0; }, 0.0, 1e-15);
  p.admissible = 0.8;
  p.halvings = 4;
  p.accept_trials = false;
  NewtonOutcome out;
  newton_iterate(p, NewtonSettings{.max_iterations = 1}, out);
  // Trials at 0.8, 0.4, 0.2, 0.1 are judged (and refused); 0.05 is placed and kept.
  EXPECT_EQ(p.judged, (std::vector<double>{0.8, 0.4, 0.2, 0.1}));
  EXPECT_EQ(p.placed, (std::vector<double>{0.8, 0.4, 0.2, 0.1, 0.05}));
  EXPECT_DOUBLE_EQ(p.x(), 0.05);
  EXPECT_EQ(out.smallest_step, 0.05);
  EXPECT_FALSE(out.converged);
  EXPECT_EQ(out.why, "no convergence in 1 Newton iterations");
}

TEST(Newton, FailuresNameTheirCause) {
  {
    ScalarProblem p([](double x) { return x * x + 1.0; }, [](double x) { return 2.0 * x; }, 0.0,
                    1e-12);
    NewtonOutcome out;
    newton_iterate(p, NewtonSettings{}, out);
    EXPECT_FALSE(out.converged);
    EXPECT_EQ(out.why, "linear solve failed: zero derivative");
    EXPECT_EQ(out.iterations, 0);
  }
  {
    ScalarProblem p([](double x) { return x - 1.0; }, [](double) { return 1.0; }, 0.0, 1e-12);
    p.admissible = 0.0;
    NewtonOutcome out;
    newton_iterate(p, NewtonSettings{}, out);
    EXPECT_EQ(out.why, "the system admits no step along the correction");
  }
  {
    ScalarProblem p([](double x) { return std::sqrt(x) - 1.0; }, [](double) { return 1.0; }, -1.0,
                    1e-12);
    NewtonOutcome out;
    newton_iterate(p, NewtonSettings{}, out);
    EXPECT_EQ(out.why, "non-finite residual");
    EXPECT_TRUE(std::isnan(out.residuals.at(0)));
  }
}

}  // namespace
}  // namespace ctrfe::solvers
