// SPDX-License-Identifier: MIT
// The shell kernels with their data in checked device memory (memory_space.hpp): the system's
// state, reference data, element forces and tangents, mask and the vectors it is applied to are
// protected while no kernel runs, so a host access to any of them would fault. Set-up, an update,
// evaluate with the tangent, the internal force and residual, both tangent applies, the nodal
// block diagonal, the lumped and consistent mass applies, and the rod two-level preconditioner
// (its coarse space P and A P, ring or nodal blocks, a shifted tangent, set-up, update and apply),
// nodes moved on the host (move_node) and the per-node getters
// must then give bitwise the results of
// the same calls with host memory (the same kernels in the same order on two threads). The mesh
// is built before the checked device is switched on (the mesh builder fills its Views on the host).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <Eigen/SparseCore>
#include <cstddef>
#include <vector>

#include "core/exec/execution_space.hpp"
#include "core/exec/view.hpp"
#include "core/mesh/tube_mesh.hpp"
#include "kernels/shell/rod_coarse_space.hpp"
#include "kernels/shell/shell_mass.hpp"
#include "kernels/shell/shell_system.hpp"
#include "tests/core/backend_fixture.hpp"
#include "tests/shell/shell_test_support.hpp"
#include "tests/support/device_values.hpp"

namespace {

namespace exec = ctrfe::exec;
namespace kernels = ctrfe::kernels;
namespace mesh = ctrfe::mesh;
using Vector = kernels::ShellSystem::Vector;

using ctrfe::test::device_random;
using ctrfe::test::host_values;

/// Everything the kernels compute on one deformed tube, copied to the host.
std::vector<std::vector<double>> run_kernels(const mesh::ShellMesh& m) {
  kernels::ShellSystem s(m.x, m.director, m.thickness, m.connectivity,
                         kernels::shell::Material{48870.0, 0.3});
  for (int n : m.node_sets.at("base"))
    for (std::size_t d = 0; d < 5; ++d) s.fix(5 * std::size_t(n) + d);
  s.update(device_random(s.dofs(), 7, 0.02));
  std::vector<std::vector<double>> out;
  const double energy = s.evaluate(true);
  out.push_back({energy});
  Vector f("f", s.dofs()), r("r", s.dofs()), y("y", s.dofs()), y2("y2", s.dofs());
  s.internal_force(f);
  out.push_back(host_values(f));
  s.residual(device_random(s.dofs(), 5, 1.0), r);
  out.push_back(host_values(r));
  const Vector x = device_random(s.dofs(), 3, 1.0);
  s.apply_tangent(x, y);
  out.push_back(host_values(y));
  s.apply_tangent_on_the_fly(x, y2);
  out.push_back(host_values(y2));
  out.push_back(host_values(s.block_diagonal()));
  for (const auto kind : {kernels::MassKind::lumped, kernels::MassKind::consistent}) {
    const kernels::ShellMass mass(m.x, m.director, m.thickness, m.connectivity, 6.45e-9, kind);
    mass.apply(s, x, y);
    out.push_back(host_values(y));
    out.push_back(host_values(mass.block_diagonal(s)));
    out.push_back({mass.kinetic_energy(s, x)});
  }
  out.push_back(host_values(s.element_tangents()));
  // The rod two-level preconditioner of a shifted tangent K + S (S a scaled consistent mass, as a
  // time step's effective tangent has), with either smoother, built, applied, updated, applied.
  const kernels::ShellMass consistent(m.x, m.director, m.thickness, m.connectivity, 6.45e-9,
                                      kernels::MassKind::consistent);
  Eigen::SparseMatrix<double> shift = consistent.assemble(s) * 1e7;
  shift.makeCompressed();
  for (const auto smoother :
       {kernels::RodSmoother::ring_blocks, kernels::RodSmoother::nodal_blocks}) {
    const kernels::RodCoarseOptions options{
        .layout = kernels::tube_rings(m), .station_stride = 2, .smoother = smoother};
    kernels::RodTwoLevelPreconditioner pre(s, options, {.stiffness = 1.0, .shift = &shift});
    pre.apply(x, y);
    out.push_back(host_values(y));
    pre.update({.stiffness = 0.5, .shift = &shift});
    pre.apply(x, y);
    out.push_back(host_values(y));
    const auto& p = pre.coarse_space().prolongation();
    out.emplace_back(p.valuePtr(), p.valuePtr() + p.nonZeros());
    const auto& kp = pre.coarse_space().tangent_times_prolongation();
    out.emplace_back(kp.valuePtr(), kp.valuePtr() + kp.nonZeros());
  }
  // Base nodes moved on the host (a prescribed base turn), then the kernels and the getters.
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (int n : m.node_sets.at("base"))
    s.move_node(std::size_t(n), turn, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.0, 0.0, 0.01));
  out.push_back({s.evaluate(false), s.position(0).x(), s.director(1).y(), s.frame_v1(2).z(),
                 s.frame_v2(3).x(), s.reference_position(4).y()});
  // The assembled tangent (through a mirror of the element matrices) and a save / restore round
  // trip through an update.
  const Eigen::SparseMatrix<double> k = s.assemble();
  out.emplace_back(k.valuePtr(), k.valuePtr() + k.nonZeros());
  const kernels::ShellSystem::State saved = s.save();
  s.update(device_random(s.dofs(), 11, 0.05));
  s.restore(saved);
  const kernels::ShellSystem::State again = s.save();
  EXPECT_EQ(again.x, saved.x);
  EXPECT_EQ(again.v1, saved.v1);
  out.push_back(saved.x);
  out.push_back(saved.v2);
  return out;
}

class CheckedDeviceShell : public exec::test::ExecStateTest {};

TEST_F(CheckedDeviceShell, KernelsGiveTheHostMemoryResults) {
  for (const auto type : {mesh::ElementType::quad4, mesh::ElementType::tri6}) {
    SCOPED_TRACE(type == mesh::ElementType::quad4 ? "MITC4" : "MITC6");
    // A mesh for each run: the system normalises the mesh's directors in place.
    const auto spec = ctrfe::test::test_tube(8, {3, 6}, type);
    exec::initialize(2);
    const mesh::ShellMesh m_host = mesh::build_tube_mesh(spec);
    const auto host = run_kernels(m_host);
    const mesh::ShellMesh m_checked = mesh::build_tube_mesh(spec);
    exec::initialize({.threads = 2, .checked_device = true});
    const auto checked = run_kernels(m_checked);
    exec::initialize(2);
    ASSERT_EQ(host.size(), checked.size());
    for (std::size_t k = 0; k < host.size(); ++k) {
      ASSERT_EQ(host[k].size(), checked[k].size()) << "result " << k;
      for (std::size_t i = 0; i < host[k].size(); ++i)
        ASSERT_EQ(host[k][i], checked[k][i]) << "result " << k << ", value " << i;
    }
    EXPECT_GT(host[0][0], 0.0);  // a strained state: the comparison is not of zeros
  }
}

}  // namespace
