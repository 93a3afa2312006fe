// SPDX-License-Identifier: MIT
// The rod coarse space of a tube and CG with the rod two-level preconditioner: one station spans
// the six rigid motions (K P = 0 on a free, stress-free tube, straight or curved, quad4 or tri6);
// with many stations a rigid motion of the whole tube is still in the span; a rotation column
// turns the directors as ShellSystem::update does; K P, P's fixed rows and the ring blocks match
// the assembled tangent; and on a curved tube CG + two-level reaches the direct solver's Newton
// solution with a fraction of block-Jacobi's CG iterations.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>

#include "core/exec/execution_space.hpp"
#include "core/mesh/tube_mesh.hpp"
#include "core/solvers/krylov.hpp"
#include "core/solvers/preconditioners.hpp"
#include "kernels/shell/rod_coarse_space.hpp"
#include "kernels/shell/shell_mass.hpp"
#include "kernels/shell/static_solver.hpp"

namespace ctrfe::kernels {
namespace {

using Vector = ShellSystem::Vector;
using Index = Eigen::Index;

// Robot C's outer tube section and material.
constexpr double kR = 1.22, kT = 0.22, kE = 48870.0, kNu = 0.3;

struct Tube {
  mesh::ShellMesh mesh;
  std::unique_ptr<ShellSystem> system;
};

Tube tube(double length, double radius_of_curvature, int n_circ, int n_axial, bool clamped,
          mesh::ElementType type = mesh::ElementType::quad4) {
  mesh::TubeMeshSpec spec;
  spec.mid_radius = kR;
  spec.thickness = kT;
  spec.segments = {radius_of_curvature > 0.0
                       ? Segment{SegmentKind::curved, length, radius_of_curvature}
                       : Segment{SegmentKind::straight, length, 0.0}};
  spec.n_circ = n_circ;
  spec.n_axial = {n_axial};
  spec.type = type;
  Tube t;
  t.mesh = mesh::build_tube_mesh(spec);
  t.system = std::make_unique<ShellSystem>(t.mesh.x, t.mesh.director, t.mesh.thickness,
                                           t.mesh.connectivity, mitc4::Material{kE, kNu});
  if (clamped)
    for (int n : t.mesh.node_sets.at("base"))
      for (std::size_t d = 0; d < 5; ++d) t.system->fix(5 * std::size_t(n) + d);
  return t;
}

double max_abs(const Eigen::MatrixXd& m) { return m.size() ? m.cwiseAbs().maxCoeff() : 0.0; }

double max_abs_tangent(const ShellSystem& s) {
  const auto& ke = s.element_tangents();
  double m = 0.0;
  for (std::size_t i = 0; i < ke.size(); ++i) m = std::max(m, std::abs(ke.data()[i]));
  return m;
}

TEST(RodCoarseSpace, OneStationSpansTheRigidMotionsOfAFreeTube) {
  struct Case {
    const char* name;
    double radius;
    mesh::ElementType type;
  };
  for (const Case& c : {Case{"straight quad4", 0.0, mesh::ElementType::quad4},
                        Case{"curved quad4", 40.0, mesh::ElementType::quad4},
                        Case{"curved tri6", 40.0, mesh::ElementType::tri6}}) {
    Tube t = tube(12.0, c.radius, 12, 8, false, c.type);
    ShellSystem& s = *t.system;
    s.evaluate(true);
    const RodCoarseSpace coarse(s, {.layout = tube_rings(t.mesh), .station_stride = 0});
    ASSERT_EQ(coarse.coarse_size(), 6u) << c.name;
    // Stress-free reference state: rigid motions have zero energy to round-off, K P = 0 relative
    // to the sizes of K and P (entries of K P are sums of ~40 products of both).
    const Eigen::MatrixXd kp(coarse.tangent_times_prolongation());
    const Eigen::MatrixXd p(coarse.prolongation());
    const double scale = max_abs_tangent(s) * max_abs(p);
    EXPECT_LE(max_abs(kp), 1e-12 * scale) << c.name;
    // The same from the assembled K: the element-wise product is not hiding a non-zero.
    const Eigen::MatrixXd kp_assembled = Eigen::MatrixXd(s.assemble()) * p;
    EXPECT_LE(max_abs(kp_assembled), 1e-12 * scale) << c.name;
    // ... while P has full rank (6 independent modes).
    EXPECT_EQ(Eigen::FullPivLU<Eigen::MatrixXd>(p).rank(), 6) << c.name;
  }
}

TEST(RodCoarseSpace, RigidMotionOfTheWholeTubeIsInTheSpanOfManyStations) {
  Tube t = tube(30.0, 40.0, 12, 24, false);
  ShellSystem& s = *t.system;
  s.evaluate(true);
  const TubeRings rings = tube_rings(t.mesh);
  const RodCoarseSpace coarse(s, {.layout = rings, .station_stride = 5});
  const auto& stations = coarse.stations();
  ASSERT_EQ(stations.size(), 6u);  // rings 0, 5, .., 20 and the last, 24
  ASSERT_EQ(coarse.coarse_size(), 36u);
  // u = theta x x + t about the origin: at station i the rotation theta and the translation
  // t + theta x c_i (station modes turn about the station's centre c_i).
  const Eigen::Vector3d theta(0.3, -0.2, 0.5), shift(1.0, 2.0, -0.5);
  Eigen::VectorXd coef = Eigen::VectorXd::Zero(36);
  for (std::size_t i = 0; i < stations.size(); ++i) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (std::size_t j = 0; j < rings.nodes_per_ring; ++j)
      c += s.position(stations[i] * rings.nodes_per_ring + j);
    c /= double(rings.nodes_per_ring);
    coef.segment<3>(Index(6 * i)) = shift + theta.cross(c);
    coef.segment<3>(Index(6 * i + 3)) = theta;
  }
  const Eigen::VectorXd field = coarse.prolongation() * coef;
  for (std::size_t n = 0; n < s.nodes(); ++n) {
    const Eigen::Vector3d x = s.position(n);
    const Eigen::Vector3d u = theta.cross(x) + shift;
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(field(Index(5 * n) + d), u(d), 1e-12 * 30.0) << n;
    EXPECT_NEAR(field(Index(5 * n + 3)), theta.dot(s.frame_v1(n)), 1e-14) << n;
    EXPECT_NEAR(field(Index(5 * n + 4)), theta.dot(s.frame_v2(n)), 1e-14) << n;
  }
  const Eigen::VectorXd energy_force = coarse.tangent_times_prolongation() * coef;
  EXPECT_LE(energy_force.cwiseAbs().maxCoeff(), 1e-11 * max_abs_tangent(s) * 30.0);
  // Each station's own modes bend the tube between stations: not zero-energy.
  const Eigen::MatrixXd kp(coarse.tangent_times_prolongation());
  EXPECT_GT(max_abs(kp), 1e-6 * max_abs_tangent(s));
}

TEST(RodCoarseSpace, RotationColumnsTurnTheDirectorsAsTheShellUpdateDoes) {
  // alpha = theta . V1, beta = theta . V2 must turn the director by theta x V under
  // ShellSystem::update (a sign slip there would give the rotation modes shear energy).
  Tube t = tube(10.0, 40.0, 8, 4, false);
  ShellSystem& s = *t.system;
  const RodCoarseSpace coarse(s, {.layout = tube_rings(t.mesh), .station_stride = 0});
  const double eps = 1e-6;
  for (int a = 0; a < 3; ++a) {
    Tube fresh = tube(10.0, 40.0, 8, 4, false);
    Vector du("du", s.dofs());
    for (std::size_t g = 0; g < s.dofs(); ++g)
      du(g) = eps * coarse.prolongation().coeff(Index(g), Index(3 + a));
    fresh.system->update(du);
    const Eigen::Vector3d theta = eps * Eigen::Vector3d::Unit(a);
    for (std::size_t n = 0; n < s.nodes(); ++n) {
      const Eigen::Vector3d v0 = s.director(n);
      const Eigen::Vector3d expected = Eigen::AngleAxisd(eps, theta / eps) * v0;
      // Agreement to O(eps^2): the director's drilling-free finite rotation vs exp(theta x).
      EXPECT_LE((fresh.system->director(n) - expected).norm(), 10.0 * eps * eps) << a << " " << n;
    }
  }
}

TEST(RodCoarseSpace, ElementwiseProductsMatchTheAssembledTangent) {
  // A clamped curved tube away from its reference state (a stressed, deformed tangent).
  Tube t = tube(20.0, 30.0, 10, 16, true);
  ShellSystem& s = *t.system;
  Vector du("du", s.dofs());
  for (std::size_t g = 0; g < s.dofs(); ++g)
    du(g) = 1e-3 * std::sin(0.37 * double(g)) * (g % 5 < 3 ? 1.0 : 0.2);
  s.update(du);
  s.evaluate(true);
  const Eigen::MatrixXd K(s.assemble());
  for (std::size_t stride : {1u, 3u}) {
    const RodCoarseSpace coarse(s, {.layout = tube_rings(t.mesh), .station_stride = stride});
    const std::size_t stations = coarse.stations().size();
    // With stride 1 the base station is the clamped ring: its six columns have no free entry.
    EXPECT_EQ(coarse.coarse_size(), 6 * (stride == 1 ? stations - 1 : stations)) << stride;
    const Eigen::MatrixXd p(coarse.prolongation());
    for (std::size_t g = 0; g < s.dofs(); ++g)
      if (s.is_fixed(g)) {
        EXPECT_EQ(p.row(Index(g)).cwiseAbs().sum(), 0.0) << g;
      }
    const Eigen::MatrixXd kp(coarse.tangent_times_prolongation());
    const Eigen::MatrixXd expected = K * p;
    EXPECT_LE(max_abs(kp - expected), 1e-12 * max_abs(expected)) << stride;
  }
  // Ring blocks (one and two rings) are the masked K's diagonal blocks.
  for (std::size_t per_block : {1u, 2u}) {
    const RodCoarseSpace coarse(
        s, {.layout = tube_rings(t.mesh), .station_stride = 4, .rings_per_block = per_block});
    const auto& offsets = coarse.ring_block_offsets();
    ASSERT_EQ(offsets.back(), s.dofs());
    exec::View<double*> values("values", solvers::packed_block_size(offsets));
    coarse.ring_blocks(values);
    std::size_t at = 0;
    for (std::size_t b = 0; b + 1 < offsets.size(); ++b) {
      const auto m = Index(offsets[b + 1] - offsets[b]);
      EXPECT_EQ(m, Index(std::min(per_block * 50, s.dofs() - offsets[b])));  // 10 nodes a ring
      const Eigen::Map<const Eigen::MatrixXd> block(values.data() + at, m, m);
      const Eigen::MatrixXd expected = K.block(Index(offsets[b]), Index(offsets[b]), m, m);
      EXPECT_LE(max_abs(block - expected), 1e-14 * max_abs(expected)) << b;
      at += std::size_t(m * m);
    }
  }
}

/// Robot C's outer tube (150 mm on a 93 mm radius arc, base clamped) on a coarser mesh than the
/// peer benchmark's (12 x 60), under its transverse (out-of-plane) tip force of 2.9 N, which
/// turns the tip by about 30 deg.
struct Cantilever {
  Tube t = tube(150.0, 93.0, 12, 60, true);
  std::function<void(double, const Vector&)> load() {
    const auto& distal = t.mesh.node_sets.at("distal");
    return [&distal](double lambda, const Vector& f) {
      for (std::size_t i = 0; i < f.size(); ++i) f(i) = 0.0;
      for (int n : distal) f(5 * std::size_t(n) + 1) = lambda * 2.9 / double(distal.size());
    };
  }
};

TEST(RodTwoLevel, CgReachesTheDirectNewtonSolutionOnACurvedTube) {
  Cantilever direct_case, cg_case;
  StaticOptions opt;
  opt.load_steps = 2;
  // The residual of this problem stalls near 1e-8 ||f|| whatever the linear solver (its floor:
  // direct solves show it too), so a 1e-8 tolerance would make the Newton count a matter of
  // luck; 1e-7 is met one quadratic step after 1e-5 on either path.
  opt.tolerance = 1e-7;
  const StaticReport direct = solve_static(*direct_case.t.system, direct_case.load(), nullptr, opt);
  ASSERT_TRUE(direct.converged) << direct.message;
  opt.linear_solver = LinearSolverKind::cg_two_level;
  opt.two_level.layout = tube_rings(cg_case.t.mesh);
  const StaticReport cg = solve_static(*cg_case.t.system, cg_case.load(), nullptr, opt);
  ASSERT_TRUE(cg.converged) << cg.message;
  // Same Newton path: linear solves to 1e-10 relative do not change Newton's convergence.
  EXPECT_LE(std::abs(cg.iterations - direct.iterations), 1);
  const ShellSystem& a = *direct_case.t.system;
  const ShellSystem& b = *cg_case.t.system;
  const std::size_t tip = std::size_t(direct_case.t.mesh.node_sets.at("marker")[0]);
  const double tip_motion = (a.position(tip) - a.reference_position(tip)).norm();
  double worst = 0.0, worst_director = 0.0;
  for (std::size_t n = 0; n < a.nodes(); ++n) {
    worst = std::max(worst, (a.position(n) - b.position(n)).norm());
    worst_director = std::max(worst_director, (a.director(n) - b.director(n)).norm());
  }
  std::printf("tip moved %.3f mm; direct vs CG two-level: positions %.2e mm, directors %.2e\n",
              tip_motion, worst, worst_director);
  for (const StaticReport* r : {&direct, &cg}) {
    std::printf("  Newton residuals:");
    for (double h : r->last_residuals) std::printf(" %.1e", h);
    std::printf("\n");
  }
  EXPECT_GT(tip_motion, 30.0);  // a geometrically nonlinear step (the tip turns ~30 deg)
  // Both states satisfy ||r|| <= 1e-7 ||f||, and they differ by about K^{-1} (r_a - r_b): for a
  // tip load, whose response is the softest (beam) mode, |du| / |u| is then of the order of the
  // residual ratio, 1e-7, whatever the solver. 1e-6 of the tip motion is that bound with a
  // factor 10 for the mode mix; it does not lean on Newton's last step overshooting the
  // tolerance (it does: the states agree to ~1e-12 mm). A preconditioner that is not SPD, or CG
  // stopping short, moves Newton to another iterate or out of its quadratic range by far more.
  // Directors: the same bound over the tube's length, as rotations.
  EXPECT_LE(worst, 1e-6 * tip_motion);
  EXPECT_LE(worst_director, 1e-6 * tip_motion / 150.0 * 10.0);
}

// A time step's effective tangent c_K K + c_M M (ShiftedTangent): the balanced two-level form
// B = P A_c^-1 P^T + (I - P A_c^-1 P^T A) S^-1 (I - A P A_c^-1 P^T) gives B A P c = P c exactly
// for every coarse vector c (Mandel 1993), whatever the smoother S, if and only if A_c = P^T A P
// is the Galerkin product of the operator A that is applied. So applying B to A P c, with A
// assembled independently (ShellSystem::assemble, ShellMass::assemble), must return P c: a
// missing, unscaled or misplaced mass term breaks it by O(c_M M / K) on the rod modes. Both
// smoothers; a bent, clamped curved tube (a non-trivial tangent); lumped and consistent mass.
// Tolerance 1e-8 relative: the coarse Cholesky solve's round-off times cond(A_c) ~ 1e6.
TEST(RodTwoLevel, ShiftedTangentIsExactOnItsCoarseSpace) {
  for (MassKind kind : {MassKind::lumped, MassKind::consistent})
    for (RodSmoother smoother : {RodSmoother::ring_blocks, RodSmoother::nodal_blocks}) {
      Tube t = tube(60.0, 93.0, 8, 24, true);
      ShellSystem& s = *t.system;
      // Bent a little (a smooth lateral field growing along the tube): a tangent with stresses.
      Vector du("du", s.dofs());
      for (std::size_t n = 0; n < s.nodes(); ++n)
        if (!s.is_fixed(5 * n))
          du(5 * n) = 0.05 * std::pow(s.reference_position(n).norm() / 60.0, 2);
      s.update(du);
      ASSERT_GT(s.evaluate(true), 0.0);
      const ShellMass mass(t.mesh.x, t.mesh.director, t.mesh.thickness, t.mesh.connectivity,
                           6.45e-9, kind);
      // c_M = 4 / h^2 of a Bathe sub-step at h = 1/720 s (the peer turn's 1 deg steps), c_K = 1.3.
      const double c_mass = 4.0 / std::pow(1.0 / 720.0, 2), c_stiffness = 1.3;
      const Eigen::SparseMatrix<double> shift = c_mass * mass.assemble(s);
      RodCoarseOptions o;
      o.layout = tube_rings(t.mesh);
      o.smoother = smoother;
      const ShiftedTangent a{c_stiffness, &shift};
      RodTwoLevelPreconditioner b(s, o, a);
      b.update(a);  // the update path as well as the constructor's
      // A assembled: c_K K (masked) + c_M M with its fixed rows and columns removed.
      Eigen::SparseMatrix<double> m_free = shift;
      for (int k = 0; k < m_free.outerSize(); ++k)
        for (Eigen::SparseMatrix<double>::InnerIterator it(m_free, k); it; ++it)
          if (s.is_fixed(std::size_t(it.row())) || s.is_fixed(std::size_t(it.col())))
            it.valueRef() = 0.0;
      const Eigen::SparseMatrix<double> full = c_stiffness * s.assemble() + m_free;
      const solvers::CsrMatrix& p = b.coarse_space().prolongation();
      Eigen::VectorXd c = Eigen::VectorXd::LinSpaced(p.cols(), 1.0, 2.0);
      for (Index j = 0; j < c.size(); ++j) c(j) *= (j % 3 == 0 ? -1.0 : 1.0);
      const Eigen::VectorXd x = p * c;
      const Eigen::VectorXd ax = full * x;
      Vector r("r", s.dofs()), z("z", s.dofs());
      for (std::size_t i = 0; i < s.dofs(); ++i) r(i) = ax(Index(i));
      b.apply(r, z);
      double err = 0.0;
      for (std::size_t i = 0; i < s.dofs(); ++i) err = std::max(err, std::abs(z(i) - x(Index(i))));
      std::printf("%s mass, %s: |B A P c - P c| / |P c| = %.2e\n", to_string(kind),
                  smoother == RodSmoother::ring_blocks ? "ring blocks" : "nodal blocks",
                  err / x.lpNorm<Eigen::Infinity>());
      EXPECT_LE(err, 1e-8 * x.lpNorm<Eigen::Infinity>());
      // Without the shift the same B is not exact for A: the check can fail.
      RodTwoLevelPreconditioner unshifted(s, o);
      unshifted.apply(r, z);
      double off = 0.0;
      for (std::size_t i = 0; i < s.dofs(); ++i) off = std::max(off, std::abs(z(i) - x(Index(i))));
      EXPECT_GT(off, 1e-3 * x.lpNorm<Eigen::Infinity>());
    }
}

TEST(RodTwoLevel, NeedsUnderAFifthOfBlockJacobisIterations) {
  // The first Newton system of the cantilever: reference tangent, tip force.
  Cantilever c;
  ShellSystem& s = *c.t.system;
  s.evaluate(true);
  Vector b("b", s.dofs()), x("x", s.dofs());
  c.load()(1.0, b);
  const ShellTangentOperator K(s);
  const solvers::KrylovParameters p{.relative_tolerance = 1e-8, .max_iterations = 100000};
  const solvers::BlockJacobi<> bj(s.block_diagonal());
  const solvers::SolveResult rb = solvers::Cg<>(p).solve(K, bj, b, x);
  ASSERT_TRUE(rb.converged) << rb.reason;
  for (RodSmoother smoother : {RodSmoother::nodal_blocks, RodSmoother::ring_blocks}) {
    const RodTwoLevelPreconditioner M(
        s, {.layout = tube_rings(c.t.mesh), .station_stride = 4, .smoother = smoother});
    exec::deep_copy(x, 0.0);
    const solvers::SolveResult rt = solvers::Cg<>(p).solve(K, M, b, x);
    ASSERT_TRUE(rt.converged) << rt.reason;
    std::printf("CG iterations: block-Jacobi %zu, two-level on %s blocks %zu\n", rb.iterations,
                smoother == RodSmoother::ring_blocks ? "ring" : "nodal", rt.iterations);
    // Measured here: 6x fewer with nodal blocks (whose iterations still grow like 1/h around)
    // and 23x with ring blocks, the default; asserted: under 1/5 of block Jacobi's iterations
    // with ring blocks, under 1/3 with nodal blocks.
    const std::size_t factor = smoother == RodSmoother::ring_blocks ? 5 : 3;
    EXPECT_LT(factor * rt.iterations, rb.iterations);
  }
}

TEST(RodTwoLevel, RejectsALayoutThatIsNotTheMesh) {
  Tube t = tube(10.0, 0.0, 8, 4, true);
  EXPECT_THROW(RodCoarseSpace(*t.system, {.layout = {4, 8}}), std::invalid_argument);
  StaticOptions opt;
  opt.linear_solver = LinearSolverKind::cg_two_level;  // layout left unset
  auto load = [](double lambda, const Vector& f) {
    exec::deep_copy(f, 0.0);
    f(f.size() - 4) = 0.01 * lambda;  // a small force on the last node
  };
  EXPECT_THROW(solve_static(*t.system, load, nullptr, opt), std::invalid_argument);
}

}  // namespace
}  // namespace ctrfe::kernels
