// SPDX-License-Identifier: MIT
// The time integrators of core/dynamics against references no one here wrote:
// - the schemes' defining equations as published (Newmark 1959; Hilber, Hughes & Taylor 1977;
//   Chung & Hulbert 1993; Bathe & Baig 2005 / the paper's eqs. 11-12; Noh & Bathe 2019), written
//   out again as one-step linear systems for the single-DOF oscillator, whose solution is the
//   amplification matrix (dynamics::reference::published_amplification, written apart from
//   schemes.cpp); the integrator's own one-step map must equal it;
// - closed forms: the oscillator's exact solution, the amplification factors of the first-order
//   form of the trapezoidal rule, backward Euler and the two Bathe methods, and the published
//   limits (rho_inf of HHT and generalized-alpha, rho_inf-Bathe at rho_inf = 0 and 1);
// - an RK4 solution with a step 100 times finer than the finest tested, for the convergence order
//   on a nonlinear double pendulum;
// - the behaviour published by Bathe & Baig (2005) and Bathe (2007) for a pendulum on a stiff
//   elastic rod: the trapezoidal rule's energy grows without bound, the Bathe method's does not.
// The point-mass systems and the RK4 reference are core/dynamics/reference_systems.hpp's, shared
// with the `ctrfe verify` cases. Tolerances are stated at each check with their reason; measured
// numbers are printed as "[ dynamics ]" lines (docs/dynamics.md quotes them).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "core/dynamics/effective_operator.hpp"
#include "core/dynamics/reference_systems.hpp"
#include "core/dynamics/schemes.hpp"
#include "core/dynamics/time_integrator.hpp"
#include "core/exec/execution_space.hpp"
#include "core/solvers/scientific.hpp"

namespace {

namespace dyn = ctrfe::dynamics;
using dyn::Vector;
using dyn::reference::ChainSystem;
using dyn::reference::double_pendulum;
using dyn::reference::eigenvalues;
using dyn::reference::oscillator;
using dyn::reference::PlanarSystem;
using dyn::reference::principal_root;
using dyn::reference::Spectral;
using dyn::reference::spectral_of;
using std::numbers::pi;
using Complex = std::complex<double>;

Vector to_view(const std::vector<double>& x) {
  Vector v("test::v", x.size());
  for (std::size_t i = 0; i < x.size(); ++i) v(i) = x[i];
  return v;
}
std::vector<double> to_std(const Vector& x) {
  std::vector<double> v(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) v[i] = x(i);
  return v;
}

struct Case {
  std::string name;
  dyn::SchemeParameters p;
  std::string label() const { return dyn::make_scheme(name, p)->describe(); }
};

const double kGammaEqual = 2.0 - std::sqrt(2.0);

std::vector<Case> all_cases() {
  return {
      {"bathe", {.gamma = 0.5}},
      {"bathe", {.gamma = kGammaEqual}},
      {"rho-bathe", {.gamma = 0.5, .rho_infinity = 0.0}},
      {"rho-bathe", {.gamma = 0.5, .rho_infinity = 0.5}},
      {"rho-bathe", {.gamma = 0.6, .rho_infinity = 0.8}},
      {"trapezoidal", {}},
      {"hht", {.alpha = -0.1}},
      {"hht", {.alpha = -1.0 / 3.0}},
      {"generalized-alpha", {.rho_infinity = 0.5}},
      {"generalized-alpha", {.rho_infinity = 0.9}},
      {"backward-euler", {}},
  };
}

// ---------------------------------------------------------------------------------------------
// References for m u'' + c u' + k u = 0.

/// One step of the scheme, x_{n+1} = A x_n with x = (u, v, a), from the published equations
/// (core/dynamics/reference_systems.hpp: written apart from schemes.cpp).
Eigen::Matrix3d reference_amplification(const Case& cs, double h, double m, double c, double k) {
  return dyn::reference::published_amplification(cs.name, cs.p, h, m, c, k);
}

/// The same schemes on the first-order form y' = mu y (y = (u, v), mu an eigenvalue of the
/// oscillator, z = mu h): they are one-step methods there, with these amplification factors
/// (derived by hand from the same equations; exists only for the four that are).
Complex first_order_amplification(const Case& cs, Complex z) {
  if (cs.name == "trapezoidal") return (1.0 + z / 2.0) / (1.0 - z / 2.0);
  if (cs.name == "backward-euler") return 1.0 / (1.0 - z);
  const double g = cs.p.gamma;
  const Complex l1 = (1.0 + g * z / 2.0) / (1.0 - g * z / 2.0);
  if (cs.name == "bathe") {
    // mu y2 = c1 y0 + c2 y1 + c3 y2 (eq. 12 applied to y) with c h = (1 - g) / g, ...
    const double c1 = (1 - g) / g, c2 = -1 / ((1 - g) * g), c3 = (2 - g) / (1 - g);
    return (c1 + c2 * l1) / (z - c3);
  }
  const double rho = cs.p.rho_infinity;
  const double q1 = (rho + 1) / (2 * g * (rho - 1) + 4), q2 = 0.5 - g * q1, q0 = 1 - q1 - q2;
  return (1.0 + q0 * z + q1 * z * l1) / (1.0 - q2 * z);
}

bool is_first_order_form(const Case& cs) {
  return cs.name != "hht" && cs.name != "generalized-alpha";
}

double spectral_radius(const Eigen::Matrix3d& a) { return std::abs(eigenvalues(a)[0]); }

// ---------------------------------------------------------------------------------------------
// Running the integrator.

dyn::DynamicOptions default_options(double dt) {
  dyn::DynamicOptions o;
  o.dt = dt;
  o.newton.tolerance = 1e-12;
  return o;
}

/// The integrator's own one-step map for the oscillator, column j from the unit state e_j.
Eigen::Matrix3d integrator_amplification(const Case& cs, double h, double m, double c, double k) {
  Eigen::Matrix3d a;
  for (int j = 0; j < 3; ++j) {
    auto sys = oscillator(m, c, k);
    sys->u()[0] = j == 0 ? 1.0 : 0.0;
    dyn::TimeIntegrator ti(*sys, dyn::make_scheme(cs.name, cs.p), default_options(h));
    ti.initialize(0.0, to_view({j == 1 ? 1.0 : 0.0}), to_view({j == 2 ? 1.0 : 0.0}));
    EXPECT_TRUE(ti.try_step(h)) << cs.label();
    a.col(j) << sys->u()[0], ti.velocity()(0), ti.acceleration()(0);
  }
  return a;
}

/// Free vibration u(0) = 1, v(0) = 0 for n steps; u_0 .. u_n.
std::vector<double> free_vibration(const Case& cs, double h, int n, double m, double c, double k,
                                   dyn::DynamicOptions o) {
  auto sys = oscillator(m, c, k);
  sys->u()[0] = 1.0;
  o.dt = h;
  dyn::TimeIntegrator ti(*sys, dyn::make_scheme(cs.name, cs.p), o);
  std::vector<double> u;  // on_step sees the initial state too
  ti.on_step = [&](const dyn::StepRecord&) { u.push_back(sys->u()[0]); };
  ti.initialize(0.0);
  const dyn::DynamicReport rep = ti.advance_to(n * h);
  EXPECT_TRUE(rep.completed) << cs.label() << ": " << rep.message;
  EXPECT_EQ(rep.cuts, 0) << cs.label();
  return u;
}

// ---------------------------------------------------------------------------------------------

TEST(DynamicsSchemes, ChosenByNameWithParametersChecked) {
  for (const std::string& name : dyn::scheme_names()) {
    const auto s = dyn::make_scheme(name);
    EXPECT_EQ(s->name(), name);
    EXPECT_EQ(s->order(), name == "backward-euler" ? 1 : 2);
    EXPECT_EQ(s->substeps(), name == "bathe" || name == "rho-bathe" ? 2 : 1);
  }
  EXPECT_EQ(dyn::make_scheme("newmark")->name(), "trapezoidal");
  EXPECT_EQ(dyn::make_scheme("hht-alpha")->name(), "hht");
  try {
    (void)dyn::make_scheme("wilson-theta");
    ADD_FAILURE() << "an unknown name must throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("rho-bathe"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)dyn::make_scheme("bathe", {.gamma = 1.0}), std::invalid_argument);
  EXPECT_THROW((void)dyn::make_scheme("rho-bathe", {.gamma = 0.5, .rho_infinity = 1.5}),
               std::invalid_argument);
  EXPECT_THROW((void)dyn::make_scheme("hht", {.alpha = -0.4}), std::invalid_argument);
  EXPECT_THROW((void)dyn::make_scheme("generalized-alpha", {.rho_infinity = 1.01}),
               std::invalid_argument);
}

TEST(DynamicsSchemes, RhoBatheWeightsAtRhoZeroAreTheStandardBathe) {
  // Eliminating the trapezoidal relation u1 - u0 = gamma h (v0 + v1) / 2 from eq. 12 gives
  // u2 = u0 + h (v0 / (2 (2 - g)) + v1 / (2 (2 - g)) + (1 - g) / (2 - g) v2): the published
  // rho_inf-Bathe weights at rho_inf = 0 must be these, for every gamma (exact arithmetic; 1e-15
  // is the rounding of a few operations on O(1) numbers).
  for (double g : {0.1, 0.3, 0.5, kGammaEqual, 0.7, 0.9}) {
    const dyn::RhoBatheWeights q = dyn::rho_bathe_weights(0.0, g);
    EXPECT_NEAR(q.q0, 1 / (2 * (2 - g)), 1e-15) << g;
    EXPECT_NEAR(q.q1, 1 / (2 * (2 - g)), 1e-15) << g;
    EXPECT_NEAR(q.q2, (1 - g) / (2 - g), 1e-15) << g;
  }
  // rho_inf = 1, gamma = 1/2: two trapezoidal half steps, u2 - u1 = h (v1 + v2) / 4.
  const dyn::RhoBatheWeights q = dyn::rho_bathe_weights(1.0, 0.5);
  EXPECT_NEAR(q.q0, 0.25, 1e-15);
  EXPECT_NEAR(q.q1, 0.5, 1e-15);
  EXPECT_NEAR(q.q2, 0.25, 1e-15);
}

TEST(DynamicsSchemes, EqualStiffnessSplitGivesOneEffectiveMassForBothSubsteps) {
  // DESIGN.md 6: gamma = 2 - sqrt(2) gives both Bathe sub-steps the same K_eff; in general the
  // first sub-step has 4 / (gamma h)^2 M, the second 1 / (q2 h)^2 M.
  EXPECT_NEAR(dyn::equal_stiffness_gamma(0.0), 2.0 - std::sqrt(2.0), 1e-15);
  for (double rho : {0.0, 0.2, 0.5, 0.8, 0.99, 1.0}) {
    const double g = dyn::equal_stiffness_gamma(rho);
    const dyn::RhoBatheWeights q = dyn::rho_bathe_weights(rho, g);
    EXPECT_GT(g, 0.0);
    EXPECT_LT(g, 1.0);
    EXPECT_NEAR(4.0 / (g * g), 1.0 / (q.q2 * q.q2), 1e-10 * 4.0 / (g * g)) << rho;
  }
  // The standard Bathe method at gamma = 2 - sqrt(2): c3^2 of eq. 12 equals 4 / gamma^2 too.
  const double g = kGammaEqual, c3 = (2 - g) / (1 - g);
  EXPECT_NEAR(c3 * c3, 4 / (g * g), 1e-12);
}

TEST(DynamicsSdof, OneStepMapEqualsThePublishedEquations) {
  // The integrator's one-step map (Newton on the sub-step balances, from unit states) against the
  // amplification matrix solved from the papers' equations: the same linear algebra in two
  // formulations, so equal to rounding: 1e-10 relative to ||A|| covers the condition of the
  // small solves at h / T = 2 (c_M h^2 = 16 against k h^2 = 158).
  const double m = 1.0, omega = 2 * pi;
  for (const Case& cs : all_cases())
    for (double xi : {0.0, 0.05})
      for (double h_over_t : {0.05, 0.3, 2.0}) {
        const double h = h_over_t, k = omega * omega * m, c = 2 * xi * omega * m;
        const Eigen::Matrix3d ref = reference_amplification(cs, h, m, c, k);
        const Eigen::Matrix3d got = integrator_amplification(cs, h, m, c, k);
        EXPECT_LE((got - ref).norm(), 1e-10 * std::max(1.0, ref.norm()))
            << cs.label() << " xi " << xi << " h/T " << h_over_t << "\nref\n"
            << ref << "\ngot\n"
            << got;
      }
}

TEST(DynamicsSdof, FirstOrderFormClosedFormsMatchTheAmplificationMatrix) {
  // For the trapezoidal rule, backward Euler and the Bathe methods, the principal eigenvalue of
  // the (u, v, a) amplification matrix must be the amplification factor of the first-order form
  // at z = omega h (-xi + i sqrt(1 - xi^2)), and the third eigenvalue 0 (the acceleration is
  // slaved to (u, v) by the balance at the step's end). Both from the same equations by different
  // algebra: 1e-12.
  const double m = 1.0, omega = 2 * pi;
  for (const Case& cs : all_cases()) {
    if (!is_first_order_form(cs)) continue;
    for (double xi : {0.0, 0.05})
      for (double h : {0.02, 0.1, 0.5}) {
        const double k = omega * omega * m, c = 2 * xi * omega * m;
        const Complex z = omega * h * Complex(-xi, std::sqrt(1 - xi * xi));
        const Complex closed = first_order_amplification(cs, z);
        const std::vector<Complex> l = eigenvalues(reference_amplification(cs, h, m, c, k));
        const Complex principal =
            std::abs(l[0] - closed) < std::abs(l[0] - std::conj(closed)) ? l[0] : std::conj(l[0]);
        EXPECT_LE(std::abs(principal - closed), 1e-12) << cs.label() << " h " << h;
        EXPECT_LE(std::abs(l[2]), 1e-10) << cs.label() << " h " << h;
      }
  }
}

TEST(DynamicsSdof, PeriodElongationAndAmplitudeDecay) {
  // Measured from the integrator's free vibration: u_n = A rho^n cos(n phase + psi) obeys
  // u_{n+1} = 2 rho cos(phase) u_n - rho^2 u_{n-1}; a least-squares fit of that recurrence over
  // steps 60 .. 60 + 400 (after the generalized-alpha's spurious root, |root| <= rho_inf, has
  // died out) gives rho and the phase, hence PE and AD. The reference: the principal eigenvalue
  // of the published equations' amplification matrix; for the trapezoidal rule also its closed
  // form, tan(phase / 2) = omega h / 2, |root| = 1 (no amplitude decay). The fit of an exact
  // recurrence is exact to rounding: 1e-8 on PE and AD.
  const double m = 1.0, omega = 2 * pi, k = omega * omega;
  for (const Case& cs : all_cases())
    for (double h : {0.02, 0.05, 0.1}) {
      const std::vector<double> u = free_vibration(cs, h, 470, m, 0.0, k, default_options(h));
      Eigen::MatrixXd x(400, 2);
      Eigen::VectorXd y(400);
      for (int i = 0; i < 400; ++i) {
        const auto n = static_cast<std::size_t>(60 + i);
        x(i, 0) = u[n];
        x(i, 1) = u[n - 1];
        y(i) = u[n + 1];
      }
      const Eigen::Vector2d pq = x.colPivHouseholderQr().solve(y);
      const double rho = std::sqrt(-pq(1)), phase = std::acos(pq(0) / (2 * rho));
      const Spectral meas = spectral_of(std::polar(rho, phase), omega * h);
      const Spectral ref =
          spectral_of(principal_root(reference_amplification(cs, h, m, 0, k)), omega * h);
      std::printf(
          "[ dynamics ] %-38s dt/T %.2f  PE %9.5f %%  AD %9.5f %%  (reference %9.5f %% "
          "%9.5f %%)\n",
          cs.label().c_str(), h, 100 * meas.pe, 100 * meas.ad, 100 * ref.pe, 100 * ref.ad);
      EXPECT_NEAR(meas.pe, ref.pe, 1e-8) << cs.label() << " dt/T " << h;
      EXPECT_NEAR(meas.ad, ref.ad, 1e-8) << cs.label() << " dt/T " << h;
      if (cs.name == "trapezoidal") {
        const double w = omega * h;
        EXPECT_NEAR(meas.pe, w / (2 * std::atan(w / 2)) - 1, 1e-8);
        EXPECT_NEAR(meas.ad, 0.0, 1e-8);
      }
      // Second-order schemes: PE and AD = O((omega h)^2), at dt/T = 0.1 below 5 % and 2.5 %;
      // backward Euler (first order) decays by a third of the amplitude per period already at
      // dt/T = 0.02.
      if (cs.name == "backward-euler") {
        EXPECT_GT(meas.ad, 0.3);
      } else {
        EXPECT_LT(std::abs(meas.pe), 0.05);
        EXPECT_LT(meas.ad, 0.025);
      }
    }
}

TEST(DynamicsSdof, MatchesTheClosedFormSolution) {
  // u(0) = 1, v(0) = 0 against u(t) = exp(-xi w t) (cos(wd t) + xi w / wd sin(wd t)), three
  // periods at dt/T = 0.01. Tolerance from the scheme's spectral error, derived from the reference
  // amplification matrix: after n steps the principal root has drifted by n |phase - wd h| in phase
  // and by n |ln rho + xi w h| in log-amplitude, plus O((w h)^2) from projecting the initial
  // state on it: tol = 1.5 (drift) + 2 (w h)^2.
  const double m = 1.0, omega = 2 * pi, k = omega * omega, h = 0.01;
  const int n = 300;
  for (const Case& cs : all_cases())
    for (double xi : {0.0, 0.05}) {
      const double c = 2 * xi * omega * m, wd = omega * std::sqrt(1 - xi * xi);
      const std::vector<double> u = free_vibration(cs, h, n, m, c, k, default_options(h));
      double err = 0.0;
      for (int i = 0; i <= n; ++i) {
        const double t = i * h;
        const double exact =
            std::exp(-xi * omega * t) * (std::cos(wd * t) + xi * omega / wd * std::sin(wd * t));
        err = std::max(err, std::abs(u[static_cast<std::size_t>(i)] - exact));
      }
      const Complex l = principal_root(reference_amplification(cs, h, m, c, k));
      const double drift =
          n * (std::abs(std::arg(l) - wd * h) + std::abs(std::log(std::abs(l)) + xi * omega * h));
      const double tol = 1.5 * drift + 2 * (omega * h) * (omega * h);
      std::printf("[ dynamics ] closed form, %-38s xi %.2f: max |u - u_exact| = %.3e (tol %.3e)\n",
                  cs.label().c_str(), xi, err, tol);
      EXPECT_LE(err, tol) << cs.label() << " xi " << xi;
    }
}

TEST(DynamicsSdof, SpectralRadiusAtLargeStepsIsRhoInfinity) {
  const double m = 1.0, omega = 2 * pi, k = omega * omega;
  // rho_inf-Bathe: the first-order-form factor tends to (q1 - q0) / q2, which the published
  // weights make rho_inf exactly (algebra in schemes.cpp); checked on a grid to rounding.
  for (double rho : {0.0, 0.3, 0.6, 1.0})
    for (double g : {0.3, 0.5, 0.7}) {
      const dyn::RhoBatheWeights q = dyn::rho_bathe_weights(rho, g);
      EXPECT_NEAR((q.q1 - q.q0) / q.q2, rho, 1e-14) << rho << " " << g;
      // The amplification matrix at h / T = 1e6: the principal roots are rho_inf + O(1 / (w h)).
      const Case cs{"rho-bathe", {.gamma = g, .rho_infinity = rho}};
      const double h = 1e6;
      EXPECT_NEAR(spectral_radius(reference_amplification(cs, h, m, 0, k)), rho, 1e-5);
      // The integrator: u_{n+1} / u_n -> rho_inf (real, positive: no sign flip, unlike the
      // generalized-alpha's -rho_inf).
      const std::vector<double> u = free_vibration(cs, h, 4, m, 0.0, k, default_options(h));
      if (rho > 0)
        EXPECT_NEAR(u[4] / u[3], rho, 1e-5) << cs.label();
      else
        EXPECT_LE(std::abs(u[2]), 1e-5) << cs.label();
    }
  // Generalized-alpha and HHT: their published limits (Chung & Hulbert 1993: rho_inf by
  // construction, a triple root -rho_inf; Hilber et al. 1977: (1 + a) / (1 - a)). The triple root
  // splits as (1 / (w h)^2)^(1/3): at w h = 6e6 about 1e-4, hence 1e-3.
  for (double rho : {0.0, 0.5, 0.8, 1.0}) {
    const Case cs{"generalized-alpha", {.rho_infinity = rho}};
    const double r = spectral_radius(reference_amplification(cs, 1e6, m, 0, k));
    EXPECT_NEAR(r, rho, 1e-3) << cs.label();
    EXPECT_NEAR(spectral_radius(integrator_amplification(cs, 1e6, m, 0, k)), r, 1e-8);
  }
  for (double a : {0.0, -0.1, -1.0 / 3.0}) {
    const Case cs{"hht", {.alpha = a}};
    EXPECT_NEAR(spectral_radius(reference_amplification(cs, 1e6, m, 0, k)), (1 + a) / (1 - a), 1e-3)
        << cs.label();
  }
  // Unconditional stability of every scheme: spectral radius <= 1 from w h = 0.01 to 1e6.
  for (const Case& cs : all_cases())
    for (double lw = -2; lw <= 6; lw += 0.25) {
      const double h = std::pow(10.0, lw) / omega;
      EXPECT_LE(spectral_radius(reference_amplification(cs, h, m, 0, k)), 1 + 1e-9)
          << cs.label() << " w h " << omega * h;
    }
}

TEST(DynamicsSdof, RayleighDampingIsTheViscousDampingItStandsFor) {
  // C = alpha M + beta K for a linear oscillator is the dashpot c = alpha m + beta k: the
  // trajectories must agree to rounding (1e-12), and both decay like exp(-xi w t) with
  // xi = alpha / (2 w) + beta w / 2 (checked loosely, 1e-3: the scheme's own decay at dt/T 0.005).
  const double m = 2.0, omega = 2 * pi, k = m * omega * omega, alpha = 0.3, beta = 0.002;
  const double c = alpha * m + beta * k, xi = alpha / (2 * omega) + beta * omega / 2;
  for (const Case& cs : {Case{"bathe", {.gamma = 0.5}}, Case{"trapezoidal", {}},
                         Case{"generalized-alpha", {.rho_infinity = 0.7}}}) {
    dyn::DynamicOptions o = default_options(0.005);
    const std::vector<double> viscous = free_vibration(cs, 0.005, 400, m, c, k, o);
    o.rayleigh = {alpha, beta};
    const std::vector<double> rayleigh = free_vibration(cs, 0.005, 400, m, 0.0, k, o);
    for (std::size_t i = 0; i < viscous.size(); ++i)
      ASSERT_NEAR(viscous[i], rayleigh[i], 1e-12) << cs.label() << " step " << i;
    const double t = 2.0;  // two periods: cos(wd t) ~ 1
    const double wd = omega * std::sqrt(1 - xi * xi);
    const double exact =
        std::exp(-xi * omega * t) * (std::cos(wd * t) + xi * omega / wd * std::sin(wd * t));
    EXPECT_NEAR(rayleigh.back(), exact, 1e-3) << cs.label();
  }
}

// ---------------------------------------------------------------------------------------------

std::unique_ptr<ChainSystem> linear_chain() {
  // Three masses, springs 100, 50, 200 (ground - 1 - 2 - 3): periods 0.16 .. 1.3 s.
  return std::make_unique<ChainSystem>(
      std::vector<double>{1.0, 2.0, 0.5},
      std::vector<ChainSystem::Spring>{{100.0, 0, 0}, {50.0, 0, 0}, {200.0, 0, 0}});
}

TEST(DynamicsEnergy, TrapezoidalRuleConservesEnergyInLinearFreeVibration) {
  // For M a + K u = 0 the trapezoidal rule conserves v.Mv/2 + u.Ku/2 exactly (Newmark average
  // acceleration: the energy change over a step is (du)^T (sum of the balances) = 0), at any
  // step size, here 0.25 s against a shortest period of 0.16 s. What remains is rounding: per
  // step a few eps of the energy, so 1e-13 per step and 1e-11 over 2000 steps. The Bathe method at
  // the same step must dissipate (its high modes: rho < 1), never gain.
  for (const std::string name : {"trapezoidal", "bathe"}) {
    auto sys = linear_chain();
    sys->u() = {0.01, -0.02, 0.03};
    dyn::TimeIntegrator ti(*sys, dyn::make_scheme(name), default_options(0.25));
    ti.initialize(0.0, to_view({0.1, 0.0, -0.2}));
    const dyn::DynamicReport rep = ti.advance_to(500.0);
    ASSERT_TRUE(rep.completed) << rep.message;
    const dyn::TimeSeries& s = ti.series();
    ASSERT_EQ(s.size(), 2001u);
    const double e0 = s.kinetic_energy[0] + s.strain_energy[0];
    double worst_step = 0.0, worst = 0.0;
    for (std::size_t i = 1; i < s.size(); ++i) {
      const double e = s.kinetic_energy[i] + s.strain_energy[i];
      const double ep = s.kinetic_energy[i - 1] + s.strain_energy[i - 1];
      worst_step = std::max(worst_step, std::abs(e - ep) / e0);
      worst = std::max(worst, std::abs(e - e0) / e0);
      if (name == "bathe") {
        EXPECT_LE(e, ep * (1 + 1e-13)) << "step " << i;
      }
    }
    const double last = s.kinetic_energy.back() + s.strain_energy.back();
    std::printf(
        "[ dynamics ] %s linear chain, dt 0.25 s, 2000 steps: max |dE|/E0 per step %.2e, "
        "overall %.2e, E_end/E0 = %.6f\n",
        name.c_str(), worst_step, worst, last / e0);
    if (name == "trapezoidal") {
      EXPECT_LE(worst_step, 1e-13);
      EXPECT_LE(worst, 1e-11);
    } else {
      EXPECT_LT(last / e0, 0.5);  // high modes at dt/T = 1.6 are all but gone
    }
  }
}

TEST(DynamicsSystem, FixedDofsStayFixedAndTheirReactionsAreNotResiduals) {
  // Mass 2 of the chain held: it must not move, and the large support reaction there must not
  // count in the convergence test (Newton converges in one iteration of a linear problem).
  auto sys = linear_chain();
  sys->fix(1);
  sys->u() = {0.02, 0.0, -0.01};
  sys->load = [](std::size_t i, double) { return i == 1 ? 1e6 : 0.0; };
  dyn::TimeIntegrator ti(*sys, dyn::make_scheme("bathe"), default_options(0.01));
  ti.initialize(0.0);
  const dyn::DynamicReport rep = ti.advance_to(1.0);
  ASSERT_TRUE(rep.completed) << rep.message;
  EXPECT_EQ(sys->u()[1], 0.0);
  EXPECT_EQ(ti.velocity()(1), 0.0);
  EXPECT_EQ(ti.acceleration()(1), 0.0);
  EXPECT_LE(rep.newton_iterations, 2 * rep.steps);  // one per sub-step
  EXPECT_NE(sys->u()[0], 0.02);
}

TEST(DynamicsSystem, ConfigurationGoesThroughTheSystemAndRatesThroughTransport) {
  // The integrator must place the system by set_increment(start, du) only, and hand every accepted
  // step's du and end rates to transport() exactly once: the hooks a shell uses for its finite
  // rotations. Checked on a chain whose hooks record what they see.
  struct Recorder final : public dyn::SecondOrderSystem {
    ChainSystem chain{{1.0, 2.0}, {{50.0, 0, 0}, {80.0, 0, 0}}};
    std::vector<std::vector<double>> transported;
    int set_increments = 0, updates = 0;
    std::size_t dofs() const override { return chain.dofs(); }
    std::unique_ptr<Snapshot> save() const override { return chain.save(); }
    void restore(const Snapshot& s) override { chain.restore(s); }
    void update(const Vector& du) override {
      ++updates;
      chain.update(du);
    }
    void set_increment(const Snapshot& start, const Vector& du) override {
      ++set_increments;
      chain.set_increment(start, du);
    }
    void transport(const Vector& du, const Vector&, const Vector&) override {
      transported.push_back(to_std(du));
    }
    bool evaluate(bool t) override { return chain.evaluate(t); }
    void internal_force(const Vector& f) const override { chain.internal_force(f); }
    void external_force(double t, const Vector& r) const override { chain.external_force(t, r); }
    void apply(dyn::Operator op, const Vector& x, const Vector& y) const override {
      chain.apply(op, x, y);
    }
    dyn::SparseMatrix assemble(dyn::Operator op) const override { return chain.assemble(op); }
  } sys;
  sys.chain.u() = {0.1, -0.05};
  dyn::TimeIntegrator ti(sys, dyn::make_scheme("bathe"), default_options(0.02));
  std::vector<std::vector<double>> positions;
  ti.on_step = [&](const dyn::StepRecord&) { positions.push_back(sys.chain.u()); };
  ti.initialize(0.0);
  ASSERT_TRUE(ti.advance_to(0.2).completed);
  ASSERT_EQ(sys.transported.size(), 10u);
  ASSERT_EQ(positions.size(), 11u);
  for (std::size_t s = 0; s < 10; ++s)
    for (std::size_t i = 0; i < 2; ++i)
      EXPECT_NEAR(sys.transported[s][i], positions[s + 1][i] - positions[s][i], 1e-15);
  EXPECT_GT(sys.set_increments, 0);
  EXPECT_EQ(sys.updates, 0);  // never moved by the integrator itself
}

// ---------------------------------------------------------------------------------------------
// Nonlinear: a double pendulum of two unit masses on elastic bars (k = 1000, rest length 1),
// released horizontally under gravity: large rotations, the bars' geometric stiffness, an axial
// period of about 0.14 s beside the swing.

struct Trajectory {
  std::vector<double> u, v;
  dyn::DynamicReport report;
};

Trajectory run_pendulum(const Case& cs, double h, double t_end, dyn::DynamicOptions o) {
  auto sys = double_pendulum();
  o.dt = h;
  dyn::TimeIntegrator ti(*sys, dyn::make_scheme(cs.name, cs.p), o);
  ti.initialize(0.0);
  Trajectory tr;
  tr.report = ti.advance_to(t_end);
  tr.u = sys->u();
  tr.v = to_std(ti.velocity());
  return tr;
}

/// The RK4 reference from rest (core/dynamics/reference_systems.hpp).
void rk4_pendulum(double h, double t_end, std::vector<double>& x, std::vector<double>& v) {
  auto sys = double_pendulum();
  x = sys->u();
  v.assign(x.size(), 0.0);
  dyn::reference::rk4(*sys, h, t_end, x, v);
}

double max_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, std::abs(a[i] - b[i]));
  return d;
}

TEST(DynamicsNonlinear, RhoBatheReducesToBatheAndToTrapezoidalHalfSteps) {
  // Nonlinear, large rotations: rho_inf-Bathe at rho_inf = 0 is the standard Bathe method for
  // any gamma, and at rho_inf = 1, gamma = 1/2 the trapezoidal rule at h / 2. Newton to 1e-12:
  // the runs agree to the Newton tolerance times the conditioning, 1e-8 in positions (m).
  const dyn::DynamicOptions o = default_options(0.01);
  for (double g : {0.5, kGammaEqual, 0.3}) {
    const Trajectory a = run_pendulum({"bathe", {.gamma = g}}, 0.01, 1.0, o);
    const Trajectory b =
        run_pendulum({"rho-bathe", {.gamma = g, .rho_infinity = 0.0}}, 0.01, 1.0, o);
    ASSERT_TRUE(a.report.completed && b.report.completed);
    EXPECT_LE(max_diff(a.u, b.u), 1e-8) << g;
    EXPECT_LE(max_diff(a.v, b.v), 1e-7) << g;
  }
  const Trajectory a =
      run_pendulum({"rho-bathe", {.gamma = 0.5, .rho_infinity = 1.0}}, 0.01, 1.0, o);
  const Trajectory b = run_pendulum({"trapezoidal", {}}, 0.005, 1.0, o);
  ASSERT_TRUE(a.report.completed && b.report.completed);
  EXPECT_LE(max_diff(a.u, b.u), 1e-8);
  EXPECT_LE(max_diff(a.v, b.v), 1e-7);
}

TEST(DynamicsNonlinear, TemporalConvergenceOrder) {
  // Errors at t = 1 s against RK4 at h = 1e-5 (its error ~ (w h)^4 ~ 1e-14, far below the
  // schemes'), for h = 0.01 / 2^j. Observed order from the last two refinements: 2 for the
  // second-order schemes, 1 for backward Euler; the window [1.8, 2.25] / [0.85, 1.15] allows for
  // the next term of the error expansion at these steps.
  std::vector<double> xr, vr;
  rk4_pendulum(1e-5, 1.0, xr, vr);
  for (const Case& cs : all_cases()) {
    std::vector<double> err;
    for (double h : {0.01, 0.005, 0.0025, 0.00125}) {
      const Trajectory t = run_pendulum(cs, h, 1.0, default_options(h));
      ASSERT_TRUE(t.report.completed) << cs.label() << ": " << t.report.message;
      err.push_back(std::max(max_diff(t.u, xr), 0.1 * max_diff(t.v, vr)));
    }
    const double p1 = std::log2(err[1] / err[2]), p2 = std::log2(err[2] / err[3]);
    std::printf("[ dynamics ] order, %-38s errors %.2e %.2e %.2e %.2e  orders %.2f %.2f\n",
                cs.label().c_str(), err[0], err[1], err[2], err[3], p1, p2);
    if (cs.name == "backward-euler") {
      EXPECT_GE(p2, 0.85) << cs.label();
      EXPECT_LE(p2, 1.15) << cs.label();
    } else {
      EXPECT_GE(p2, 1.8) << cs.label();
      EXPECT_LE(p2, 2.25) << cs.label();
    }
  }
}

TEST(DynamicsNonlinear, KrylovSolversGiveTheDirectSolversTrajectory) {
  // The same run with every linear solver: K_eff of the double pendulum is SPD (bars in tension,
  // c_M M dominant), so CG, MINRES and GMRES all apply; with the Krylov tolerance at 1e-13 the
  // Newton iterates agree with the direct ones to about that, 1e-9 m after 100 steps.
  const Case cs{"bathe", {.gamma = 0.5}};
  dyn::DynamicOptions o = default_options(0.01);
  const Trajectory ref = run_pendulum(cs, 0.01, 1.0, o);
  o.krylov.relative_tolerance = 1e-13;
  for (auto s : {dyn::LinearSolver::cg_jacobi, dyn::LinearSolver::cg_block_jacobi,
                 dyn::LinearSolver::minres_jacobi, dyn::LinearSolver::minres_block_jacobi,
                 dyn::LinearSolver::gmres_block_jacobi}) {
    o.linear_solver = s;
    const Trajectory t = run_pendulum(cs, 0.01, 1.0, o);
    ASSERT_TRUE(t.report.completed) << dyn::to_string(s) << ": " << t.report.message;
    EXPECT_GT(t.report.linear_iterations, 0);
    EXPECT_LE(max_diff(t.u, ref.u), 1e-9) << dyn::to_string(s);
  }
}

TEST(DynamicsNonlinear, TwoThreadsGiveTheSerialTrajectory) {
  // The integrator's vector kernels dispatch to OpenMP with 2 threads: the reductions (norms, work
  // integrals) then round differently, nothing else changes, so the runs agree to rounding
  // amplified by 30 nonlinear steps: 1e-11 m.
  const Case cs{"bathe", {.gamma = 0.5}};
  const Trajectory serial = run_pendulum(cs, 0.01, 0.3, default_options(0.01));
  ctrfe::exec::initialize(2);
  const Trajectory omp = run_pendulum(cs, 0.01, 0.3, default_options(0.01));
  ctrfe::exec::initialize(1);
  ASSERT_TRUE(serial.report.completed && omp.report.completed);
  EXPECT_LE(max_diff(serial.u, omp.u), 1e-11);
}

TEST(DynamicsNonlinear, EffectiveOperatorMatchesItsAssembledForm) {
  // The three forms of K_eff (operator, sparse matrix, block diagonal) describe one matrix.
  auto sys = double_pendulum();
  sys->fix(1);  // y of the first mass held: masking on
  ASSERT_TRUE(sys->evaluate(true));
  const dyn::EffectiveCoefficients c{16e4, 0.0, 1.3};
  const Vector free = dyn::free_mask(*sys);
  const dyn::EffectiveOperator op(*sys, c, free);
  const dyn::SparseMatrix a = dyn::assemble_effective(*sys, c, free);
  const auto blocks = dyn::effective_block_diagonal(*sys, c, free);
  const Eigen::MatrixXd dense = Eigen::MatrixXd(a);
  for (std::size_t j = 0; j < 4; ++j) {
    Vector x("x", 4), y("y", 4);
    x(j) = 1.0;
    op.apply(x, y);
    for (std::size_t i = 0; i < 4; ++i) {
      const auto ii = static_cast<Eigen::Index>(i), jj = static_cast<Eigen::Index>(j);
      EXPECT_NEAR(y(i), dense(ii, jj), 1e-9 * dense.norm());
      if (i / 2 == j / 2) {
        EXPECT_NEAR(blocks(i / 2, i % 2, j % 2), dense(ii, jj), 1e-9 * dense.norm());
      }
      if (i == 1 || j == 1) {
        EXPECT_EQ(dense(ii, jj), i == j ? 1.0 : 0.0);
      }
    }
  }
}

TEST(DynamicsNonlinear, StiffPendulumTrapezoidalRuleUnstableBatheMethodStable) {
  // Bathe & Baig (2005, Computers & Structures 83, 2513-2524) and Bathe (2007, Computers &
  // Structures 85, 437-445) show that for a pendulum whose rod is a stiff spring, integrated with
  // a time step far larger than the rod's axial period, the trapezoidal rule's energy grows
  // without bound (the solution "blows up") while the Bathe method's stays bounded. Our
  // instance (parameters ours, not the papers'): a unit mass on a rod of length 1 and axial
  // stiffness k = 1e6 (axial period 6.3 ms), released horizontally from rest under gravity
  // (swing period 2.4 s), dt = 0.05 s (8 axial periods, 48 steps a swing), 20 s. Energy E = K +
  // U - W_gravity, exactly 0 in the continuum; scale m g L = 9.81 J. Published behaviour
  // reproduced if the trapezoidal rule's E passes +10 m g L (energy created from nothing) and the
  // Bathe method's E never goes above +1e-6 m g L (it can only dissipate: rho < 1 at the rod's
  // frequency) nor below -0.2 m g L (bounded: the swing survives, dissipated by a few %).
  const double mgl = 9.81, k = 1e6, h = 0.05, t_end = 20.0;
  dyn::DynamicOptions o = default_options(h);
  o.newton.max_iterations = 50;
  o.newton.tolerance = 1e-10;
  o.stepping.max_cuts = 0;  // the published runs are at a fixed step
  const auto run = [&](const Case& cs, double& e_min, double& e_max, double& t_blow) {
    PlanarSystem sys({1.0, 0.0}, {1.0}, {{-1, 0, k, 1.0, 0.0, 0.0}}, 9.81);
    dyn::TimeIntegrator ti(sys, dyn::make_scheme(cs.name, cs.p), o);
    ti.initialize(0.0);
    const dyn::DynamicReport rep = ti.advance_to(t_end);
    const dyn::TimeSeries& s = ti.series();
    e_min = 1e300;
    e_max = -1e300;
    t_blow = INFINITY;
    for (std::size_t i = 0; i < s.size(); ++i) {
      const double e = (s.kinetic_energy[i] + s.strain_energy[i] - s.external_work[i]) / mgl;
      e_min = std::min(e_min, e);
      e_max = std::max(e_max, e);
      if (e > 10 && !std::isfinite(t_blow)) t_blow = s.time[i];
    }
    std::printf(
        "[ dynamics ] stiff pendulum, %-36s %s at t = %5.2f s, E/mgL in [%+.3e, "
        "%+.3e], E > 10 mgL from t = %.2f s, %ld Newton iterations\n",
        cs.label().c_str(), rep.completed ? "completed" : "stopped", rep.time, e_min, e_max, t_blow,
        rep.newton_iterations);
    return rep;
  };
  double e_min = 0, e_max = 0, t_blow = 0;
  (void)run({"trapezoidal", {}}, e_min, e_max, t_blow);
  EXPECT_GT(e_max, 10.0) << "the trapezoidal rule stayed stable";
  for (const Case& cs :
       {Case{"bathe", {.gamma = 0.5}}, Case{"rho-bathe", {.gamma = 0.5, .rho_infinity = 0.0}}}) {
    const dyn::DynamicReport rep = run(cs, e_min, e_max, t_blow);
    EXPECT_TRUE(rep.completed) << cs.label() << ": " << rep.message;
    EXPECT_LE(e_max, 1e-6) << cs.label();
    EXPECT_GE(e_min, -0.2) << cs.label();
  }
  // For the record: the dissipative alpha methods, stable here too (not asserted: the papers'
  // point is that the Bathe method needs no parameter for it).
  for (const Case& cs :
       {Case{"hht", {.alpha = -0.05}}, Case{"generalized-alpha", {.rho_infinity = 0.8}},
        Case{"rho-bathe", {.gamma = 0.5, .rho_infinity = 0.8}}})
    (void)run(cs, e_min, e_max, t_blow);
}

// ---------------------------------------------------------------------------------------------

TEST(DynamicsAdaptive, HardStepIsCutAndTheStepGrowsBack) {
  // A hardening spring (k = 1, k3 = 1e6) hit at t = 1 s by a step load of 1e4: at the nominal
  // step (0.25 s) the inertia term 16 / h^2 = 256 is tiny beside the spring's tangent at the new
  // equilibrium (1.4e5), so Newton from the zero-increment predictor overshoots to u = 37 and needs
  // about 13 iterations back down the cubic: with at most 6 allowed, the step must be cut until
  // the inertia holds the first iterate near the answer. Then the motion (370 rad/s, far above
  // 1 / h) is damped out by the scheme, steps are easy and dt must double back to nominal. The
  // reference for the end state is the static equilibrium k u + k3 u^3 = 1e4 (solved here by
  // Newton): 1e-9 relative, the scheme's L-stability having removed the oscillation by t = 10 s.
  auto sys = std::make_unique<ChainSystem>(std::vector<double>{1.0},
                                           std::vector<ChainSystem::Spring>{{1.0, 1e6, 1.0}});
  sys->load = [](std::size_t, double t) { return t >= 1.0 - 1e-12 ? 1e4 : 0.0; };
  dyn::DynamicOptions o = default_options(0.25);
  o.newton.max_iterations = 6;
  o.predictor = dyn::Predictor::zero_increment;
  dyn::TimeIntegrator ti(*sys, dyn::make_scheme("bathe"), o);
  ti.initialize(0.0);
  const dyn::DynamicReport rep = ti.advance_to(10.0);
  ASSERT_TRUE(rep.completed) << rep.message;
  const dyn::TimeSeries& s = ti.series();
  std::string steps;
  for (std::size_t i = 1; i < s.size() && i < 24; ++i) {
    char buf[32];
    std::snprintf(buf, sizeof buf, " %.4g", s.dt[i]);
    steps += buf;
  }
  std::printf(
      "[ dynamics ] adaptive: %ld steps, %ld cuts, smallest dt %.4g, %ld Newton "
      "iterations; dt:%s ...\n",
      rep.steps, rep.cuts, rep.smallest_step, rep.newton_iterations, steps.c_str());
  EXPECT_GE(rep.cuts, 1);
  EXPECT_LT(rep.smallest_step, 0.25);
  // Grown back to nominal after the last cut (the very last step may be clipped to t_end).
  std::size_t last_cut = 0;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s.cuts[i] > 0) last_cut = i;
  ASSERT_GT(last_cut, 0u);
  EXPECT_DOUBLE_EQ(*std::max_element(s.dt.begin() + static_cast<long>(last_cut), s.dt.end()), 0.25);
  EXPECT_DOUBLE_EQ(rep.largest_step, 0.25);
  long cut_rows = 0;
  for (int c : s.cuts) cut_rows += c;
  EXPECT_EQ(cut_rows, rep.cuts);  // every cut recorded against the step it delayed
  double u = 0.2;
  for (int i = 0; i < 50; ++i) u -= (u + 1e6 * u * u * u - 1e4) / (1 + 3e6 * u * u);
  EXPECT_NEAR(sys->u()[0], u, 1e-9 * u);
}

TEST(DynamicsAdaptive, AcceptanceTestBoundsTheMotionPerStepAndTheStepGrowsBack) {
  // accept_step as an accuracy bound: an undamped oscillator (T = 1 s, u0 = 1) stepped at T / 10
  // with no step allowed to move u by more than 0.25. Mid-swing (|v| = 2 pi) a nominal step
  // moves u by 0.63, so it must be cut (to T / 40); near the turning points it moves u by
  // omega^2 dt^2 / 2 = 0.2 and stands, so the step must grow back to nominal. Every accepted step
  // keeps the bound exactly (the test is applied to the state that is accepted), and the
  // rejections are counted as cuts.
  auto sys = oscillator(1.0, 0.0, 4 * pi * pi);
  sys->u()[0] = 1.0;
  dyn::DynamicOptions o = default_options(0.1);
  dyn::TimeIntegrator ti(*sys, dyn::make_scheme("bathe"), o);
  double u_start = 1.0, largest_move = 0.0;
  ti.accept_step = [&](double) { return std::abs(sys->u()[0] - u_start) <= 0.25; };
  ti.on_step = [&](const dyn::StepRecord&) {
    largest_move = std::max(largest_move, std::abs(sys->u()[0] - u_start));
    u_start = sys->u()[0];
  };
  ti.initialize(0.0);
  const dyn::DynamicReport rep = ti.advance_to(2.0);
  ASSERT_TRUE(rep.completed) << rep.message;
  std::printf(
      "[ dynamics ] acceptance bound: %ld steps, %ld cuts, dt %.4g .. %.4g, largest move %.3f\n",
      rep.steps, rep.cuts, rep.smallest_step, rep.largest_step, largest_move);
  EXPECT_LE(largest_move, 0.25);
  EXPECT_GE(rep.cuts, 4);  // at least one per half period (four in 2 s)
  EXPECT_LE(rep.smallest_step, 0.1 / 4);
  EXPECT_DOUBLE_EQ(rep.largest_step, 0.1);
  // A bound no step can meet ends the run with a diagnosis that says so.
  dyn::TimeIntegrator t2(*sys, dyn::make_scheme("bathe"), o);
  t2.accept_step = [](double) { return false; };
  t2.initialize(0.0);
  const dyn::DynamicReport r2 = t2.advance_to(1.0);
  EXPECT_FALSE(r2.completed);
  EXPECT_NE(r2.message.find("converged but rejected"), std::string::npos) << r2.message;
  EXPECT_NE(r2.message.find("acceptance test"), std::string::npos) << r2.message;
}

TEST(DynamicsAdaptive, AStepThatCannotConvergeIsDiagnosed) {
  // The system rejects every configuration from t = 0.55 s on (a structure that breaks): the
  // integrator must creep up to it by halving, then stop after max_cuts halvings in a row with
  // a diagnosis naming the scheme, the time, the step size and why, and keep the last good state.
  auto sys = oscillator(1.0, 0.0, 100.0);
  sys->u()[0] = 0.01;
  sys->break_time = 0.55;
  dyn::DynamicOptions o = default_options(0.1);
  o.stepping.max_cuts = 5;
  dyn::TimeIntegrator ti(*sys, dyn::make_scheme("rho-bathe", {.gamma = 0.5, .rho_infinity = 0.3}),
                         o);
  ti.initialize(0.0);
  const dyn::DynamicReport rep = ti.advance_to(1.0);
  std::printf("[ dynamics ] failure diagnosis: %s\n", rep.message.c_str());
  EXPECT_FALSE(rep.completed);
  EXPECT_LT(rep.time, 0.55);
  EXPECT_GT(rep.time, 0.55 - 0.1 / 32);  // crept to within the smallest step tried
  EXPECT_DOUBLE_EQ(ti.time(), rep.time);
  EXPECT_NE(rep.message.find("rho-bathe"), std::string::npos);
  EXPECT_NE(rep.message.find("rejected the configuration"), std::string::npos);
  EXPECT_NE(rep.message.find("after 5 step cuts"), std::string::npos);
  EXPECT_LE(rep.failed_step, 0.1 / 32);  // at least max_cuts halvings below nominal
  EXPECT_NE(rep.message.find("dt = " + ctrfe::solvers::scientific(rep.failed_step)),
            std::string::npos);
  EXPECT_NE(rep.message.find("residual history"), std::string::npos);
  // A load that turns to NaN: the residual is not finite, said so, with its history.
  auto sys2 = oscillator(1.0, 0.0, 100.0);
  sys2->u()[0] = 0.01;
  sys2->load = [](std::size_t, double t) { return t > 0.3 ? std::nan("") : 0.0; };
  dyn::DynamicOptions o2 = default_options(0.1);
  o2.stepping.max_cuts = 2;
  dyn::TimeIntegrator t2(*sys2, dyn::make_scheme("trapezoidal"), o2);
  t2.initialize(0.0);
  const dyn::DynamicReport r2 = t2.advance_to(1.0);
  std::printf("[ dynamics ] failure diagnosis: %s\n", r2.message.c_str());
  EXPECT_FALSE(r2.completed);
  EXPECT_NE(r2.message.find("non-finite residual"), std::string::npos);
  EXPECT_FALSE(r2.last_residuals.empty());
}

}  // namespace
