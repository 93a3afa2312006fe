// SPDX-License-Identifier: MIT
#pragma once
/// @file shell_dynamics.hpp
/// A ShellSystem as the time integrators' dynamics::SecondOrderSystem (docs/dynamics.md, "Shell
/// dynamics"): stiffness and internal force from the shell, mass from ShellMass, an external load
/// and prescribed rigid motions of node sets as functions of time, snapshots through
/// ShellSystem::save / restore, and the transport of the rotational rates from the step-start
/// frame to the new one.
///
/// **Rates of the rotation DOFs.** Inside a step the integrator's increment du carries, at each
/// node, the rotation vector theta = alpha V1_n + beta V2_n of the step (in the tangent plane of
/// the step-start director V_n; the configuration is exp([theta]x) applied to the start frame,
/// ShellSystem::update), and its rates v = d theta / dt, a = d^2 theta / dt^2 are vectors of that
/// same plane. The next step measures its rotations from the new frame (V1, V2, V) = R (V1_n,
/// V2_n, V_n), R = exp([theta]x), so v and a must become the first and second derivatives, at 0,
/// of the new step's in-plane rotation vector psi (exp([psi]x) V = the director's path).
///
/// Exact relations (RotationTransport::tangent_map). The spatial angular velocity of R(theta(t))
/// is omega_s = T(theta) theta_dot, T the tangent of the exponential map (T(theta) = I + c1
/// [theta]x + c2 [theta]x^2, c1 = (1 - cos phi) / phi^2, c2 = (phi - sin phi) / phi^3, phi =
/// |theta|); its components in the new frame are those of omega_b = R^T omega_s = T(-theta)
/// theta_dot in the old one. psi_dot is the in-plane part of omega_s (the drilling part
/// omega_d = omega_s . V turns nothing), and differentiating once more,
///   psi_ddot = in-plane part of omega_s_dot + omega_d V x psi_dot
/// (from V_ddot = omega_s_dot x V + omega_s x (omega_s x V) = psi_ddot x V + psi_dot x (psi_dot
/// x V)). In the plane's components, with theta, v, a in-plane ([theta]x v is then along V_n,
/// i.e. pure drilling, and [theta]x^2 v = theta (theta.v) - phi^2 v is in-plane):
///   v' = v + c2 (theta (theta.v) - phi^2 v),
///   a' = a + c2 (theta (theta.a) - phi^2 a) + (c2' / phi)(theta.v)(theta (theta.v) - phi^2 v)
///        + c2 (theta |v|^2 - v (v.theta)) + omega_d (-v'_2, v'_1),
///   omega_d = -c1 (theta_1 v_2 - theta_2 v_1).
/// Everything beyond v' = v, a' = a is O(h^2) relative to the rates (theta = h v + O(h^2), so
/// theta x v and phi^2 v - theta (theta.v) are O(h^3)).
///
/// RotationTransport::frame is what "rotate omega = alpha_dot V1 + beta_dot V2 with the
/// director's rotation and project on the new frame" gives: R omega . (R V1_n) = omega . V1_n,
/// the components unchanged (identity). It treats theta_dot as the body angular velocity, which
/// it is only to O(phi^2) (T(-theta) = I - [theta]x / 2 + ...; the first-order term is pure
/// drilling for in-plane theta, theta_dot). Its velocity error per step is O(h^3): still a
/// second-order method, with a larger error constant when the rotation axis turns.
///
/// **Prescribed motion.** prescribe() fixes all 5 DOFs of a node set and places its nodes at
/// motion(t) relative to the reference in set_time (ShellSystem::move_node). Their inertia and
/// the inertial coupling to them are not in the integrator's vectors (core/dynamics; with the
/// lumped mass there is no such coupling).

#include <functional>
#include <memory>
#include <vector>

#include "core/dynamics/second_order_system.hpp"
#include "kernels/shell/rod_coarse_space.hpp"
#include "kernels/shell/shell_mass.hpp"
#include "kernels/shell/shell_system.hpp"

namespace ctrfe::kernels {

/// A rigid placement relative to the reference: x = R (X - centre) + centre + shift.
struct RigidMotion {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();
};

enum class RotationTransport {
  tangent_map,  ///< exact (see the file comment)
  frame,        ///< components unchanged: omega rotated with the director, projected
};
const char* to_string(RotationTransport t);

class ShellDynamics final : public dynamics::SecondOrderSystem {
 public:
  using Vector = dynamics::Vector;
  /// r(t) at the shell's current configuration (follower loads may read it); r arrives zeroed.
  using Load = std::function<void(double t, const ShellSystem& shell, const Vector& r)>;
  using Motion = std::function<RigidMotion(double t)>;

  /// The shell and the mass must describe the same mesh; the shell must outlive this object.
  /// @throws std::invalid_argument if the node counts differ
  ShellDynamics(ShellSystem& shell, ShellMass mass,
                RotationTransport transport = RotationTransport::tangent_map);

  /// r(t); none by default.
  void set_load(Load load) { load_ = std::move(load); }
  /// Fixes every DOF of `nodes` and moves them to motion(t) at each set_time.
  void prescribe(std::vector<int> nodes, Motion motion);
  /// Predicts each sub-step (dynamics::Predictor::system) by carrying the free nodes along the
  /// rigid increment of the first prescribed set's motion between the two stage times: exact
  /// for a body that turns with its support, as a free tube with its base turned does, where the
  /// integrator's constant-velocity guess in the DOFs strains the membrane by O((omega h)^2)
  /// and costs Newton several iterations per sub-step. Off by default.
  void predict_by_carrying(bool on) { carry_ = on; }
  /// Makes the rod two-level preconditioner (rod_coarse_space.hpp) of K_eff = c_M M + c_K K the
  /// system's effective_preconditioner, for dynamics::LinearSolver::cg_two_level: a tube's rod
  /// modes are as soft in a time step as in a static one while the step is long against their
  /// periods (c_M M adds little to them), and block-Jacobi alone needs thousands of CG iterations
  /// on them. Built at the first request, updated at the next ones.
  void enable_two_level(const RodCoarseOptions& options);

  ShellSystem& shell() { return shell_; }
  const ShellSystem& shell() const { return shell_; }
  const ShellMass& mass() const { return mass_; }
  RotationTransport rotation_transport() const { return transport_; }
  /// The last time set_time was called with.
  double time() const { return t_; }

  // dynamics::SecondOrderSystem
  std::size_t dofs() const override { return shell_.dofs(); }
  std::size_t block_size() const override { return 5; }
  bool is_fixed(std::size_t dof) const override { return shell_.is_fixed(dof); }
  std::unique_ptr<Snapshot> save() const override;
  void restore(const Snapshot& s) override;
  void update(const Vector& du) override { shell_.update(du); }
  void set_time(double t) override;
  bool predict(const Snapshot& start, double t_previous, const Vector& du_previous, double t,
               const Vector& du) override;
  void transport(const Vector& du_step, const Vector& v, const Vector& a) override;
  bool evaluate(bool with_tangent) override;
  void internal_force(const Vector& f) const override { shell_.internal_force(f); }
  void external_force(double t, const Vector& r) const override;
  double strain_energy() const override { return energy_; }
  bool constant_mass() const override { return mass_.constant(); }
  void apply(dynamics::Operator op, const Vector& x, const Vector& y) const override;
  dynamics::SparseMatrix assemble(dynamics::Operator op) const override;
  exec::View<double***> block_diagonal(dynamics::Operator op) const override;
  const solvers::LinearOperator* effective_preconditioner(double c_mass, double c_damping,
                                                          double c_stiffness) override;

 private:
  ShellSystem& shell_;
  ShellMass mass_;
  RotationTransport transport_;
  Load load_;
  struct Prescribed {
    std::vector<int> nodes;
    Motion motion;
  };
  std::vector<Prescribed> prescribed_;
  double t_ = 0.0;
  double energy_ = 0.0;
  bool carry_ = false;
  bool two_level_ = false;
  RodCoarseOptions two_level_options_;
  std::unique_ptr<RodTwoLevelPreconditioner> rod_;
  dynamics::SparseMatrix mass_matrix_;  // assembled once if the mass is constant
  dynamics::SparseMatrix shift_;        // c_M M of the last request
  // predict()'s copy of the step-start state (node, xyz), allocated at its first call.
  exec::View<double**> start_x_, start_v_, start_v1_, start_v2_;
};

/// The transport of one node's rotational rates (RotationTransport::tangent_map): theta, v, a
/// in-plane components in the step-start frame in, v and a in the new frame out. Exposed for
/// tests.
void transport_rotation_rates(const double theta[2], double v[2], double a[2]);

/// The DOF rates of a rigid rotation with angular velocity omega about `centre` plus a
/// translation velocity: u_dot = velocity + omega x (x - centre) and (alpha_dot, beta_dot) =
/// (omega . V1, omega . V2) at every node (the drilling part omega . V is not a DOF), at the
/// shell's current configuration.
void rigid_rates(const ShellSystem& shell, const Eigen::Vector3d& omega,
                 const Eigen::Vector3d& centre, const Eigen::Vector3d& velocity,
                 const ShellSystem::Vector& v);

}  // namespace ctrfe::kernels
