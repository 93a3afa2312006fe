// SPDX-License-Identifier: MIT
/// @file dynamics.cpp
/// The implicit time integrators of core/dynamics (docs/dynamics.md) run through their
/// TimeIntegrator on small point-mass systems, against references no one here wrote:
/// - the single-DOF oscillator's period elongation and amplitude decay, measured from a free run,
///   against the principal eigenvalue of the amplification matrix solved from each scheme's
///   published equations (Newmark 1959; Hilber, Hughes & Taylor 1977; Chung & Hulbert 1993;
///   Bathe & Baig 2005 / Bathe 2007; Noh & Bathe 2019), written out as one-step linear systems
///   in dynamics::reference (core/dynamics/reference_systems.hpp, apart from schemes.cpp), and,
///   for the trapezoidal rule and backward Euler, against their closed forms;
/// - the spectral radius of the integrator's one-step map at dt / T = 1e6 against each scheme's
///   published rho_inf;
/// - the trapezoidal rule's exact energy conservation on the linear oscillator;
/// - the behaviour published by Bathe & Baig (2005) and Bathe (2007) for a pendulum on a stiff
///   elastic rod (the trapezoidal rule's energy grows without bound, the Bathe method's does not);
/// - the temporal order on a nonlinear double pendulum against an RK4 solution with a step a
///   thousand times finer than the finest tested.
/// The rows' element column names the integrator (Scheme::describe()); the systems are point
/// masses, not shell elements: dynamics::reference's, which the unit tests of tests/dynamics use
/// too.

#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <memory>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "apps/verification/cases/dynamics_cases.hpp"
#include "core/dynamics/reference_systems.hpp"
#include "core/dynamics/schemes.hpp"
#include "core/dynamics/time_integrator.hpp"
#include "io/scene_error.hpp"

namespace ctrfe::verification {

namespace {

namespace dyn = dynamics;
namespace ref = dynamics::reference;
using dyn::Vector;
using Complex = std::complex<double>;
using std::numbers::pi;

Vector view_of(const std::vector<double>& x) {
  Vector v("verification::v", x.size());
  for (std::size_t i = 0; i < x.size(); ++i) v(i) = x[i];
  return v;
}

// ---------------------------------------------------------------------------------------------
// The scheme of a scene: `scheme` (a name of dyn::scheme_names()), `gamma`, `rho_infinity`,
// `alpha` as in dyn::SchemeParameters.

struct SchemeChoice {
  std::string name;   ///< canonical ("bathe", ...)
  std::string label;  ///< describe(): the rows' element column
  dyn::SchemeParameters p;
  double rho = 0.0;  ///< rho_infinity resolved (rho-bathe, generalized-alpha)
};

SchemeChoice scheme_of(const CaseInput& in, const std::string& fallback) {
  SchemeChoice s;
  s.p.gamma = in.number("gamma", 0.5);
  s.p.rho_infinity = in.number("rho_infinity", -1.0);
  s.p.alpha = in.number("alpha", -0.05);
  try {
    const auto scheme = dyn::make_scheme(in.string("scheme", fallback), s.p);
    s.name = scheme->name();
    s.label = scheme->describe();
  } catch (const std::invalid_argument& e) {
    throw SceneError(in.file, "verification.scheme", e.what());
  }
  s.rho = s.p.rho_infinity >= 0 ? s.p.rho_infinity : (s.name == "generalized-alpha" ? 0.5 : 0.0);
  s.p.rho_infinity = s.rho;
  return s;
}

dyn::DynamicOptions tight_options(double dt) {
  dyn::DynamicOptions o;
  o.dt = dt;
  o.newton.tolerance = 1e-12;
  return o;
}

std::string fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

/// A row for a one-sided bound "computed >= bound": rel_error is the shortfall (bound - computed)
/// / |bound|, 0 when the bound holds; the row passes when it is <= tolerance.
Row at_least(const CaseInput& in, std::string element, std::string mesh, std::string quantity,
             double computed, double bound, double tolerance, std::string source) {
  Row r = compare(in.label, std::move(element), std::move(mesh), std::move(quantity), computed,
                  bound, tolerance, std::move(source));
  r.rel_error =
      std::isnan(computed) ? computed : std::max(0.0, (bound - computed) / std::abs(bound));
  r.pass = r.rel_error <= tolerance;
  return r;
}

/// The integrator's own one-step map of the oscillator, column j from the unit state e_j.
Eigen::Matrix3d integrator_amplification(const SchemeChoice& s, double h, double m, double k) {
  Eigen::Matrix3d a;
  for (int j = 0; j < 3; ++j) {
    const auto sys = ref::oscillator(m, 0.0, k);
    sys->u()[0] = j == 0 ? 1.0 : 0.0;
    dyn::TimeIntegrator ti(*sys, dyn::make_scheme(s.name, s.p), tight_options(h));
    ti.initialize(0.0, view_of({j == 1 ? 1.0 : 0.0}), view_of({j == 2 ? 1.0 : 0.0}));
    if (!ti.try_step(h)) throw std::runtime_error(s.label + ": a step at dt = 1e6 T failed");
    a.col(j) << sys->u()[0], ti.velocity()(0), ti.acceleration()(0);
  }
  return a;
}

}  // namespace

/// Single-DOF oscillator m = 1, omega = 2 pi (T = 1 s), released from u = 1 at rest and run for
/// 470 steps of dt = T * mesh / 1000 with the scene's scheme. The run obeys u_{n+1} = 2 rho
/// cos(phase) u_n - rho^2 u_{n-1} once the spurious roots have died out; a least-squares fit of
/// that recurrence over steps 60 .. 460 gives rho and the phase, hence the period elongation PE =
/// omega dt / phase - 1 and the amplitude decay per period AD = 1 - rho^(2 pi / phase). The
/// references: the principal eigenvalue of the amplification matrix solved from the scheme's
/// published equations, and, for the trapezoidal rule and backward Euler, the closed forms
/// tan(phase / 2) = Omega / 2, |l| = 1 and l = 1 / (1 - i Omega). Then the spectral radius of the
/// integrator's one-step map at dt / T = 1e6 against the scheme's published rho_inf.
/// meshes: dt / T in thousandths. Keys: scheme, gamma, rho_infinity, alpha (dyn::SchemeParameters),
/// rho_tolerance (the spectral-radius row's).
std::vector<Row> sdof_oscillator(const CaseInput& in) {
  const SchemeChoice s = scheme_of(in, "bathe");
  const double m = 1.0, omega = 2 * pi, k = omega * omega;
  const int steps = 470, first = 60, fitted = 400;
  std::vector<Row> rows;
  const std::string source_matrix =
      s.name == "trapezoidal" ? "Newmark 1959 (beta 1/4, gamma 1/2): amplification matrix"
      : s.name == "hht"       ? "Hilber, Hughes & Taylor 1977, EESD 5: amplification matrix"
      : s.name == "generalized-alpha"
          ? "Chung & Hulbert 1993, J. Appl. Mech. 60: amplification matrix"
      : s.name == "backward-euler" ? "backward Euler difference equations: amplification matrix"
      : s.name == "bathe" ? "Bathe & Baig 2005, C&S 83; Bathe 2007, C&S 85: amplification matrix"
                          : "Noh & Bathe 2019, C&S 212: amplification matrix";
  for (std::size_t i = 0; i < in.meshes.size(); ++i) {
    const double h = in.meshes[i] / 1000.0, omega_h = omega * h;
    const auto sys = ref::oscillator(m, 0.0, k);
    sys->u()[0] = 1.0;
    dyn::TimeIntegrator ti(*sys, dyn::make_scheme(s.name, s.p), tight_options(h));
    std::vector<double> u;  // on_step sees the initial state too
    ti.on_step = [&](const dyn::StepRecord&) { u.push_back(sys->u()[0]); };
    ti.initialize(0.0);
    const dyn::DynamicReport rep = ti.advance_to(steps * h);
    if (!rep.completed || u.size() != std::size_t(steps + 1))
      throw std::runtime_error(s.label + ": free run failed: " + rep.message);
    Eigen::MatrixXd x(fitted, 2);
    Eigen::VectorXd y(fitted);
    for (int j = 0; j < fitted; ++j) {
      const auto n = std::size_t(first + j);
      x(j, 0) = u[n];
      x(j, 1) = u[n - 1];
      y(j) = u[n + 1];
    }
    const Eigen::Vector2d pq = x.colPivHouseholderQr().solve(y);
    const double rho = std::sqrt(-pq(1)), phase = std::acos(pq(0) / (2 * rho));
    const ref::Spectral meas = ref::spectral_of(std::polar(rho, phase), omega_h);
    // The published equations' amplification matrix (written from the papers, not from
    // core/dynamics/schemes.cpp), undamped.
    const Eigen::Matrix3d a = ref::published_amplification(s.name, s.p, h, m, 0.0, k);
    const ref::Spectral pub = ref::spectral_of(ref::principal_root(a), omega_h);
    const std::string mesh = "dt/T = " + fmt("%g", h) + ", 1 DOF, free run";
    const double tol = in.tolerances[i];
    rows.push_back(compare(in.label, s.label, mesh, "period elongation T_num / T - 1", meas.pe,
                           pub.pe, tol, source_matrix));
    if (std::abs(pub.ad) < 1e-12)
      rows.push_back(compare_to_zero(in.label, s.label, mesh,
                                     "amplitude decay per period (scale 1)", meas.ad, 1.0, tol,
                                     source_matrix + " (|l| = 1)"));
    else
      rows.push_back(compare(in.label, s.label, mesh, "amplitude decay per period", meas.ad, pub.ad,
                             tol, source_matrix));
    if (s.name == "trapezoidal")
      rows.push_back(compare(in.label, s.label, mesh, "period elongation T_num / T - 1", meas.pe,
                             omega_h / (2 * std::atan(omega_h / 2)) - 1, tol,
                             "closed form: tan(phase / 2) = omega dt / 2 (average acceleration)"));
    if (s.name == "backward-euler") {
      const Complex l = 1.0 / Complex(1.0, -omega_h);
      const ref::Spectral c = ref::spectral_of(l, omega_h);
      const char* src = "closed form: l = 1 / (1 - i omega dt) (first-order form)";
      rows.push_back(compare(in.label, s.label, mesh, "period elongation T_num / T - 1", meas.pe,
                             c.pe, tol, src));
      rows.push_back(
          compare(in.label, s.label, mesh, "amplitude decay per period", meas.ad, c.ad, tol, src));
    }
  }
  // dt / T -> infinity: the spectral radius of the integrator's one-step map (from unit states).
  const double h_large = 1e6;
  const std::vector<Complex> l = ref::eigenvalues(integrator_amplification(s, h_large, m, k));
  const double radius = std::abs(l[0]);
  const double rho_tol = in.number("rho_tolerance", 1e-3);
  double rho_inf = 0.0;
  std::string rho_source;
  if (s.name == "bathe") {
    rho_source = "Bathe & Baig 2005; Bathe 2007: rho_inf = 0 (gamma = 0.5)";
  } else if (s.name == "rho-bathe") {
    rho_inf = s.rho;
    rho_source = "Noh & Bathe 2019, C&S 212: rho_inf as prescribed";
  } else if (s.name == "trapezoidal") {
    rho_inf = 1.0;
    rho_source = "trapezoidal rule: |(1 + z/2) / (1 - z/2)| = 1 on the imaginary axis";
  } else if (s.name == "hht") {
    rho_inf = (1 + s.p.alpha) / (1 - s.p.alpha);
    rho_source = "Hilber, Hughes & Taylor 1977: rho_inf = (1 + alpha) / (1 - alpha)";
  } else if (s.name == "generalized-alpha") {
    rho_inf = s.rho;
    rho_source = "Chung & Hulbert 1993: rho_inf as prescribed (triple root -rho_inf)";
  } else {
    rho_source = "backward Euler: L-stable, |1 / (1 - z)| -> 0";
  }
  const std::string mesh = "dt/T = 1e6, one-step map";
  if (rho_inf == 0.0)
    rows.push_back(compare_to_zero(in.label, s.label, mesh, "spectral radius (scale 1)", radius,
                                   1.0, rho_tol, rho_source));
  else
    rows.push_back(
        compare(in.label, s.label, mesh, "spectral radius", radius, rho_inf, rho_tol, rho_source));
  return rows;
}

/// The trapezoidal rule conserves v.Mv/2 + u.Ku/2 of a linear system exactly, at any step (the
/// energy change over a step is du . (sum of the two balances) = 0; Newmark's average
/// acceleration method; e.g. Hughes 1987, The Finite Element Method, ch. 9): the oscillator m = 1,
/// omega = 2 pi, from u = 1, v = omega / 2, run for `steps` steps (default 2000) of dt = T * mesh
/// / 1000; the row is max_n |E_n - E_0| / E_0, rounding only. meshes: dt / T in thousandths.
std::vector<Row> sdof_trapezoidal_energy(const CaseInput& in) {
  const SchemeChoice s = scheme_of(in, "trapezoidal");
  const double m = 1.0, omega = 2 * pi, k = omega * omega;
  const int steps = int(in.number("steps", 2000));
  std::vector<Row> rows;
  for (std::size_t i = 0; i < in.meshes.size(); ++i) {
    const double h = in.meshes[i] / 1000.0;
    const auto sys = ref::oscillator(m, 0.0, k);
    sys->u()[0] = 1.0;
    dyn::TimeIntegrator ti(*sys, dyn::make_scheme(s.name, s.p), tight_options(h));
    ti.initialize(0.0, view_of({0.5 * omega}));
    const dyn::DynamicReport rep = ti.advance_to(steps * h);
    const dyn::TimeSeries& ts = ti.series();
    if (!rep.completed || ts.size() != std::size_t(steps + 1))
      throw std::runtime_error(s.label + ": run failed: " + rep.message);
    const double e0 = ts.kinetic_energy[0] + ts.strain_energy[0];
    double worst = 0.0;
    for (std::size_t n = 1; n < ts.size(); ++n)
      worst = std::max(worst, std::abs(ts.kinetic_energy[n] + ts.strain_energy[n] - e0) / e0);
    rows.push_back(
        compare_to_zero(in.label, s.label,
                        "dt/T = " + fmt("%g", h) + ", 1 DOF, " + std::to_string(steps) + " steps",
                        "max |E_n - E_0| / E_0", worst, 1.0, in.tolerances[i],
                        "exact: the trapezoidal rule conserves the energy of a linear system"));
  }
  return rows;
}

/// The pendulum on a stiff elastic rod of Bathe & Baig (2005, Computers & Structures 83,
/// 2513-2524) and Bathe (2007, Computers & Structures 85, 437-445): with a step far larger than
/// the rod's axial period, the trapezoidal rule's energy grows without bound while the Bathe
/// method's stays bounded (the published behaviour; the parameters are ours, not the papers'): a
/// unit mass on a rod of length 1 and axial stiffness k = 1e6 (axial period 6.3 ms), released
/// horizontally from rest under g = 9.81 (swing period 2.4 s), dt = mesh / 1000 s, to t_end
/// (default 20 s), fixed step. E = K + U - W_gravity, 0 in the continuum, in units of m g L.
/// Rows: the trapezoidal rule's max E exceeds `blow_up` (default 10) m g L; for the Bathe method
/// (and rho_inf-Bathe at rho_inf = 0) max(E, 0) vanishes to the mesh's tolerance (no energy
/// created) and the dissipated -min E stays below `dissipation` (default 0.2) m g L. meshes: dt in
/// ms.
std::vector<Row> stiff_pendulum(const CaseInput& in) {
  const double mgl = 9.81, k = in.number("rod_stiffness", 1e6), t_end = in.number("t_end", 20.0);
  const double blow_up = in.number("blow_up", 10.0), dissipation = in.number("dissipation", 0.2);
  std::vector<Row> rows;
  for (std::size_t i = 0; i < in.meshes.size(); ++i) {
    const double h = in.meshes[i] / 1000.0;
    dyn::DynamicOptions o = tight_options(h);
    o.newton.max_iterations = 50;
    o.newton.tolerance = 1e-10;
    o.stepping.max_cuts = 0;  // the published runs are at a fixed step
    struct Result {
      std::string label;
      dyn::DynamicReport report;
      double e_min = 0, e_max = 0;
    };
    const auto run = [&](const std::string& name, const dyn::SchemeParameters& p) {
      ref::PlanarSystem sys({1.0, 0.0}, {1.0}, {{-1, 0, k, 1.0, 0.0, 0.0}}, 9.81);
      dyn::TimeIntegrator ti(sys, dyn::make_scheme(name, p), o);
      Result r;
      r.label = ti.scheme().describe();
      ti.initialize(0.0);
      r.report = ti.advance_to(t_end);
      const dyn::TimeSeries& ts = ti.series();
      r.e_min = std::numeric_limits<double>::infinity();
      r.e_max = -r.e_min;
      for (std::size_t n = 0; n < ts.size(); ++n) {
        const double e = (ts.kinetic_energy[n] + ts.strain_energy[n] - ts.external_work[n]) / mgl;
        r.e_min = std::min(r.e_min, e);
        r.e_max = std::max(r.e_max, e);
      }
      return r;
    };
    const std::string mesh = "dt = " + fmt("%g", h) + " s (" + fmt("%.0f", h / 6.283e-3) +
                             " axial periods), 2 DOF, to " + fmt("%g", t_end) + " s";
    const char* src = "Bathe & Baig 2005, C&S 83; Bathe 2007, C&S 85 (behaviour)";
    // The trapezoidal rule: unstable. It may stop early (Newton fails once the energy explodes):
    // the energy reached by then is what is checked.
    const Result trap = run("trapezoidal", {});
    rows.push_back(at_least(in, trap.label, mesh,
                            "max E / mgL (unstable: >= " + fmt("%g", blow_up) + ")", trap.e_max,
                            blow_up, in.tolerances[i], std::string(src) + ": energy blows up"));
    const std::vector<std::pair<std::string, dyn::SchemeParameters>> stable = {
        {"bathe", {.gamma = 0.5}}, {"rho-bathe", {.gamma = 0.5, .rho_infinity = 0.0}}};
    for (const auto& [name, p] : stable) {
      const Result r = run(name, p);
      if (!r.report.completed) {
        rows.push_back(compare_to_zero(in.label, r.label, mesh, "run completed", 1.0, 1.0,
                                       in.tolerances[i], "failed: " + r.report.message));
        continue;
      }
      rows.push_back(compare_to_zero(in.label, r.label, mesh, "max(E, 0) / mgL (no energy created)",
                                     std::max(r.e_max, 0.0), 1.0, in.tolerances[i],
                                     std::string(src) + ": stable, rho < 1"));
      rows.push_back(compare_to_zero(
          in.label, r.label, mesh,
          "-min E / mgL (dissipated; bound " + fmt("%g", dissipation) + " mgL)",
          std::max(-r.e_min, 0.0), 1.0, dissipation, std::string(src) + ": bounded"));
    }
  }
  return rows;
}

namespace {

/// RK4 on (x, v)' = (v, M^-1 (r - f(x))) of ref::double_pendulum() from rest to t_end at step h.
void rk4_double_pendulum(double h, double t_end, std::vector<double>& x, std::vector<double>& v) {
  const auto sys = ref::double_pendulum();
  x = sys->u();
  v.assign(x.size(), 0.0);
  ref::rk4(*sys, h, t_end, x, v);
}

double max_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, std::abs(a[i] - b[i]));
  return d;
}

}  // namespace

/// Temporal order of the scene's scheme on ref::double_pendulum() (two unit masses on elastic
/// bars, k = 1000, rest length 1, the first hung from the origin, released horizontally at (1, 0),
/// (2, 0) under gravity: large rotations, the bars' geometric stiffness, an axial period of about
/// 0.14 s beside the swing): the error at t = 1 s,
/// max(max |x - x_ref| [m], 0.1 s * max |v - v_ref|), against RK4 at h = 1e-5 s (its error ~ (w
/// h)^4 ~ 1e-14, far below the schemes'), for dt = 1 s / mesh; a row per mesh (the error itself,
/// scale the bar length 1 m, the tolerance the measured error with a margin) and a row per
/// refinement (the observed order log(e_coarse / e_fine) / log(dt ratio) against the scheme's
/// order, 2, or 1 for backward Euler, to `order_tolerance`, relative). meshes: steps per second.
std::vector<Row> pendulum_temporal_order(const CaseInput& in) {
  const SchemeChoice s = scheme_of(in, "bathe");
  const double t_end = 1.0;
  const int order = dyn::make_scheme(s.name, s.p)->order();
  std::vector<double> xr, vr;
  rk4_double_pendulum(1e-5, t_end, xr, vr);
  std::vector<Row> rows;
  std::vector<double> errors;
  const auto mesh_of = [](int n) { return "dt = 1/" + std::to_string(n) + " s, 4 DOF"; };
  for (std::size_t i = 0; i < in.meshes.size(); ++i) {
    const double h = t_end / in.meshes[i];
    const auto sys = ref::double_pendulum();
    dyn::TimeIntegrator ti(*sys, dyn::make_scheme(s.name, s.p), tight_options(h));
    ti.initialize(0.0);
    const dyn::DynamicReport rep = ti.advance_to(t_end);
    if (!rep.completed) throw std::runtime_error(s.label + ": " + rep.message);
    std::vector<double> v(sys->dofs());
    for (std::size_t j = 0; j < v.size(); ++j) v[j] = ti.velocity()(j);
    const double err = std::max(max_diff(sys->u(), xr), 0.1 * max_diff(v, vr));
    errors.push_back(err);
    rows.push_back(compare_to_zero(in.label, s.label, mesh_of(in.meshes[i]),
                                   "error at t = 1 s vs RK4 [m] (scale 1 m)", err, 1.0,
                                   in.tolerances[i], "RK4 at dt = 1e-5 s (computed here)"));
  }
  for (std::size_t i = 1; i < errors.size(); ++i) {
    const double ratio = double(in.meshes[i]) / in.meshes[i - 1];
    rows.push_back(compare(
        in.label, s.label, mesh_of(in.meshes[i - 1]) + " -> 1/" + std::to_string(in.meshes[i]),
        "observed temporal order", std::log(errors[i - 1] / errors[i]) / std::log(ratio), order,
        in.number("order_tolerance", 0.1),
        order == 2 ? "second-order scheme (its paper)" : "backward Euler: first order"));
  }
  return rows;
}

}  // namespace ctrfe::verification
