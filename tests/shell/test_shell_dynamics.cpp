// SPDX-License-Identifier: MIT
// Shell dynamics (docs/dynamics.md): the shell mass (shell_mass.hpp) against closed forms of the
// meshes' own geometry and of the continuum, the transport of the rotational rates
// (shell_dynamics.hpp) against the director's path, and the ShellSystem run by core/dynamics: a
// cantilever strip's first frequency against Euler-Bernoulli, temporal orders on a large-deflection
// strip, a free tube spinning about its axis, the trapezoidal rule's energy on a small vibration,
// and a base ring turned through move_node.

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/SparseCholesky>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "core/dynamics/time_integrator.hpp"
#include "core/exec/profiling.hpp"
#include "core/mesh/tube_mesh.hpp"
#include "kernels/shell/shell_dynamics.hpp"
#include "kernels/shell/static_solver.hpp"

namespace ctrfe::kernels {
namespace {

using std::numbers::pi;
using Vector = ShellSystem::Vector;
using Vec3 = Eigen::Vector3d;
namespace dyn = dynamics;

constexpr double kRho = 6.45e-9;  // nitinol, t/mm^3 (core/model/material.hpp)
constexpr double kE = 48870.0;    // MPa

/// The mesh data a ShellSystem and a ShellMass are built from, and the system.
struct Model {
  exec::View<double**> x, d;
  exec::View<double*> a;
  exec::View<int**> conn;
  std::unique_ptr<ShellSystem> shell;
  std::vector<std::size_t> tip;  ///< strip: the nodes at x = L, by y
  mesh::ShellMesh mesh;          ///< tube: the mesh
  ShellMass mass(MassKind kind, double rho = kRho) const {
    return ShellMass(x, d, a, conn, rho, kind);
  }
};

/// A flat strip [0, L] x [0, b] in the x-y plane, nx x ny MITC4 (directors +z), clamped at x = 0.
Model strip(double L, double b, double t, double nu, int nx, int ny) {
  const std::size_t nn = std::size_t(nx + 1) * std::size_t(ny + 1);
  Model m;
  m.x = exec::View<double**>("x", nn, 3);
  m.d = exec::View<double**>("d", nn, 3);
  m.a = exec::View<double*>("a", nn);
  m.conn = exec::View<int**>("conn", std::size_t(nx * ny), 4);
  auto id = [ny](int i, int j) { return std::size_t(i * (ny + 1) + j); };
  for (int i = 0; i <= nx; ++i)
    for (int j = 0; j <= ny; ++j) {
      const std::size_t n = id(i, j);
      m.x(n, 0) = L * i / nx;
      m.x(n, 1) = b * j / ny;
      m.d(n, 2) = 1.0;
      m.a(n) = t;
    }
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      const std::size_t e = std::size_t(i * ny + j);
      m.conn(e, 0) = int(id(i, j));
      m.conn(e, 1) = int(id(i + 1, j));
      m.conn(e, 2) = int(id(i + 1, j + 1));
      m.conn(e, 3) = int(id(i, j + 1));
    }
  m.shell = std::make_unique<ShellSystem>(m.x, m.d, m.a, m.conn, mitc4::Material{kE, nu});
  for (int j = 0; j <= ny; ++j) {
    for (std::size_t dof = 0; dof < 5; ++dof) m.shell->fix(5 * id(0, j) + dof);
    m.tip.push_back(id(nx, j));
  }
  return m;
}

/// A free straight tube along z from the origin (nothing fixed).
Model tube(mesh::ElementType type, double R, double t, double L, int n_circ, int n_axial,
           double nu = 0.3) {
  mesh::TubeMeshSpec spec;
  spec.mid_radius = R;
  spec.thickness = t;
  spec.segments = {{SegmentKind::straight, L, 0.0}};
  spec.n_circ = n_circ;
  spec.n_axial = {n_axial};
  spec.type = type;
  Model m;
  m.mesh = mesh::build_tube_mesh(spec);
  m.x = m.mesh.x;
  m.d = m.mesh.director;
  m.a = m.mesh.thickness;
  m.conn = m.mesh.connectivity;
  m.shell = std::make_unique<ShellSystem>(m.x, m.d, m.a, m.conn, mitc4::Material{kE, nu});
  return m;
}

const char* name(mesh::ElementType type) {
  return type == mesh::ElementType::quad4 ? "MITC4" : "MITC6";
}

double max_abs_diff(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a - b).lpNorm<Eigen::Infinity>();
}

Eigen::VectorXd to_eigen(const Vector& v) {
  return Eigen::Map<const Eigen::VectorXd>(v.data(), Eigen::Index(v.size()));
}

// ------------------------------------------------------------------------------------------------
// Mass

// The MITC4 tube's cross-section is exactly the annulus between two regular n-gons of
// circumradius R -+ a/2 (x = (R + t a / 2) times the chord's point, since x_k = R e_k, V_k = e_k),
// and the 2 x 2 x 2 rule integrates its mass (det J0 linear in t, constant in r) and its polar
// moment (|x|^2 quadratic in r, (R + t a / 2)^3 cubic in t) exactly:
//   m = rho L n sin(2 pi / n) R a,   I = rho L n sin(th) (2 + cos(th)) ((R + a/2)^4 - (R - a/2)^4)
//   / 12.
// As n grows they tend to the continuum's 2 pi rho R a L and 2 pi rho R a L (R^2 + a^2 / 4). The
// lumped mass puts m on the nodes at radius R and adds the directors' m a^2 / 12.
TEST(ShellMass, Mitc4TubeHasThePolygonalAnnulusMassAndPolarMoment) {
  const double R = 1.22, a = 0.22, L = 10.0, omega = 3.0;
  for (int n : {8, 16, 64}) {
    Model m = tube(mesh::ElementType::quad4, R, a, L, n, 4);
    const double th = 2 * pi / n;
    const double ro = R + a / 2, ri = R - a / 2;
    const double mass = kRho * L * n * std::sin(th) * R * a;
    const double polar =
        kRho * L * n * std::sin(th) * (2 + std::cos(th)) * (std::pow(ro, 4) - std::pow(ri, 4)) / 12;
    const double mass_c = 2 * pi * kRho * R * a * L;
    const double polar_c = mass_c * (R * R + a * a / 4);
    Vector v("v", m.shell->dofs());
    double ke[2] = {};
    for (MassKind kind : {MassKind::consistent, MassKind::lumped}) {
      const ShellMass M = m.mass(kind);
      EXPECT_NEAR(M.total_mass() / mass, 1.0, 1e-13);
      // Rigid translation: T = m |c|^2 / 2 exactly (sum_k h_k = 1).
      const Vec3 c(0.3, -1.0, 2.0);
      rigid_rates(*m.shell, Vec3::Zero(), Vec3::Zero(), c, v);
      EXPECT_NEAR(M.kinetic_energy(*m.shell, v) / (0.5 * mass * c.squaredNorm()), 1.0, 1e-13) << n;
      // Spin about the axis.
      rigid_rates(*m.shell, omega * Vec3::UnitZ(), Vec3::Zero(), Vec3::Zero(), v);
      ke[int(kind)] = M.kinetic_energy(*m.shell, v);
      const double expected = kind == MassKind::consistent ? polar : mass * (R * R + a * a / 12);
      EXPECT_NEAR(ke[int(kind)] / (0.5 * omega * omega * expected), 1.0, 1e-13) << n;
      // The directors' inertia: m a^2 / 12 (t^2 det J0 is cubic in t on a cylinder: exact).
      EXPECT_NEAR(M.total_rotary_inertia() / (mass * a * a / 12), 1.0, 1e-13);
    }
    std::printf(
        "MITC4 tube, %2d around: mass / continuum %.6f (1 - th^2/6 = %.6f), polar moment: "
        "consistent / continuum %.6f, lumped / (m_c (R^2 + a^2/12)) %.6f, lumped / consistent "
        "%.6f\n",
        n, mass / mass_c, 1 - th * th / 6, 2 * ke[0] / (omega * omega * polar_c),
        2 * ke[1] / (omega * omega * mass_c * (R * R + a * a / 12)), ke[1] / ke[0]);
  }
}

// MITC6's quadratic geometry follows the circle to O(th^4): mass and polar moment against the
// continuum (no closed form of the discrete geometry here).
TEST(ShellMass, Mitc6TubeConvergesToTheContinuumMassAndPolarMoment) {
  const double R = 1.22, a = 0.22, L = 10.0, omega = 3.0;
  double previous = 1.0;
  for (int n : {4, 8, 16}) {
    Model m = tube(mesh::ElementType::tri6, R, a, L, n, 4);
    const double mass_c = 2 * pi * kRho * R * a * L;
    const double polar_c = mass_c * (R * R + a * a / 4);
    const ShellMass M = m.mass(MassKind::consistent), Ml = m.mass(MassKind::lumped);
    EXPECT_DOUBLE_EQ(M.total_mass(), Ml.total_mass());
    Vector v("v", m.shell->dofs());
    rigid_rates(*m.shell, Vec3::Zero(), Vec3::Zero(), Vec3(0.0, 0.0, 1.0), v);
    EXPECT_NEAR(M.kinetic_energy(*m.shell, v) / (0.5 * M.total_mass()), 1.0, 1e-13);
    EXPECT_NEAR(Ml.kinetic_energy(*m.shell, v) / (0.5 * M.total_mass()), 1.0, 1e-13);
    rigid_rates(*m.shell, omega * Vec3::UnitZ(), Vec3::Zero(), Vec3::Zero(), v);
    const double ic = 2 * M.kinetic_energy(*m.shell, v) / (omega * omega);
    const double il = 2 * Ml.kinetic_energy(*m.shell, v) / (omega * omega);
    const double th = 2 * pi / n;
    std::printf(
        "MITC6 tube, %2d around: mass / continuum - 1 = %.2e, polar consistent / continuum - 1 = "
        "%.2e, lumped / (m_c (R^2 + a^2/12)) - 1 = %.2e, lumped / consistent %.6f\n",
        n, M.total_mass() / mass_c - 1, ic / polar_c - 1, il / (mass_c * (R * R + a * a / 12)) - 1,
        il / ic);
    // Quadratic interpolation of the circle: errors O(th^4).
    EXPECT_LT(std::abs(M.total_mass() / mass_c - 1), 0.05 * std::pow(th, 4));
    EXPECT_LT(std::abs(ic / polar_c - 1), 0.1 * std::pow(th, 4));
    EXPECT_LT(std::abs(il / (mass_c * (R * R + a * a / 12)) - 1), 0.1 * std::pow(th, 4));
    EXPECT_LT(std::abs(ic / polar_c - 1), previous);
    previous = std::abs(ic / polar_c - 1);
  }
}

// On a flat strip det J0 is constant through the thickness: no translation-rotation coupling,
// and the directors' inertia is rho a^3 / 12 per area, also on a distorted mesh.
TEST(ShellMass, FlatShellHasRotaryInertiaRhoA3Over12AndNoCoupling) {
  const double L = 4.0, b = 1.0, t = 0.1;
  Model m = strip(L, b, t, 0.3, 4, 2);
  // Distort the interior nodes in-plane: the reference geometry the mass is built from (the
  // system's frames, all about +z, are unaffected).
  m.x(4, 0) += 0.13;
  m.x(4, 1) -= 0.07;
  m.x(7, 0) -= 0.11;
  for (MassKind kind : {MassKind::consistent, MassKind::lumped}) {
    const ShellMass M = m.mass(kind);
    EXPECT_NEAR(M.total_mass() / (kRho * L * b * t), 1.0, 1e-13);
    EXPECT_NEAR(M.total_rotary_inertia() / (kRho * t * t * t / 12 * L * b), 1.0, 1e-13);
    const Eigen::SparseMatrix<double> A = M.assemble(*m.shell);
    double coupling = 0.0, largest = 0.0;
    for (int col = 0; col < A.outerSize(); ++col)
      for (Eigen::SparseMatrix<double>::InnerIterator it(A, col); it; ++it) {
        largest = std::max(largest, std::abs(it.value()));
        if ((it.row() % 5 < 3) != (it.col() % 5 < 3))
          coupling = std::max(coupling, std::abs(it.value()));
      }
    EXPECT_LT(coupling, 1e-15 * largest) << to_string(kind);
  }
}

// apply, assemble and block_diagonal agree; M is symmetric positive definite; the nodal rotary
// block is c_kk I_2 whatever the frame. On a deformed curved tube (frames turned by update).
TEST(ShellMass, OperatorsAgreeAndAreSymmetricPositiveDefinite) {
  for (auto type : {mesh::ElementType::quad4, mesh::ElementType::tri6}) {
    mesh::TubeMeshSpec spec;
    spec.mid_radius = 1.22;
    spec.thickness = 0.22;
    spec.segments = {{SegmentKind::straight, 3.0, 0.0}, {SegmentKind::curved, 6.0, 8.0}};
    spec.n_circ = 6;
    spec.n_axial = {2, 3};
    spec.type = type;
    const mesh::ShellMesh msh = mesh::build_tube_mesh(spec);
    ShellSystem s(msh.x, msh.director, msh.thickness, msh.connectivity, mitc4::Material{kE, 0.3});
    const std::size_t n = s.dofs();
    Vector du("du", n), x("x", n), y("y", n);
    std::mt19937 gen(11);
    std::uniform_real_distribution<double> u(-0.3, 0.3);
    for (std::size_t i = 0; i < n; ++i) du(i) = u(gen);
    s.update(du);
    for (std::size_t i = 0; i < n; ++i) x(i) = u(gen);
    for (MassKind kind : {MassKind::consistent, MassKind::lumped}) {
      const ShellMass M(msh.x, msh.director, msh.thickness, msh.connectivity, kRho, kind);
      M.apply(s, x, y);
      const Eigen::SparseMatrix<double> A = M.assemble(s);
      const Eigen::VectorXd ya = A * to_eigen(x);
      const double scale = to_eigen(y).lpNorm<Eigen::Infinity>();
      EXPECT_LT(max_abs_diff(ya, to_eigen(y)), 1e-14 * scale) << name(type) << to_string(kind);
      const Eigen::SparseMatrix<double> At = A.transpose();
      EXPECT_LT((A - At).norm(), 1e-15 * A.norm());
      const Eigen::SimplicialLLT<Eigen::SparseMatrix<double>> llt(A);
      EXPECT_EQ(llt.info(), Eigen::Success) << name(type) << " " << to_string(kind);
      const exec::View<double***> B = M.block_diagonal(s);
      double diff = 0.0, big = 0.0;
      for (std::size_t k = 0; k < s.nodes(); ++k) {
        for (std::size_t i = 0; i < 5; ++i)
          for (std::size_t j = 0; j < 5; ++j) {
            const double aij = A.coeff(long(5 * k + i), long(5 * k + j));
            diff = std::max(diff, std::abs(B(k, i, j) - aij));
            big = std::max(big, std::abs(aij));
          }
        EXPECT_EQ(B(k, 3, 4), 0.0);
        EXPECT_EQ(B(k, 3, 3), B(k, 4, 4));
      }
      EXPECT_LT(diff, 1e-15 * big);
    }
  }
}

// The kinetic energy of a motion does not depend on where the body is or which (V1, V2) its
// nodes carry: a tube's spin, before and after the whole tube is turned (move_node re-frames
// every node), and a second spin axis.
TEST(ShellMass, KineticEnergyIsFrameInvariant) {
  Model m = tube(mesh::ElementType::quad4, 1.22, 0.22, 5.0, 8, 3);
  const Vec3 w(0.4, -1.1, 2.0), c(0.1, 0.2, 1.0);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(2.1, Vec3(1, 2, -0.5).normalized()).matrix();
  for (MassKind kind : {MassKind::consistent, MassKind::lumped}) {
    const ShellMass M = m.mass(kind);
    Vector v("v", m.shell->dofs());
    for (std::size_t n = 0; n < m.shell->nodes(); ++n)
      m.shell->move_node(n, Eigen::Matrix3d::Identity(), Vec3::Zero(), Vec3::Zero());
    rigid_rates(*m.shell, w, c, Vec3::Zero(), v);
    const double before = M.kinetic_energy(*m.shell, v);
    for (std::size_t n = 0; n < m.shell->nodes(); ++n)
      m.shell->move_node(n, R, Vec3::Zero(), Vec3(1, 2, 3));
    rigid_rates(*m.shell, R * w, R * c + Vec3(1, 2, 3), Vec3::Zero(), v);
    EXPECT_NEAR(M.kinetic_energy(*m.shell, v) / before, 1.0, 1e-13) << to_string(kind);
  }
}

TEST(ShellMass, RejectsBadInput) {
  Model m = strip(1.0, 1.0, 0.1, 0.3, 1, 1);
  EXPECT_THROW(ShellMass(m.x, m.d, m.a, m.conn, 0.0, MassKind::lumped), std::invalid_argument);
  exec::View<int**> five("c", 1, 5);
  EXPECT_THROW(ShellMass(m.x, m.d, m.a, five, 1.0, MassKind::lumped), std::invalid_argument);
  // Clockwise seen along the director: det J0 < 0.
  exec::View<int**> cw("cw", 1, 4);
  for (std::size_t k = 0; k < 4; ++k) cw(0, k) = m.conn(0, 3 - k);
  EXPECT_THROW(ShellMass(m.x, m.d, m.a, cw, 1.0, MassKind::consistent), std::invalid_argument);
}

// ------------------------------------------------------------------------------------------------
// Transport of the rotational rates

// A node's director driven along theta(t) (in the start frame's plane, axis turning) through
// ShellSystem::update; at t1 the rates of the next step's in-plane rotation vector psi (from the
// frame update leaves) by central differences of the director path, against the transport.
TEST(ShellDynamicsTransport, TangentMapGivesTheRatesOfTheNextStepsRotationVector) {
  Model m = strip(1.0, 1.0, 0.1, 0.3, 1, 1);
  ShellSystem& s = *m.shell;
  ShellDynamics sys(s, m.mass(MassKind::lumped));
  const auto start = sys.save();
  const std::size_t node = 3;  // a free node (x = L)
  const Eigen::Vector2d q0(0.7, -0.2), q1(-0.9, 1.3), q2(2.0, 0.5);
  auto theta = [&](double t) -> Eigen::Vector2d {
    return q0 * t + q1 * t * t / 2 + q2 * t * t * t / 6;
  };
  auto theta_dot = [&](double t) -> Eigen::Vector2d { return q0 + q1 * t + q2 * t * t / 2; };
  auto theta_ddot = [&](double t) -> Eigen::Vector2d { return q1 + q2 * t; };
  Vector du("du", s.dofs());
  auto director_at = [&](double t) {
    const Eigen::Vector2d q = theta(t);
    du(5 * node + 3) = q(0);
    du(5 * node + 4) = q(1);
    sys.set_increment(*start, du);
    return s.director(node);
  };
  const double t1 = 0.6;  // |theta| ~ 0.5 rad
  const Vec3 V = director_at(t1), V1 = s.frame_v1(node), V2 = s.frame_v2(node);
  auto psi = [&](double t) {
    const Vec3 W = director_at(t);
    const Vec3 axis = V.cross(W);
    const double angle = std::atan2(axis.norm(), V.dot(W));
    const Vec3 p = axis.norm() > 0 ? Vec3(angle * axis.normalized()) : Vec3::Zero();
    return Eigen::Vector2d(p.dot(V1), p.dot(V2));
  };
  const double tau = 1e-4;
  const Eigen::Vector2d pp = psi(t1 + tau), pm = psi(t1 - tau);
  const Eigen::Vector2d psi_dot = (pp - pm) / (2 * tau), psi_ddot = (pp + pm) / (tau * tau);

  // Through the adapter (the integrator's call): du, v, a of the step.
  const Eigen::Vector2d q = theta(t1), qd = theta_dot(t1), qdd = theta_ddot(t1);
  director_at(t1);
  Vector v("v", s.dofs()), a("a", s.dofs());
  du(5 * node + 3) = q(0);
  du(5 * node + 4) = q(1);
  v(5 * node + 3) = qd(0);
  v(5 * node + 4) = qd(1);
  a(5 * node + 3) = qdd(0);
  a(5 * node + 4) = qdd(1);
  sys.transport(du, v, a);
  const Eigen::Vector2d vt(v(5 * node + 3), v(5 * node + 4)), at(a(5 * node + 3), a(5 * node + 4));
  const double ev = (vt - psi_dot).norm() / psi_dot.norm();
  const double ea = (at - psi_ddot).norm() / psi_ddot.norm();
  const double ev_frame = (qd - psi_dot).norm() / psi_dot.norm();
  const double ea_frame = (qdd - psi_ddot).norm() / psi_ddot.norm();
  std::printf(
      "transport at |theta| = %.3f: relative error of v' %.1e, a' %.1e (tangent map); %.1e, %.1e "
      "(frame: components unchanged)\n",
      q.norm(), ev, ea, ev_frame, ea_frame);
  EXPECT_LT(ev, 1e-8);  // central differences: O(tau^2) ~ 1e-8
  EXPECT_LT(ea, 1e-5);  // second differences: eps / tau^2 ~ 1e-8 of |psi| / |psi_ddot|
  EXPECT_GT(ev_frame, 1e-3);
  EXPECT_GT(ea_frame, 1e-2);
  // Zero rotation: identity.
  const double z[2] = {0.0, 0.0};
  double v0[2] = {1.0, 2.0}, a0[2] = {3.0, 4.0};
  transport_rotation_rates(z, v0, a0);
  EXPECT_EQ(v0[0], 1.0);
  EXPECT_EQ(a0[1], 4.0);
  // Tiny rotations (the series branch) join the closed form.
  // Tiny rotations (the series branch, phi < 1e-2) join the closed form: across the switch the
  // corrections v' - v, a' - a change by O(d phi / phi) = 4e-3 of themselves.
  const double th_s[2] = {0.998e-2 * 0.6, 0.998e-2 * 0.8},
               th_c[2] = {1.002e-2 * 0.6, 1.002e-2 * 0.8};
  const double v_in[2] = {0.3, -1.0}, a_in[2] = {2.0, 0.5};
  double vs[2] = {v_in[0], v_in[1]}, as[2] = {a_in[0], a_in[1]};
  double vc[2] = {v_in[0], v_in[1]}, ac[2] = {a_in[0], a_in[1]};
  transport_rotation_rates(th_s, vs, as);
  transport_rotation_rates(th_c, vc, ac);
  for (int i = 0; i < 2; ++i) {
    EXPECT_LT(std::abs((vs[i] - v_in[i]) - (vc[i] - v_in[i])), 1e-2 * std::abs(vc[i] - v_in[i]));
    EXPECT_LT(std::abs((as[i] - a_in[i]) - (ac[i] - a_in[i])), 1e-2 * std::abs(ac[i] - a_in[i]));
  }
}

// ------------------------------------------------------------------------------------------------
// Dynamics

/// Newton to 1e-8 of the balance's scale, or to a stalled residual below floor of it (the rounding
/// floor of thin shells in small motions, core/dynamics NewtonOptions::floor_tolerance: here the
/// membrane forces' eps |x| E t / h_e reach 1e-6 to 1e-5 of the bending forces of a 0.2 mm strip
/// near a turning point, above any fixed tolerance one would want for larger motions).
dyn::DynamicOptions options(double dt, double floor = 1e-4) {
  dyn::DynamicOptions o;
  o.dt = dt;
  o.newton.tolerance = 1e-8;
  o.newton.floor_tolerance = floor;
  o.newton.max_iterations = 25;
  return o;
}

/// Runs `scheme` on the system from its current state (velocity v0, or rest) to t_end at step h.
dyn::DynamicReport run(ShellDynamics& sys, const std::string& scheme, double h, double t_end,
                       const Vector& v0 = {},
                       const std::function<void(const dyn::StepRecord&)>& on_step = {},
                       double floor = 1e-4) {
  dyn::TimeIntegrator ti(sys, dyn::make_scheme(scheme), options(h, floor));
  ti.on_step = on_step;
  ti.initialize(0.0, v0);
  return ti.advance_to(t_end);
}

/// The free-DOF part of a matrix, dense.
Eigen::MatrixXd free_part(const Eigen::SparseMatrix<double>& A, const std::vector<std::size_t>& f) {
  const Eigen::MatrixXd D(A);
  Eigen::MatrixXd out(f.size(), f.size());
  for (std::size_t i = 0; i < f.size(); ++i)
    for (std::size_t j = 0; j < f.size(); ++j) out(long(i), long(j)) = D(long(f[i]), long(f[j]));
  return out;
}

std::vector<std::size_t> free_dofs(const ShellSystem& s) {
  std::vector<std::size_t> f;
  for (std::size_t i = 0; i < s.dofs(); ++i)
    if (!s.is_fixed(i)) f.push_back(i);
  return f;
}

// The strip of (a) and (d): 50 x 2 x 0.2 mm of nitinol, nu = 0 (no anticlastic stiffening: the
// strip is the Euler-Bernoulli beam EI = E b t^3 / 12), L / t = 250 (shear and rotary inertia
// change f1 by ~1e-5).
constexpr double kStripL = 50.0, kStripB = 2.0, kStripT = 0.2;

double beam_first_frequency() {
  const double EI = kE * kStripB * std::pow(kStripT, 3) / 12, rhoA = kRho * kStripB * kStripT;
  const double beta = 1.8751040687119611;
  return beta * beta * std::sqrt(EI / (rhoA * std::pow(kStripL, 4))) / (2 * pi);
}

struct Mode {
  double frequency = 0.0;  ///< [Hz]
  Eigen::VectorXd shape;   ///< all DOFs (fixed: 0), M-normalised
};

/// K phi = omega^2 M phi on the free DOFs at the reference state: the first mode.
Mode first_mode(Model& m, MassKind kind) {
  ShellSystem& s = *m.shell;
  s.evaluate(true);
  const ShellMass M = m.mass(kind);
  const std::vector<std::size_t> f = free_dofs(s);
  const Eigen::MatrixXd K = free_part(s.assemble(), f), Mf = free_part(M.assemble(s), f);
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> eig(K, Mf);
  Mode out;
  out.frequency = std::sqrt(eig.eigenvalues()(0)) / (2 * pi);
  out.shape = Eigen::VectorXd::Zero(long(s.dofs()));
  for (std::size_t i = 0; i < f.size(); ++i) out.shape(long(f[i])) = eig.eigenvectors()(long(i), 0);
  return out;
}

// (a) The cantilever strip's first bending frequency from K and M against Euler-Bernoulli,
// f = 1.875^2 sqrt(EI / (rho A L^4)) / (2 pi), under mesh refinement: MITC4 converges at second
// order (the error quarters per halving), from above with the consistent mass, from below with
// the lumped one.
TEST(ShellDynamics, CantileverStripFirstFrequencyMatchesEulerBernoulli) {
  const double f_eb = beam_first_frequency();
  double err_prev[2] = {0.0, 0.0};
  for (int nx : {8, 16, 32}) {
    double ratio[2];
    for (MassKind kind : {MassKind::consistent, MassKind::lumped}) {
      Model m = strip(kStripL, kStripB, kStripT, 0.0, nx, 2);
      ratio[int(kind)] = first_mode(m, kind).frequency / f_eb;
      const double err = std::abs(ratio[int(kind)] - 1);
      if (nx > 8) {
        EXPECT_LT(err, 0.3 * err_prev[int(kind)]) << "second-order convergence";
      }
      err_prev[int(kind)] = err;
    }
    std::printf("strip %2d x 2 MITC4: f1 / f_EB (%.3f Hz) = %.6f consistent, %.6f lumped\n", nx,
                f_eb, ratio[0], ratio[1]);
    EXPECT_GT(ratio[0], 1.0);
    EXPECT_LT(ratio[1], 1.0);
    // Tolerance from the mesh: the second-order error c / nx^2, c = 0.12 (consistent) and 0.27
    // (lumped) measured on nx = 8, 16, 32; 0.3 / nx^2 bounds both.
    EXPECT_LT(std::abs(ratio[0] - 1), 0.3 / (nx * nx));
    EXPECT_LT(std::abs(ratio[1] - 1), 0.3 / (nx * nx));
  }
}

// (a, continued) The strip set vibrating in its first mode (from the undeformed state with the
// mode's velocity: a deformed start would carry the membrane strain w'^2 / 2 of the linear mode,
// which at w ~ t holds a fifth of the energy in stiff axial modes) with the trapezoidal rule at
// dt = T / 40, tip amplitude 1e-3 L: the period from the tip's zero crossings is the eigenperiod
// times the rule's elongation Omega / (2 atan(Omega / 2)), Omega = 2 pi dt / T.
TEST(ShellDynamics, CantileverStripFreeVibrationHasTheEigenperiod) {
  for (MassKind kind : {MassKind::consistent, MassKind::lumped}) {
    Model m = strip(kStripL, kStripB, kStripT, 0.0, 16, 2);
    const Mode mode = first_mode(m, kind);
    const std::size_t tip = m.tip[1];
    const double T = 1.0 / mode.frequency, h = T / 40;
    const double scale = 1e-3 * kStripL / std::abs(mode.shape(long(5 * tip + 2)));
    Vector v0("v0", m.shell->dofs());
    for (std::size_t i = 0; i < v0.size(); ++i) v0(i) = 2 * pi / T * scale * mode.shape(long(i));
    ShellDynamics sys(*m.shell, m.mass(kind));
    std::vector<double> crossings;
    double z_prev = 0.0, t_prev = 0.0;
    const dyn::DynamicReport rep =
        run(sys, "trapezoidal", h, 8.2 * T, v0, [&](const dyn::StepRecord& r) {
          const double z = m.shell->position(tip).z();
          if (r.step > 1 && (z < 0) != (z_prev < 0))
            crossings.push_back(t_prev + (r.time - t_prev) * z_prev / (z_prev - z));
          z_prev = z;
          t_prev = r.time;
        });
    ASSERT_TRUE(rep.completed) << rep.message;
    ASSERT_EQ(crossings.size(), 16u);
    const double period = 2 * (crossings.back() - crossings.front()) / double(crossings.size() - 1);
    const double Omega = 2 * pi * h / T;
    const double elongation = Omega / (2 * std::atan(Omega / 2));
    std::printf(
        "strip free vibration (%s): period / eigenperiod = %.6f, trapezoidal elongation "
        "%.6f, %ld Newton iterations in %ld steps\n",
        to_string(kind), period / T, elongation, rep.newton_iterations, rep.steps);
    EXPECT_NEAR(period / T / elongation, 1.0, 1e-4);
  }
}

Eigen::VectorXd positions(const ShellSystem& s) {
  Eigen::VectorXd x(3 * long(s.nodes()));
  for (std::size_t n = 0; n < s.nodes(); ++n) x.segment<3>(3 * long(n)) = s.position(n);
  return x;
}

// (b) Temporal order on a geometrically nonlinear strip motion: the strip (16 x 2, nu = 0.3) set
// swinging from its undeformed state with its first mode's velocity, so large that the tip
// reaches 0.3 L (tip rotation ~0.45 rad) at T1 / 4. The nodal positions against a fine-step
// Bathe reference (h = T1 / 2048): 2 for the Bathe method and the trapezoidal rule at T1 / 2,
// where their leading error, the phase, shows (the tip passes through 0 with its largest
// velocity); 1 for backward Euler at T1 / 4, where its leading error, the amplitude decay, shows
// (at T1 / 2 the decay is multiplied by a vanishing displacement and the orders read 1.6-1.7).
// A start whose content is the first mode keeps the unresolved high modes out of the errors
// (a released point load, or a body force switched on, puts a little into each of them, and the
// orders then wander as step halvings resolve them one by one); the trapezoidal rule, which
// keeps the high modes that the nonlinearity feeds, still reads 1.8 from 32 to 64 steps over a
// quarter swing. In this plane motion theta and theta_dot are parallel and both transports of
// the rotational rates give the same steps.
TEST(ShellDynamics, TemporalOrderOnALargeSwingOfAStrip) {
  Model m = strip(kStripL, kStripB, kStripT, 0.3, 16, 2);
  ShellSystem& s = *m.shell;
  const Mode mode = first_mode(m, MassKind::consistent);
  const std::size_t tip = m.tip[1];
  const double T = 1.0 / mode.frequency, amplitude = 0.3 * kStripL;
  Vector v0("v0", s.dofs());
  const double scale = amplitude / std::abs(mode.shape(long(5 * tip + 2)));
  for (std::size_t i = 0; i < v0.size(); ++i) v0(i) = 2 * pi / T * scale * mode.shape(long(i));
  const ShellSystem::State start = s.save();
  auto end_state = [&](const std::string& scheme, int steps, double t_end) {
    s.restore(start);
    ShellDynamics sys(s, m.mass(MassKind::consistent));
    const dyn::DynamicReport rep = run(sys, scheme, t_end / steps, t_end, v0, {}, 1e-6);
    EXPECT_TRUE(rep.completed) << rep.message;
    EXPECT_EQ(rep.cuts, 0) << scheme << " " << steps;
    return positions(s);
  };
  const Eigen::VectorXd quarter = end_state("bathe", 512, T / 4);
  std::printf("swing: tip at %.3f L at T1 / 4 (0.3 L in the linear motion)\n",
              std::abs(s.position(tip).z()) / kStripL);
  EXPECT_GT(std::abs(s.position(tip).z()), 0.25 * kStripL);
  const Eigen::VectorXd half = end_state("bathe", 1024, T / 2);
  struct Case {
    std::string scheme;
    double order, t_end;
    std::vector<int> steps;
  };
  const Case cases[] = {
      {"bathe", 2.0, T / 2, {16, 32, 64}},
      {"trapezoidal", 2.0, T / 2, {16, 32, 64}},
      {"backward-euler", 1.0, T / 4, {16, 32, 64}},
  };
  for (const Case& c : cases) {
    const Eigen::VectorXd& ref = c.t_end < T / 3 ? quarter : half;
    std::vector<double> err;
    for (int n : c.steps) err.push_back(max_abs_diff(end_state(c.scheme, n, c.t_end), ref));
    std::printf("order, %s at T1 / %.0f: max position error / amplitude", c.scheme.c_str(),
                T / c.t_end);
    for (double e : err) std::printf(" %.3e", e / amplitude);
    std::printf("; orders");
    for (std::size_t i = 1; i < err.size(); ++i) {
      const double p = std::log2(err[i - 1] / err[i]);
      std::printf(" %.3f", p);
      EXPECT_NEAR(p, c.order, 0.1) << c.scheme;
    }
    std::printf("\n");
  }
}

// (c) A free tube spun about its axis at 1 turn/s, 10 deg per step, 3 turns with the Bathe
// method: the directors turn by 1080 deg through finite rotations and the transported rates. The
// start is the steady spin (v0 the rigid rotation, a0 its centripetal acceleration; a0 from the
// equation of motion of the unstressed tube, 0, makes the first steps lose ~1% to the hoop mode,
// printed for the record). The kinetic energy decays by the method's dissipation, 9e-4 per turn
// here, falling as h^3 (6.6e-3 at 20 deg per step, 1.2e-4 at 5); tolerance 5e-3 over 3 turns.
// The shape stays a tube: every node at its radius and axial position, the directors radial,
// the strain energy a vanishing part of the kinetic.
TEST(ShellDynamics, FreeTubeSpunAboutItsAxisKeepsItsEnergyAndShape) {
  const double R = 1.22, a = 0.22, L = 10.0, omega = 2 * pi;
  struct Case {
    mesh::ElementType type;
    MassKind kind;
    bool steady_start;
  };
  for (const Case c : {Case{mesh::ElementType::quad4, MassKind::consistent, true},
                       Case{mesh::ElementType::quad4, MassKind::lumped, true},
                       Case{mesh::ElementType::tri6, MassKind::consistent, true},
                       Case{mesh::ElementType::quad4, MassKind::consistent, false}}) {
    Model m = tube(c.type, R, a, L, 12, 6);
    ShellSystem& s = *m.shell;
    ShellDynamics sys(s, m.mass(c.kind));
    Vector v0("v0", s.dofs()), a0("a0", s.dofs());
    const Vec3 w = omega * Vec3::UnitZ();
    rigid_rates(s, w, Vec3::Zero(), Vec3::Zero(), v0);
    for (std::size_t n = 0; n < s.nodes(); ++n) {
      const Vec3 acc = w.cross(w.cross(s.position(n)));
      for (std::size_t d = 0; d < 3; ++d) a0(5 * n + d) = acc(long(d));
    }
    double ke0 = 0, ke_min = INFINITY, ke_max = 0, ke_end = 0, shape = 0, director = 0;
    double strain = 0, lag = 0;
    const std::size_t marker = std::size_t(m.mesh.node_sets.at("marker")[0]);
    dyn::TimeIntegrator ti(sys, dyn::make_scheme("bathe"), options(1.0 / 36));
    ti.on_step = [&](const dyn::StepRecord& r) {
      if (r.step == 0) ke0 = r.kinetic_energy;
      ke_min = std::min(ke_min, r.kinetic_energy);
      ke_max = std::max(ke_max, r.kinetic_energy);
      ke_end = r.kinetic_energy;
      strain = std::max(strain, r.strain_energy / ke0);
      for (std::size_t n = 0; n < s.nodes(); ++n) {
        const Vec3 x = s.position(n), X = s.reference_position(n);
        const double radius = std::hypot(x.x(), x.y());
        shape = std::max({shape, std::abs(radius - R) / R, std::abs(x.z() - X.z()) / R});
        const Vec3 radial = Vec3(x.x(), x.y(), 0.0) / radius;
        director = std::max(director, (s.director(n) - radial).norm());
      }
      const Vec3 xm = s.position(marker);
      lag = std::remainder(omega * r.time - std::atan2(xm.y(), xm.x()), 2 * pi);
    };
    if (c.steady_start)
      ti.initialize(0.0, v0, a0);
    else
      ti.initialize(0.0, v0);
    const dyn::DynamicReport rep = ti.advance_to(3.0);
    ASSERT_TRUE(rep.completed) << rep.message;
    EXPECT_EQ(rep.cuts, 0);
    std::printf(
        "free tube spin, %s %s, %s start: KE / KE0 in [%.6f, %.6f], end %.6f, shape "
        "%.1e, directors %.1e, strain / KE0 %.1e, phase lag after 3 turns %.2f deg, %.1f "
        "Newton iterations per step\n",
        name(c.type), to_string(c.kind), c.steady_start ? "steady" : "unstressed", ke_min / ke0,
        ke_max / ke0, ke_end / ke0, shape, director, strain, lag * 180 / pi,
        double(rep.newton_iterations) / double(rep.steps));
    EXPECT_GT(ke_min / ke0, c.steady_start ? 1 - 5e-3 : 1 - 2e-2);
    EXPECT_LT(ke_max / ke0, 1 + 1e-6);  // the Bathe method never creates energy here
    EXPECT_LT(shape, 1e-8);
    EXPECT_LT(director, 1e-8);
    EXPECT_LT(strain, 1e-8);
  }
}

// (d) The trapezoidal rule conserves K + U of a small vibration of the strip (set moving from
// the undeformed state with the smooth velocity w_dot = V (x / L)^2, which excites many modes;
// tip amplitude ~1e-4 L) over 10 first periods at dt = T1 / 20, the higher modes unresolved; the
// Bathe method at the same step loses the energy of the modes it does not resolve.
TEST(ShellDynamics, TrapezoidalRuleConservesTheEnergyOfALinearVibration) {
  Model m = strip(kStripL, kStripB, kStripT, 0.3, 16, 2);
  const double T = 1.0 / beam_first_frequency(), V = 1e-4 * kStripL * 2 * pi / T;
  Vector v0("v0", m.shell->dofs());
  for (std::size_t n = 0; n < m.shell->nodes(); ++n) {
    const double xi = m.shell->reference_position(n).x() / kStripL;
    v0(5 * n + 2) = V * xi * xi;
    v0(5 * n + 4) = -2 * V * xi / kStripL;  // the director follows the slope: V_dot = beta_dot V1
  }
  double drift[2] = {};
  int i = 0;
  for (const char* scheme : {"trapezoidal", "bathe"}) {
    for (std::size_t n = 0; n < m.shell->nodes(); ++n)
      m.shell->move_node(n, Eigen::Matrix3d::Identity(), Vec3::Zero(), Vec3::Zero());
    ShellDynamics sys(*m.shell, m.mass(MassKind::consistent));
    double e0 = 0, worst = 0, last = 0;
    const dyn::DynamicReport rep =
        run(sys, scheme, T / 20, 10 * T, v0, [&](const dyn::StepRecord& r) {
          const double e = r.kinetic_energy + r.strain_energy;
          if (r.step == 0) e0 = e;
          worst = std::max(worst, std::abs(e - e0) / e0);
          last = e / e0;
        });
    ASSERT_TRUE(rep.completed) << rep.message;
    std::printf(
        "small vibration, %s: max |E - E0| / E0 = %.2e, E_end / E0 = %.6f, %ld Newton "
        "iterations in %ld steps, %ld cuts\n",
        scheme, worst, last, rep.newton_iterations, rep.steps, rep.cuts);
    drift[i++] = scheme == std::string("trapezoidal") ? worst : 1 - last;
  }
  // Measured 9e-8: the geometric nonlinearity at this amplitude and Newton's floor acceptance.
  EXPECT_LT(drift[0], 5e-7);
  EXPECT_GT(drift[1], 1e-3);
}

// A base ring turned through prescribed motion (ShellDynamics::prescribe -> move_node): a short
// straight tube's base turned 90 deg about its axis in 0.25 s, slowly against its torsional
// period (0.07 ms); the distal ring follows with a lag far below a degree.
TEST(ShellDynamics, PrescribedBaseTurnIsFollowedByTheFreeEnd) {
  Model m = tube(mesh::ElementType::quad4, 1.22, 0.22, 10.0, 8, 6);
  ShellDynamics sys(*m.shell, m.mass(MassKind::lumped));
  const double rate = (pi / 2) / 0.25;
  sys.prescribe(m.mesh.node_sets.at("base"), [rate](double t) {
    RigidMotion r;
    r.rotation = Eigen::AngleAxisd(rate * t, Vec3::UnitZ()).matrix();
    return r;
  });
  const std::size_t marker = std::size_t(m.mesh.node_sets.at("marker")[0]);
  double worst = 0.0;
  const dyn::DynamicReport rep =
      run(sys, "bathe", 0.25 / 20, 0.25, {}, [&](const dyn::StepRecord& r) {
        const Vec3 x = m.shell->position(marker);
        worst = std::max(
            worst, std::abs(std::remainder(rate * r.time - std::atan2(x.y(), x.x()), 2 * pi)));
      });
  ASSERT_TRUE(rep.completed) << rep.message;
  EXPECT_EQ(rep.cuts, 0);
  const Vec3 x = m.shell->position(marker);
  std::printf("base turn 90 deg: distal marker at %.6f deg, largest lag %.2e deg\n",
              std::atan2(x.y(), x.x()) * 180 / pi, worst * 180 / pi);
  EXPECT_NEAR(std::atan2(x.y(), x.x()), pi / 2, 1e-5);
  EXPECT_LT(worst * 180 / pi, 1e-3);
}

// The fast path of the peer turn (perf/tube_turn): CG with the rod two-level preconditioner of
// K_eff = c_M M + c_K K and the carrying predictor, against the direct solver with the
// constant-velocity predictor, on a curved tube whose base turns 60 deg in 0.2 s (12 steps). Both
// paths converge each sub-step to the same Newton tolerance, so their trajectories agree to what
// that tolerance leaves: the states differ by about K_eff^-1 (r_a - r_b) with ||r|| <= 1e-8 of
// the scale or a stalled floor below 1e-4 of it (options()); 1e-6 of the distal motion (tens of
// mm) bounds that with margin, and a preconditioner of the wrong operator, or a predictor that
// moved the wrong nodes, would change the Newton path (or fail) far above it. The carrying
// predictor exists to save Newton iterations: it must need fewer than constant velocity.
TEST(ShellDynamics, TwoLevelCgWithTheCarryingPredictorGivesTheDirectTrajectory) {
  auto curved = [] {
    mesh::TubeMeshSpec spec;
    spec.mid_radius = 1.22;
    spec.thickness = 0.22;
    spec.segments = {{SegmentKind::curved, 60.0, 93.0}};
    spec.n_circ = 8;
    spec.n_axial = {24};
    Model m;
    m.mesh = mesh::build_tube_mesh(spec);
    m.x = m.mesh.x;
    m.d = m.mesh.director;
    m.a = m.mesh.thickness;
    m.conn = m.mesh.connectivity;
    m.shell = std::make_unique<ShellSystem>(m.x, m.d, m.a, m.conn, mitc4::Material{kE, 0.3});
    return m;
  };
  const double rate = (pi / 3) / 0.2;
  auto turn = [rate](double t) {
    RigidMotion r;
    r.rotation = Eigen::AngleAxisd(rate * t, Vec3::UnitZ()).matrix();
    return r;
  };
  Model a = curved(), b = curved();
  ShellDynamics sa(*a.shell, a.mass(MassKind::lumped)), sb(*b.shell, b.mass(MassKind::lumped));
  sa.prescribe(a.mesh.node_sets.at("base"), turn);
  sb.prescribe(b.mesh.node_sets.at("base"), turn);
  RodCoarseOptions rod;
  rod.layout = tube_rings(b.mesh);
  sb.enable_two_level(rod);
  sb.predict_by_carrying(true);
  dyn::DynamicOptions oa = options(0.2 / 12), ob = oa;
  ob.linear_solver = dyn::LinearSolver::cg_two_level;
  ob.predictor = dyn::Predictor::system;
  dyn::TimeIntegrator ta(sa, dyn::make_scheme("bathe"), oa), tb(sb, dyn::make_scheme("bathe"), ob);
  ta.initialize(0.0, {});
  tb.initialize(0.0, {});
  const dyn::DynamicReport ra = ta.advance_to(0.2), rb = tb.advance_to(0.2);
  ASSERT_TRUE(ra.completed) << ra.message;
  ASSERT_TRUE(rb.completed) << rb.message;
  const std::size_t tip = std::size_t(a.mesh.node_sets.at("marker")[0]);
  const double motion = (a.shell->position(tip) - a.shell->reference_position(tip)).norm();
  double worst = 0.0;
  for (std::size_t n = 0; n < a.shell->nodes(); ++n)
    worst = std::max(worst, (a.shell->position(n) - b.shell->position(n)).norm());
  std::printf(
      "base turn 60 deg: distal marker moved %.2f mm; direct vs two-level + carry %.2e "
      "mm; Newton iterations %ld vs %ld, CG iterations %ld\n",
      motion, worst, ra.newton_iterations, rb.newton_iterations, rb.linear_iterations);
  EXPECT_GT(motion, 10.0);
  EXPECT_LE(worst, 1e-6 * motion);
  EXPECT_LT(rb.newton_iterations, ra.newton_iterations);
  EXPECT_GT(rb.linear_iterations, 0);
}

}  // namespace
}  // namespace ctrfe::kernels
