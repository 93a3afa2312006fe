// SPDX-License-Identifier: MIT
// The contact kernels with their data in checked device memory (memory_space.hpp): the contact
// surfaces' update, the narrow phase over the broad phase's candidates, and the contact rows'
// force, stiffness (with the geometric term), dissipation force and tangent and their nodal
// blocks, plus the pair's residual. Device data is protected while no kernel runs, so a host
// access to it faults; the results must be bitwise those of the same calls with host memory (the
// same kernels in the same order on two threads). The meshes are built before the checked
// device is switched on (the mesh builders fill their Views on the host).
#include <gtest/gtest.h>

#include <cstddef>
#include <vector>

#include "apps/verification/tube_pair_setup.hpp"
#include "contact/contact_rows.hpp"
#include "contact/tube_pair_system.hpp"
#include "core/exec/execution_space.hpp"
#include "core/exec/view.hpp"
#include "tests/core/backend_fixture.hpp"
#include "tests/support/device_values.hpp"

namespace {

namespace exec = ctrfe::exec;
namespace contact = ctrfe::contact;
namespace verification = ctrfe::verification;
using Vector = contact::ContactRows::Vector;

using ctrfe::test::device_random;
using ctrfe::test::host_values;

/// Everything the contact kernels compute on a straight pair in contact, copied to the host.
std::vector<std::vector<double>> run_contact(const verification::StraightPairMeshes& m) {
  const ctrfe::kernels::mitc4::Material material{50000.0, 0.3};
  ctrfe::kernels::ShellSystem outer = verification::make_shell(m.outer, material);
  ctrfe::kernels::ShellSystem inner = verification::make_shell(m.inner, material);
  verification::clamp_base(outer, m.outer);
  verification::clamp_base(inner, m.inner);
  contact::TubePairOptions options;
  options.eps_N = 1e-6;
  options.symmetric = true;
  options.geometric_stiffness = true;
  contact::TubePairSystem pair(outer, m.outer, inner, m.inner, options);
  // The inner tube moved a little off the axis (gaps of both signs of change around it).
  inner.update(device_random(inner.dofs(), 3, 1e-3));
  std::vector<std::vector<double>> out;
  out.push_back({pair.evaluate(true)});
  std::vector<double> points;
  for (const contact::ContactPoint& p : pair.contacts())
    if (p.found) points.insert(points.end(), {double(p.face), p.gap, p.lambda, p.normal.x()});
  out.push_back(points);
  EXPECT_GT(pair.rows().rows(), 10u);  // a contact state worth comparing
  const std::size_t n = pair.dofs();
  Vector r("r", n), fc("fc", n), y("y", n), d("d", n), y2("y2", n);
  pair.residual(device_random(n, 5, 0.1), r);
  out.push_back(host_values(r));
  pair.contact_force(fc);
  out.push_back(host_values(fc));
  const contact::ContactRows& rows = pair.rows();
  const Vector x = device_random(n, 7, 1.0), v = device_random(n, 9, 2.0);
  rows.add_stiffness(x, y);
  out.push_back(host_values(y));
  const contact::DissipationLaw law{.damping_normal = 2.0,
                                    .damping_tangential = 0.5,
                                    .damping_distance = 0.01,
                                    .friction = 0.3,
                                    .friction_velocity = 1e-3};
  rows.add_dissipation_force(law, v, d);
  out.push_back(host_values(d));
  rows.add_dissipation_tangent(law, v, x, y2);
  out.push_back(host_values(y2));
  const exec::View<double***> ks("ks", n / 5, 5, 5), cs("cs", n / 5, 5, 5);
  rows.add_stiffness_blocks(ks);
  rows.add_dissipation_blocks(law, v, cs);
  out.push_back(host_values(ks));
  out.push_back(host_values(cs));
  return out;
}

class CheckedDeviceContact : public exec::test::ExecStateTest {};

TEST_F(CheckedDeviceContact, KernelsGiveTheHostMemoryResults) {
  exec::initialize(2);
  const auto host = run_contact(verification::straight_pair_meshes(0.005, 1.65, 8));
  const auto meshes = verification::straight_pair_meshes(0.005, 1.65, 8);
  exec::initialize({.threads = 2, .checked_device = true});
  const auto checked = run_contact(meshes);
  exec::initialize(2);
  ASSERT_EQ(host.size(), checked.size());
  for (std::size_t k = 0; k < host.size(); ++k) {
    ASSERT_EQ(host[k].size(), checked[k].size()) << "result " << k;
    for (std::size_t i = 0; i < host[k].size(); ++i)
      ASSERT_EQ(host[k][i], checked[k][i]) << "result " << k << ", value " << i;
  }
}

}  // namespace
