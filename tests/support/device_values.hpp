// SPDX-License-Identifier: MIT
#pragma once
/// @file device_values.hpp
/// The checked-device tests' two moves across the host/device line: a random DeviceSpace vector
/// filled through its mirror, and any View's values copied back to the host for comparison.

#include <cstddef>
#include <random>
#include <vector>

#include "core/exec/view.hpp"
#include "core/solvers/linear_operator.hpp"

namespace ctrfe::test {

/// n values uniform in [-scale, scale] (mt19937, seed), in a DeviceSpace vector.
inline solvers::Vector device_random(std::size_t n, unsigned seed, double scale) {
  solvers::Vector v("test::random", n);
  const auto h = exec::create_mirror_view(v);
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-scale, scale);
  for (std::size_t i = 0; i < n; ++i) h(i) = u(gen);
  exec::deep_copy(v, h);
  return v;
}

/// A View's values, in storage order, on the host.
template <class V>
std::vector<double> host_values(const V& v) {
  const auto h = exec::create_mirror_view(v);
  exec::deep_copy(h, v);
  return std::vector<double>(h.data(), h.data() + h.size());
}

}  // namespace ctrfe::test
