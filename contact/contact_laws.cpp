// SPDX-License-Identifier: MIT
#include "contact/contact_laws.hpp"

#include <cmath>
#include <stdexcept>

namespace ctrfe::contact {

ConstraintFunction constraint_function(double g, double lambda, double eps_N) {
  if (!(eps_N > 0.0)) throw std::invalid_argument("constraint_function: eps_N must be > 0");
  // d = (g - lambda)/2, m = (g + lambda)/2, s = sqrt(d^2 + eps_N) > |d|.
  const double d = 0.5 * (g - lambda), m = 0.5 * (g + lambda);
  const double s = std::sqrt(d * d + eps_N);
  ConstraintFunction c;
  // w = m - s. Where m > 0, m and s nearly cancel when g lambda ~ eps_N; since m^2 - s^2 =
  // g lambda - eps_N, w = (g lambda - eps_N) / (m + s) there, without cancellation.
  c.w = m > 0.0 ? (g * lambda - eps_N) / (m + s) : m - s;
  // s - d and s + d: one of them cancels for |d| >> sqrt(eps_N); (s - d)(s + d) = eps_N fixes it.
  const double s_minus_d = d > 0.0 ? eps_N / (s + d) : s - d;
  const double s_plus_d = d < 0.0 ? eps_N / (s - d) : s + d;
  c.w_g = s_minus_d / (2.0 * s);      // = 1/2 - d / (2 s) = 1/2 - (g - lambda) / (4 s)
  c.w_lambda = s_plus_d / (2.0 * s);  // = 1/2 + (g - lambda) / (4 s)
  return c;
}

MultiplierSolve solve_multiplier(double g, double eps_N) {
  if (!(eps_N > 0.0)) throw std::invalid_argument("solve_multiplier: eps_N must be > 0");
  MultiplierSolve r;
  if (g > 0.0) {
    r.valid = true;
    r.lambda = eps_N / g;
  }
  return r;
}

PenaltyResult penalty(double g, double k_p) {
  if (!(k_p >= 0.0)) throw std::invalid_argument("penalty: k_p must be >= 0");
  PenaltyResult r;
  if (g < 0.0) {
    r.penetration = -g;
    r.lambda = k_p * r.penetration;
    r.stiffness = k_p;
  }
  return r;
}

DampingResult contact_damping(const Eigen::Vector3d& v_rel, const Eigen::Vector3d& n, double C_N,
                              double C_T) {
  if (!(C_N >= 0.0 && C_T >= 0.0))
    throw std::invalid_argument("contact_damping: C_N and C_T must be >= 0");
  return detail::damping_law(v_rel, n, C_N, C_T);
}

FrictionResult regularized_friction(const Eigen::Vector3d& v_T, double mu, double p, double eps_T) {
  if (!(mu >= 0.0 && p >= 0.0 && eps_T > 0.0))
    throw std::invalid_argument("regularized_friction: need mu >= 0, p >= 0, eps_T > 0");
  return detail::friction_law(v_T, mu, p, eps_T);
}

}  // namespace ctrfe::contact
