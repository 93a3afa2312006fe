// SPDX-License-Identifier: MIT
// The shell system's operators against each other on a deformed, partly clamped tube: the stored
// element tangents applied matrix-free, the on-the-fly variant, the assembled sparse matrix, and
// its nodal block diagonal; and the batched evaluation on both backends.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/mesh/tube_mesh.hpp"
#include "kernels/shell/shell_system.hpp"
#include "tests/shell/shell_test_support.hpp"

namespace ctrfe::kernels {
namespace {

test::TubeSystem deformed_tube() {
  return test::deformed_tube(test::test_tube(8, {3, 5}, mesh::ElementType::quad4));
}

TEST(ShellSystem, ApplyVariantsAgreeWithTheAssembledMatrix) {
  test::TubeSystem f = deformed_tube();
  ShellSystem& s = *f.system;
  s.evaluate(true);
  test::expect_apply_variants_agree(s);
}

TEST(ShellSystem, BackendsAgree) {
  // The batched evaluation and the coloured scatter on Serial and on OpenMP with 2 threads: the
  // energy is a reduction (reordered sum), the residual is scattered colour by colour (same
  // order per DOF): equal to round-off.
  test::TubeSystem f = deformed_tube();
  test::expect_backends_agree(*f.system);
}

// set_reference: a shell whose natural shape is made its current (deformed) shape carries no
// strain, so its energy and internal force vanish to round-off (the force against the deformed
// state's own, the energy against it squared: 1e-9 and 1e-15, far above double rounding of the
// positions, far below any real strain); and the directors given are normalised, so a reference
// with the directors scaled by 2 is the same reference.
TEST(ShellSystem, AReferenceSetToTheCurrentShapeLeavesNoStrain) {
  for (const mesh::ElementType type : {mesh::ElementType::quad4, mesh::ElementType::tri6}) {
    test::TubeSystem f = test::deformed_tube(test::test_tube(8, {3, 5}, type));
    ShellSystem& s = *f.system;
    const double deformed = s.evaluate(false);
    ASSERT_GT(deformed, 0.0);
    const std::size_t n = s.nodes();
    ShellSystem::Vector f0("f0", s.dofs()), f1("f1", s.dofs());
    s.internal_force(f0);
    exec::View<double**> x("x", n, 3), d("d", n, 3), d2("d2", n, 3);
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t c = 0; c < 3; ++c) {
        x(i, c) = s.position(i)(long(c));
        d(i, c) = s.director(i)(long(c));
        d2(i, c) = 2.0 * d(i, c);
      }
    s.set_reference(x, d);
    const double relaxed = s.evaluate(false);
    s.internal_force(f1);
    double f_max = 0.0, f0_max = 0.0;
    for (std::size_t k = 0; k < s.dofs(); ++k) {
      f_max = std::max(f_max, std::abs(f1(k)));
      f0_max = std::max(f0_max, std::abs(f0(k)));
    }
    EXPECT_LE(std::abs(relaxed), 1e-15 * deformed) << int(type);
    EXPECT_LE(f_max, 1e-9 * f0_max) << int(type);
    s.set_reference(x, d2);
    EXPECT_DOUBLE_EQ(s.evaluate(false), relaxed) << int(type);
    EXPECT_THROW(s.set_reference(exec::View<double**>("short", n - 1, 3), d),
                 std::invalid_argument);
  }
}

}  // namespace
}  // namespace ctrfe::kernels
