// SPDX-License-Identifier: MIT
/// @file backend_fingerprint.cpp
/// Runs the device target's kernels, operators and solvers on fixed problems and prints what they
/// computed, one "name value" line each (values with 17 significant digits, iteration counts as
/// integers). The same program built on the native backend and on Kokkos must print the same
/// numbers to round-off: compare_fingerprints.py runs both and compares line by line (the
/// BackendAgreement test of a Kokkos build). One thread: Kokkos' Serial and the native Serial
/// then sum in the same (index) order, so any difference is the backend's, not the reduction
/// order's.
///
/// The problems: BLAS-1 on a deterministic vector; a curved tube (robot C's outer section, MITC4
/// and MITC6) clamped at its base, moved off its reference state, with its energy, residual,
/// stored and on-the-fly tangent applies, nodal blocks and mass; CG with block Jacobi, CG and
/// pipelined CG with the rod two-level preconditioner on its tangent, MINRES with Jacobi; the
/// narrow phase between two tube surfaces.

#include <cmath>
#include <cstddef>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "contact/contact_surface.hpp"
#include "contact/narrow_phase.hpp"
#include "core/exec/execution_space.hpp"
#include "core/exec/view.hpp"
#include "core/mesh/tube_mesh.hpp"
#include "core/solvers/krylov.hpp"
#include "core/solvers/linear_operator.hpp"
#include "core/solvers/preconditioners.hpp"
#include "kernels/shell/rod_coarse_space.hpp"
#include "kernels/shell/shell_mass.hpp"
#include "kernels/shell/shell_system.hpp"

namespace {

using namespace ctrfe;
using Vector = solvers::Vector;

void print(const std::string& name, double value) {
  std::printf("%s %.17g\n", name.c_str(), value);
}
void print_count(const std::string& name, std::size_t value) {
  std::printf("%s %zu\n", name.c_str(), value);
}

/// A deterministic, non-trivial vector: v_i = sin(0.37 i + phase) (on the host, then copied).
Vector wave(std::size_t n, double phase, double scale = 1.0) {
  Vector v("fingerprint::wave", n);
  auto h = exec::create_mirror_view(v);
  for (std::size_t i = 0; i < n; ++i) h(i) = scale * std::sin(0.37 * double(i) + phase);
  exec::deep_copy(v, h);
  return v;
}

double sum_of(const Vector& v) {
  auto h = exec::create_mirror_view(v);
  exec::deep_copy(h, v);
  double s = 0.0;
  for (std::size_t i = 0; i < h.size(); ++i) s += h(i);
  return s;
}

void report_solve(const std::string& name, const solvers::SolveResult& r, const Vector& x) {
  print_count(name + ".converged", r.converged ? 1 : 0);
  print_count(name + ".iterations", r.iterations);
  print(name + ".residual", r.residual_norm);
  print(name + ".norm_x", solvers::blas::norm2(x));
}

void tube_fingerprint(const char* tag, mesh::ElementType type) {
  mesh::TubeMeshSpec spec;
  spec.mid_radius = 1.22;
  spec.thickness = 0.22;
  spec.segments = {Segment{SegmentKind::curved, 20.0, 60.0}};
  spec.n_circ = 8;
  spec.n_axial = {10};
  spec.type = type;
  const mesh::ShellMesh m = mesh::build_tube_mesh(spec);
  kernels::ShellSystem s(m.x, m.director, m.thickness, m.connectivity, {48870.0, 0.3});
  for (int n : m.node_sets.at("base"))
    for (std::size_t d = 0; d < 5; ++d) s.fix(5 * std::size_t(n) + d);
  const std::size_t n = s.dofs();
  const std::string t = tag;

  // Off the reference state by a small increment (the tangent stays positive definite).
  const Vector du = wave(n, 0.3, 1e-4);
  s.update(du);
  print(t + ".energy", s.evaluate(true));
  Vector f("fingerprint::f", n), r("fingerprint::r", n), y("fingerprint::y", n);
  s.internal_force(f);
  print(t + ".internal_force", solvers::blas::norm2(f));
  const Vector f_ext = wave(n, 1.1, 5.0);
  s.residual(f_ext, r);
  print(t + ".residual", solvers::blas::norm2(r));
  const Vector x = wave(n, 2.0);
  s.apply_tangent(x, y);
  print(t + ".apply_tangent", solvers::blas::norm2(y));
  s.apply_tangent_on_the_fly(x, y);
  print(t + ".apply_on_the_fly", solvers::blas::norm2(y));
  const exec::View<double***> blocks = s.block_diagonal();
  {
    auto h = exec::create_mirror_view(blocks);
    exec::deep_copy(h, blocks);
    double sum = 0.0;
    for (std::size_t i = 0; i < h.size(); ++i) sum += h.data()[i];
    print(t + ".block_diagonal_sum", sum);
  }
  const kernels::ShellMass mass(m.x, m.director, m.thickness, m.connectivity, 6.45e-9,
                                kernels::MassKind::consistent);
  mass.apply(s, x, y);
  print(t + ".mass_apply", solvers::blas::norm2(y));
  print(t + ".kinetic_energy", mass.kinetic_energy(s, x));

  // Solves on the tangent.
  const kernels::ShellTangentOperator k(s);
  const solvers::KrylovParameters tight{.relative_tolerance = 1e-9, .max_iterations = 5000};
  {
    const solvers::BlockJacobi<> bj(blocks);
    Vector sol("fingerprint::x", n);
    solvers::Cg<> cg(tight);
    report_solve(t + ".cg_block_jacobi", cg.solve(k, bj, f_ext, sol), sol);
  }
  const kernels::RodTwoLevelPreconditioner two_level(s, {.layout = kernels::tube_rings(m)});
  {
    Vector sol("fingerprint::x", n);
    solvers::Cg<> cg(tight);
    report_solve(t + ".cg_two_level", cg.solve(k, two_level, f_ext, sol), sol);
  }
  {
    Vector sol("fingerprint::x", n);
    solvers::PipelinedCg<> cg({.relative_tolerance = 1e-7, .max_iterations = 5000});
    report_solve(t + ".pipelined_cg_two_level", cg.solve(k, two_level, f_ext, sol), sol);
  }
  {
    Vector sol("fingerprint::x", n);
    solvers::SingleReductionCg<> cg(tight);
    report_solve(t + ".single_reduction_cg_two_level", cg.solve(k, two_level, f_ext, sol), sol);
  }
  {
    const solvers::Jacobi<> jacobi(solvers::diagonal_of_blocks(blocks));
    Vector sol("fingerprint::x", n);
    solvers::Minres<> minres({.relative_tolerance = 1e-6, .max_iterations = 20000});
    report_solve(t + ".minres_jacobi", minres.solve(k, jacobi, f_ext, sol), sol);
  }
}

/// The narrow phase between an inner tube's outside and an outer tube's bore (straight, nearly
/// coaxial: the inner tube off the axis by most of the clearance), over every face within 1 mm of
/// a node.
void narrow_phase_fingerprint() {
  auto tube = [](double mid_radius, double wall, double length, int n_circ, int n_axial) {
    mesh::TubeMeshSpec spec;
    spec.mid_radius = mid_radius;
    spec.thickness = wall;
    spec.segments = {Segment{SegmentKind::straight, length, 0.0}};
    spec.n_circ = n_circ;
    spec.n_axial = {n_axial};
    return mesh::build_tube_mesh(spec);
  };
  const mesh::ShellMesh outer = tube(1.22, 0.22, 12.0, 16, 12);
  mesh::ShellMesh inner = tube(0.98, 0.2, 10.0, 12, 9);
  for (std::size_t n = 0; n < inner.nodes(); ++n) {
    inner.x(n, 0) += 0.01;  // off the axis: gaps from ~0 to ~0.03 mm around
    inner.x(n, 2) += 1.0;
  }
  const contact::ContactSurface bore(outer, contact::SurfaceSide::inner);
  const contact::ContactSurface outside(inner, contact::SurfaceSide::outer);
  std::vector<contact::CandidatePair> pairs;
  for (std::size_t n = 0; n < outside.nodes(); ++n)
    for (std::size_t f = 0; f < bore.faces(); ++f)
      if ((outside.point(n) - bore.point(std::size_t(bore.face_node(f, 0)))).norm() < 1.0)
        pairs.push_back({int(n), int(f)});
  const std::vector<contact::NodeContact> nc = contact::closest_faces(outside, bore, pairs);
  std::size_t found = 0, candidates = 0;
  double gaps = 0.0, normals = 0.0, xi = 0.0;
  for (const contact::NodeContact& c : nc) {
    candidates += std::size_t(c.candidates);
    if (!c.found()) continue;
    ++found;
    gaps += c.projection.gap;
    normals += c.projection.normal.x();
    xi += c.projection.xi(0) + c.projection.xi(1);
  }
  print_count("narrow_phase.candidates", candidates);
  print_count("narrow_phase.found", found);
  print("narrow_phase.gap_sum", gaps);
  print("narrow_phase.normal_x_sum", normals);
  print("narrow_phase.xi_sum", xi);
}

void blas_fingerprint() {
  const std::size_t n = 100'003;
  const Vector x = wave(n, 0.1), y = wave(n, 0.7, 2.0);
  print("blas.dot", solvers::blas::dot(x, y));
  print("blas.norm2", solvers::blas::norm2(x));
  Vector z("fingerprint::z", n);
  solvers::blas::copy(y, z);
  solvers::blas::axpy(-0.25, x, z);
  print("blas.axpy_sum", sum_of(z));
}

}  // namespace

int main() {
  exec::initialize(1);
  std::printf("backend %s\n", exec::backend_name().c_str());
  blas_fingerprint();
  tube_fingerprint("mitc4", mesh::ElementType::quad4);
  tube_fingerprint("mitc6", mesh::ElementType::tri6);
  narrow_phase_fingerprint();
  return 0;
}
