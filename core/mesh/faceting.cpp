// SPDX-License-Identifier: MIT
#include "core/mesh/faceting.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace ctrfe::mesh {

FacetingDeviation faceting_deviation(ElementType type, int n_circ, double rho) {
  if (n_circ < 3 || !(rho > 0.0))
    throw std::invalid_argument("faceting_deviation: n_circ >= 3 and rho > 0 needed");
  const double half = std::numbers::pi / n_circ;  // half a cell's angle
  FacetingDeviation d;
  if (type == ElementType::quad4) {
    d.inward = rho * (1.0 - std::cos(half));
    return d;
  }
  // Nodes at angles 0, half, 2 half on the circle; Lagrange quadratics at t = 0, 1/2, 1.
  const double x[3] = {rho, rho * std::cos(half), rho * std::cos(2 * half)};
  const double y[3] = {0.0, rho * std::sin(half), rho * std::sin(2 * half)};
  constexpr int kSamples = 4096;
  for (int k = 0; k <= kSamples; ++k) {
    const double t = double(k) / kSamples;
    const double n[3] = {2 * (t - 0.5) * (t - 1), -4 * t * (t - 1), 2 * t * (t - 0.5)};
    const double r = std::hypot(n[0] * x[0] + n[1] * x[1] + n[2] * x[2],
                                n[0] * y[0] + n[1] * y[1] + n[2] * y[2]);
    d.inward = std::max(d.inward, rho - r);
    d.outward = std::max(d.outward, r - rho);
  }
  return d;
}

}  // namespace ctrfe::mesh
