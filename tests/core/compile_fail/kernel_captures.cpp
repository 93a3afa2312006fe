// SPDX-License-Identifier: MIT
// Kernels that must not compile (tests/CMakeLists.txt builds one target per CASE and expects
// the build to fail with the message named there). Each is a pattern a device build would reject
// or that would reach host data from a kernel.
#include <Eigen/Dense>
#include <cstddef>
#include <vector>

#include "core/exec/parallel.hpp"
#include "core/exec/view.hpp"

namespace exec = ctrfe::exec;

struct Holder {
  std::vector<double> values;
  exec::View<double*> out{"out", 4};
  void apply() const {
#if CASE == 6
    // A member reached through `this`: not in the list, so not captured.
    exec::parallel_for(
        "member", 4, CTRFE_LAMBDA(out)(std::size_t i) { out(i) = values[i]; });
#endif
  }
};

int main() {
  exec::View<double*> y("y", 4);
  [[maybe_unused]] std::vector<double> host(4, 1.0);
  [[maybe_unused]] Eigen::VectorXd dynamic = Eigen::VectorXd::Ones(4);
  [[maybe_unused]] double* raw = host.data();
  [[maybe_unused]] exec::View<double*, exec::LayoutRight, exec::HostSpace> host_view("h", 4);
#if CASE == 1  // ShellMass::apply's old pattern: a kernel reading std::vectors
  exec::parallel_for(
      "vector", 4, CTRFE_LAMBDA(host, y)(std::size_t i) { y(i) = host[i]; });
#elif CASE == 2  // two_level::restrict's old pattern: a kernel writing an Eigen vector
  exec::parallel_for(
      "eigen", 4, CTRFE_LAMBDA(dynamic, y)(std::size_t i) { dynamic(i) = y(i); });
#elif CASE == 3  // a raw pointer to host memory
  exec::parallel_for(
      "pointer", 4, CTRFE_LAMBDA(raw, y)(std::size_t i) { y(i) = raw[i]; });
#elif CASE == 4  // a HostSpace View
  exec::parallel_for(
      "host_view", 4, CTRFE_LAMBDA(host_view, y)(std::size_t i) { y(i) = host_view(i); });
#elif CASE == 5  // a plain lambda capturing by reference
  exec::parallel_for("by_reference", 4, [&](std::size_t i) { y(i) = host[i]; });
#elif CASE == 6
  Holder{}.apply();
#elif CASE == 7  // a variable the list does not name
  double a = 2.0;  // not const: a constant would need no capture
  exec::parallel_for(
      "unnamed", 4, CTRFE_LAMBDA(y)(std::size_t i) { y(i) = a * double(i); });
#endif
  return 0;
}
