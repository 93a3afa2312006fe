// SPDX-License-Identifier: MIT
#pragma once
/// Conversions between the solvers' (device) Views and Eigen vectors, and reproducible random
/// vectors, shared by the solver tests.

#include <Eigen/Dense>
#include <random>

#include "core/solvers/linear_operator.hpp"

namespace ctrfe::test {

// Both go through a mirror, so they serve with the checked device on as well.
inline solvers::Vector to_view(const Eigen::VectorXd& v) {
  solvers::Vector out("test::v", static_cast<std::size_t>(v.size()));
  exec::copy_from_host(out, v.data(), static_cast<std::size_t>(v.size()));
  return out;
}

inline Eigen::VectorXd to_eigen(const solvers::Vector& v) {
  const auto host = exec::create_mirror_view(v);
  exec::deep_copy(host, v);
  return Eigen::Map<const Eigen::VectorXd>(host.data(), static_cast<Eigen::Index>(host.size()));
}

/// Uniform in [-1, 1], reproducible from the seed.
inline Eigen::VectorXd random_vector(std::size_t n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::VectorXd v(static_cast<Eigen::Index>(n));
  for (auto& x : v) x = u(rng);
  return v;
}

}  // namespace ctrfe::test
