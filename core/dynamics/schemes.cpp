// SPDX-License-Identifier: MIT
#include "core/dynamics/schemes.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <utility>

#include "core/exec/parallel.hpp"

namespace ctrfe::dynamics {

namespace {

/// out = sum_j w_j x_j over at most four terms, one dispatch.
void combine(const Vector& out, std::initializer_list<std::pair<double, Vector>> terms) {
  std::array<double, 4> w{};
  std::array<Vector, 4> x{};
  std::size_t m = 0;
  for (const auto& [wj, xj] : terms) {
    if (m == 4) throw std::logic_error("dynamics::combine: more than four terms");
    w[m] = wj;
    x[m] = xj;
    ++m;
  }
  exec::parallel_for(
      "dyn::combine", exec::RangePolicy<>(0, out.size()),
      CTRFE_LAMBDA(w, x, m, out)(std::size_t i) {
        double s = 0.0;
        for (std::size_t j = 0; j < m; ++j) s += w[j] * x[j](i);
        out(i) = s;
      });
}

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

/// The trapezoidal rule over the fraction [0, g] of the step, from stage 0 (paper eqs. 11a, b):
///   v = 2 / (g h) du - v_n,   a = 4 / (g h)^2 (du - g h v_n) - a_n.
void trapezoidal_from_start(double g, double h, const Stage& s0, SubStep& s) {
  const double gh = g * h;
  s.fraction = g;
  s.k_a = 4.0 / (gh * gh);
  s.k_v = 2.0 / gh;
  combine(s.a_known, {{-4.0 / gh, s0.v}, {-1.0, s0.a}});
  combine(s.v_known, {{-1.0, s0.v}});
}

void check_gamma(double gamma, const char* who) {
  if (!(gamma > 0.0 && gamma < 1.0))
    throw std::invalid_argument(std::string(who) + ": gamma = " + fmt(gamma) + " is not in (0, 1)");
}
void check_rho(double rho, const char* who) {
  if (!(rho >= 0.0 && rho <= 1.0))
    throw std::invalid_argument(std::string(who) + ": rho_infinity = " + fmt(rho) +
                                " is not in [0, 1]");
}

/// The standard Bathe method (Bathe & Baig 2005; Bathe 2007; the paper's eqs. 11-13): the
/// trapezoidal rule to t + gamma h, then the 3-point Euler backward formulas (eq. 12)
///   v_{n+1} = c1 u_n + c2 u_{n+gamma} + c3 u_{n+1},
///   a_{n+1} = c1 v_n + c2 v_{n+gamma} + c3 v_{n+1},
///   c1 = (1 - gamma) / (gamma h),  c2 = -1 / ((1 - gamma) gamma h),
///   c3 = (2 - gamma) / ((1 - gamma) h).
/// c1 + c2 + c3 = 0 (a constant is differentiated to zero), so with u measured from u_n:
///   v = c3 du + c2 du_1,   a = c3^2 du + c2 c3 du_1 + c1 v_n + c2 v_1.
/// gamma = 1/2: c = (1, -4, 3) / h, and K_eff = 16 / h^2 M + 4 / h C + K in the first sub-step,
/// 9 / h^2 M + 3 / h C + K in the second (Bathe 2007).
class Bathe final : public Scheme {
 public:
  explicit Bathe(double gamma) : gamma_(gamma) { check_gamma(gamma, "bathe"); }
  std::string name() const override { return "bathe"; }
  std::string describe() const override { return "bathe(gamma=" + fmt(gamma_) + ")"; }
  int substeps() const override { return 2; }
  int order() const override { return 2; }
  void substep(int k, double h, const std::vector<Stage>& st, SubStep& s) const override {
    s.alpha_m = s.alpha_f = 0.0;
    if (k == 0) {
      trapezoidal_from_start(gamma_, h, st[0], s);
      return;
    }
    const double g = gamma_;
    const double c1 = (1.0 - g) / (g * h), c2 = -1.0 / ((1.0 - g) * g * h),
                 c3 = (2.0 - g) / ((1.0 - g) * h);
    s.fraction = 1.0;
    s.k_a = c3 * c3;
    s.k_v = c3;
    combine(s.v_known, {{c2, st[1].du}});
    combine(s.a_known, {{c2 * c3, st[1].du}, {c1, st[0].v}, {c2, st[1].v}});
  }

 private:
  double gamma_;
};

/// The rho_inf-Bathe method (Noh & Bathe 2019, Computers & Structures 212, 299-310): the same
/// trapezoidal first sub-step, then
///   u_{n+1} = u_n + h (q0 v_n + q1 v_{n+gamma} + q2 v_{n+1}),
///   v_{n+1} = v_n + h (q0 a_n + q1 a_{n+gamma} + q2 a_{n+1}),
/// so  v = du / (q2 h) - (q0 v_n + q1 v_1) / q2,
///     a = (v - v_n) / (q2 h) - (q0 a_n + q1 a_1) / q2.
/// Weights in rho_bathe_weights. For a linear system this is a one-step method on (u, v) whose
/// amplification tends to (q1 - q0) / q2 = rho_inf as h / T -> infinity; at rho_inf = 0 the
/// weights are those of eq. 12 rewritten (q0 = q1 = 1 / (2 (2 - gamma)), q2 = (1 - gamma) / (2 -
/// gamma)), at rho_inf = 1 and gamma = 1/2 the two trapezoidal half steps. Tests check all three.
class RhoBathe final : public Scheme {
 public:
  RhoBathe(double rho, double gamma)
      : rho_(rho), gamma_(gamma), q_(rho_bathe_weights(rho, gamma)) {}
  std::string name() const override { return "rho-bathe"; }
  std::string describe() const override {
    return "rho-bathe(rho_inf=" + fmt(rho_) + ", gamma=" + fmt(gamma_) + ")";
  }
  int substeps() const override { return 2; }
  int order() const override { return 2; }
  void substep(int k, double h, const std::vector<Stage>& st, SubStep& s) const override {
    s.alpha_m = s.alpha_f = 0.0;
    if (k == 0) {
      trapezoidal_from_start(gamma_, h, st[0], s);
      return;
    }
    const double q2h = q_.q2 * h;
    s.fraction = 1.0;
    s.k_v = 1.0 / q2h;
    s.k_a = s.k_v / q2h;
    combine(s.v_known, {{-q_.q0 / q_.q2, st[0].v}, {-q_.q1 / q_.q2, st[1].v}});
    // a_known = (v_known - v_n) / (q2 h) - (q0 a_n + q1 a_1) / q2
    combine(s.a_known, {{1.0 / q2h, s.v_known},
                        {-1.0 / q2h, st[0].v},
                        {-q_.q0 / q_.q2, st[0].a},
                        {-q_.q1 / q_.q2, st[1].a}});
  }

 private:
  double rho_, gamma_;
  RhoBatheWeights q_;
};

/// The Newmark formulas (Newmark 1959)
///   u_{n+1} = u_n + h v_n + h^2 ((1/2 - beta) a_n + beta a_{n+1}),
///   v_{n+1} = v_n + h ((1 - gamma) a_n + gamma a_{n+1}),
/// solved for a and v in terms of du = u_{n+1} - u_n:
///   a = du / (beta h^2) - v_n / (beta h) - (1 / (2 beta) - 1) a_n,
///   v = gamma / (beta h) du + (1 - gamma / beta) v_n + h (1 - gamma / (2 beta)) a_n,
/// with the balance weighted by alpha_m, alpha_f (Chung & Hulbert 1993). The trapezoidal rule is
/// beta = 1/4, gamma = 1/2, alpha_m = alpha_f = 0; HHT has alpha_m = 0. The weighted internal
/// force is (1 - alpha_f) f(u_{n+1}) + alpha_f f(u_n), not f at the weighted configuration: the
/// two agree for a linear f, and the first needs no interpolation of rotations.
class AlphaFamily final : public Scheme {
 public:
  AlphaFamily(std::string name, std::string description, AlphaParameters p, int order)
      : name_(std::move(name)), describe_(std::move(description)), p_(p), order_(order) {}
  std::string name() const override { return name_; }
  std::string describe() const override { return describe_; }
  int substeps() const override { return 1; }
  int order() const override { return order_; }
  void substep(int /*k*/, double h, const std::vector<Stage>& st, SubStep& s) const override {
    const double b = p_.beta, g = p_.gamma;
    s.fraction = 1.0;
    s.alpha_m = p_.alpha_m;
    s.alpha_f = p_.alpha_f;
    s.k_a = 1.0 / (b * h * h);
    s.k_v = g / (b * h);
    combine(s.a_known, {{-1.0 / (b * h), st[0].v}, {-(1.0 / (2.0 * b) - 1.0), st[0].a}});
    combine(s.v_known, {{1.0 - g / b, st[0].v}, {h * (1.0 - g / (2.0 * b)), st[0].a}});
  }

 private:
  std::string name_, describe_;
  AlphaParameters p_;
  int order_;
};

/// Backward Euler on the first-order form: v_{n+1} = du / h, a_{n+1} = (v_{n+1} - v_n) / h.
/// First order, rho_inf = 0, strongly dissipative: the reference for "what order 1 looks like".
class BackwardEuler final : public Scheme {
 public:
  std::string name() const override { return "backward-euler"; }
  std::string describe() const override { return "backward-euler"; }
  int substeps() const override { return 1; }
  int order() const override { return 1; }
  void substep(int /*k*/, double h, const std::vector<Stage>& st, SubStep& s) const override {
    s.fraction = 1.0;
    s.alpha_m = s.alpha_f = 0.0;
    s.k_a = 1.0 / (h * h);
    s.k_v = 1.0 / h;
    combine(s.a_known, {{-1.0 / h, st[0].v}});
    combine(s.v_known, {});
  }
};

}  // namespace

RhoBatheWeights rho_bathe_weights(double rho, double gamma) {
  check_rho(rho, "rho-bathe");
  check_gamma(gamma, "rho-bathe");
  // Noh & Bathe 2019 (as transcribed in the suanPan manual's BatheTwoStep page, which cites
  // it): q1 = (rho + 1) / (2 gamma (rho - 1) + 4), q2 = 1/2 - gamma q1, and q0 = (gamma - 1) q1 +
  // 1/2 so that q0 + q1 + q2 = 1 (consistency: a constant velocity moves u by h v). The
  // denominator 2 gamma (rho - 1) + 4 >= 2 on the admissible ranges. The transcription is
  // checked by its two limits (tests): rho = 0 gives eq. 12, (q1 - q0) / q2 = rho.
  const double q1 = (rho + 1.0) / (2.0 * gamma * (rho - 1.0) + 4.0);
  return {(gamma - 1.0) * q1 + 0.5, q1, 0.5 - gamma * q1};
}

double equal_stiffness_gamma(double rho) {
  check_rho(rho, "equal_stiffness_gamma");
  // 4 / gamma^2 = 1 / q2^2 <=> q2 = gamma / 2 <=> (1 - rho) gamma^2 - 4 gamma + 2 = 0; the root in
  // (0, 1). At rho = 1 the equation is linear: gamma = 1/2.
  if (rho == 1.0) return 0.5;
  return (2.0 - std::sqrt(2.0 + 2.0 * rho)) / (1.0 - rho);
}

AlphaParameters generalized_alpha_parameters(double rho) {
  check_rho(rho, "generalized-alpha");
  // Chung & Hulbert 1993: the high-frequency limit a triple root at -rho, second order by
  // gamma = 1/2 - a_m + a_f, and beta from maximal high-frequency dissipation.
  // (Also the suanPan manual's GeneralizedAlpha page; tests check rho_inf and the order.)
  const double am = (2.0 * rho - 1.0) / (rho + 1.0), af = rho / (rho + 1.0);
  const double d = 1.0 - am + af;
  return {am, af, 0.25 * d * d, 0.5 - am + af};
}

AlphaParameters hht_parameters(double alpha) {
  if (!(alpha >= -1.0 / 3.0 && alpha <= 0.0))
    throw std::invalid_argument("hht: alpha = " + fmt(alpha) + " is not in [-1/3, 0]");
  return {0.0, -alpha, 0.25 * (1.0 - alpha) * (1.0 - alpha), 0.5 - alpha};
}

std::vector<std::string> scheme_names() {
  return {"bathe", "rho-bathe", "trapezoidal", "hht", "generalized-alpha", "backward-euler"};
}

std::unique_ptr<Scheme> make_scheme(std::string_view name, const SchemeParameters& p) {
  if (name == "bathe") return std::make_unique<Bathe>(p.gamma);
  if (name == "rho-bathe" || name == "rho-inf-bathe")
    return std::make_unique<RhoBathe>(p.rho_infinity < 0.0 ? 0.0 : p.rho_infinity, p.gamma);
  if (name == "trapezoidal" || name == "newmark")
    return std::make_unique<AlphaFamily>("trapezoidal", "trapezoidal",
                                         AlphaParameters{0.0, 0.0, 0.25, 0.5}, 2);
  if (name == "hht" || name == "hht-alpha")
    return std::make_unique<AlphaFamily>("hht", "hht(alpha=" + fmt(p.alpha) + ")",
                                         hht_parameters(p.alpha), 2);
  if (name == "generalized-alpha" || name == "genalpha") {
    const double rho = p.rho_infinity < 0.0 ? 0.5 : p.rho_infinity;
    return std::make_unique<AlphaFamily>("generalized-alpha",
                                         "generalized-alpha(rho_inf=" + fmt(rho) + ")",
                                         generalized_alpha_parameters(rho), 2);
  }
  if (name == "backward-euler") return std::make_unique<BackwardEuler>();
  std::string known;
  for (const auto& n : scheme_names()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown time-integration scheme '" + std::string(name) +
                              "' (known: " + known + ")");
}

}  // namespace ctrfe::dynamics
