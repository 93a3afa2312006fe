// SPDX-License-Identifier: MIT
#pragma once
/// @file second_order_system.hpp
/// What the time integrators need from a structural model: the semi-discrete equations of motion
///
///     M a + C v + f(u) = r(t)                                     (paper eq. 10)
///
/// with M the mass, C an optional damping operator, f the internal force of the configuration u
/// and r the external load. DESIGN.md 6; docs/dynamics.md.
///
/// **Configurations are the system's, not the integrator's.** A shell's nodal directors live on
/// the unit sphere and its rotational DOFs are increments about the current director frame, so
/// "u_n + du" has no meaning outside the system. The integrator therefore never adds positions:
/// it keeps the increment du from the start of the current time step (a vector in the tangent
/// space of the step-start configuration, e.g. incremental rotation vectors for the rotational
/// DOFs) and asks the system to place itself at "start (+) du" through set_increment(). Velocities
/// and accelerations are vectors of that same tangent space; after a step is accepted the
/// integrator hands them to transport() so that the system can express them in the tangent space
/// of the new configuration (for a 5-DOF shell: the spatial angular velocity, projected onto the
/// rotated director frame). Translational DOFs need nothing of this: the defaults are exact for a
/// vector space.
///
/// **Dirichlet conditions** are a mask (is_fixed): the integrator keeps du, v and a zero at fixed
/// DOFs, zeroes their residual and gives K_eff their rows and columns of the identity, so the
/// system's operators need not be masked (masking them as well is harmless). Prescribed motion of
/// fixed DOFs is the system's business in set_time(); its inertia and the work of the support
/// reactions are not in the integrator's vectors.

#include <Eigen/SparseCore>
#include <cstddef>
#include <limits>
#include <memory>
#include <string>

#include "core/exec/view.hpp"
#include "core/solvers/linear_operator.hpp"

namespace ctrfe::dynamics {

using Vector = solvers::Vector;
using SparseMatrix = Eigen::SparseMatrix<double>;

/// Which of the three operators of the equations of motion.
enum class Operator {
  mass,       ///< M
  damping,    ///< C (the system's own; Rayleigh damping is composed by the integrator)
  stiffness,  ///< K(u) = df/du, the tangent at the last evaluate(true)
};

/// "mass", "damping", "stiffness".
const char* to_string(Operator op);

/// A semi-discrete second-order system M a + C v + f(u) = r(t).
///
/// Call order the integrator follows in each Newton iteration of a sub-step ending at time t:
/// set_increment(start, du), set_time(t), evaluate(with_tangent), then internal_force,
/// external_force(t), apply / assemble / block_diagonal (the tangent of that configuration).
class SecondOrderSystem {
 public:
  /// An opaque copy of the configuration (positions, director frames, history variables), for
  /// the integrator to measure increments from and to restore after a failed step.
  class Snapshot {
   public:
    virtual ~Snapshot() = default;
  };

  virtual ~SecondOrderSystem() = default;

  /// Number of DOFs n (the size of every vector exchanged).
  virtual std::size_t dofs() const = 0;
  /// DOFs per node, node-major (block size of the block-Jacobi preconditioner; a shell's 5).
  virtual std::size_t block_size() const { return 1; }
  /// A Dirichlet DOF: kept out of the unknowns (read once, when the integrator is built).
  virtual bool is_fixed(std::size_t /*dof*/) const { return false; }

  /// Copies the current configuration.
  virtual std::unique_ptr<Snapshot> save() const = 0;
  /// Puts back a configuration made by save() of this system.
  virtual void restore(const Snapshot& s) = 0;
  /// Moves the current configuration by du (finite rotations composed by the system).
  virtual void update(const Vector& du) = 0;
  /// Places the system at start (+) du, du measured from the configuration `start`. The default
  /// restores and updates, which is exact for a vector space and, for rotations, parametrises
  /// the step's rotation by one rotation vector (exp(du) applied to the start frame) rather
  /// than by the product of the Newton corrections, so that the kinematic formulas and the
  /// configuration agree.
  virtual void set_increment(const Snapshot& start, const Vector& du) {
    restore(start);
    update(du);
  }
  /// A guess of the increment at time t (from `start`) given the converged one at t_previous,
  /// for Predictor::system: where the system knows how its parts move, such as a free tube
  /// carried round by its turning base, which a constant-velocity guess in the DOFs gets wrong
  /// by O((omega h)^2 r) in position and so by large membrane forces. Returns false (the
  /// default) where it has none; du then keeps the integrator's constant-velocity guess it
  /// holds on entry. May leave the system in any configuration (set_increment follows).
  virtual bool predict(const Snapshot& /*start*/, double /*t_previous*/,
                       const Vector& /*du_previous*/, double /*t*/, const Vector& /*du*/) {
    return false;
  }
  /// The time of the configuration about to be evaluated: moves prescribed DOFs, updates
  /// time-dependent properties. Called after set_increment, before evaluate.
  virtual void set_time(double /*t*/) {}
  /// Re-expresses the rates v and a, computed in the tangent space of the step-start
  /// configuration, in that of the current one (the accepted step's end, reached by du_step).
  /// Identity by default (exact for translational DOFs).
  virtual void transport(const Vector& /*du_step*/, const Vector& /*v*/, const Vector& /*a*/) {}

  /// Evaluates the internal force (and, if asked, the tangent) at the current configuration.
  /// Returns false when the configuration is not admissible (an element turned inside out, a
  /// material point past failure): Newton then fails and the step is cut.
  virtual bool evaluate(bool with_tangent) = 0;
  /// f(u) of the last evaluate, all DOFs (reactions at fixed ones; the integrator masks them).
  virtual void internal_force(const Vector& f) const = 0;
  /// r(t), may depend on the current configuration (follower loads; their tangent is not asked).
  virtual void external_force(double t, const Vector& r) const = 0;
  /// Strain energy of the last evaluate; NaN where the system does not compute it.
  virtual double strain_energy() const { return std::numeric_limits<double>::quiet_NaN(); }
  /// Why the last evaluate returned false (the node, the quantity, its value), for the
  /// integrator's diagnosis; empty where the system says nothing.
  virtual std::string rejection() const { return {}; }
  /// The largest fraction in (0, 1] of the Newton correction delta that the system admits from
  /// the configuration of its last evaluate: a system with inequality constraints kept by a
  /// barrier (contact by the constraint function method, whose gaps must stay open) limits its
  /// iterates to the feasible side, as interior-point methods do. The integrator scales the
  /// correction by it, and halves the correction again (NewtonOptions::max_backtracks) where
  /// the next configuration is rejected all the same; a sub-step's predicted increment is
  /// scaled alike (delta: the guess minus the previous stage's increment, whose configuration
  /// the system evaluated last). 1 by default.
  virtual double admissible_step(const Vector& /*delta*/) const { return 1.0; }
  /// How far the system's own equations beside the balance are from holding at the last
  /// evaluate, as a force in the units of internal_force (2-norm over the DOFs): a system that
  /// iterates multipliers with the configuration (contact by a primal-dual iteration, whose
  /// multipliers and gaps satisfy their law only at convergence) reports the force by which the
  /// multipliers miss it. A sub-step has converged only when this is within Newton's tolerance
  /// too. 0 by default.
  virtual double constraint_residual() const { return 0.0; }
  /// Newton's iterate now holds `fraction` (in [0, 1]) of the correction delta from the
  /// configuration of the last evaluate the system admitted: after a correction's step, after
  /// a retreat from a rejected one (the same delta, a smaller fraction), and for a sub-step's
  /// guess (delta as for admissible_step). Called before the set_increment that places the
  /// iterate. A system with unknowns of its own beside the configuration (a primal-dual
  /// contact's multipliers) moves them along their own linearised correction by the same
  /// fraction. Nothing by default.
  virtual void follow_correction(const Vector& /*delta*/, double /*fraction*/) {}

  /// Whether the system has its own damping operator C (apply/assemble/block_diagonal of
  /// Operator::damping are called only then).
  virtual bool has_damping() const { return false; }
  /// Whether C is independent of the configuration and the velocity (then the integrator
  /// assembles it once; otherwise at every linear solve). Viscous dashpots: true; contact
  /// damping, which acts on the nodes in contact, and friction: false.
  virtual bool constant_damping() const { return true; }
  /// The system's own damping force d(u, v) at the current configuration and velocity v, for
  /// the residual M a + d + f = r (called only if has_damping()). The default C v is the linear
  /// viscous force; a system whose force is nonlinear in v (regularised Coulomb friction)
  /// overrides it, and its Operator::damping is then the tangent dd/dv at the configuration and
  /// the v of the last call (which the integrator makes just before asking for the tangent).
  virtual void damping_force(const Vector& v, const Vector& d) { apply(Operator::damping, v, d); }
  /// Whether M is independent of the configuration (then the integrator assembles it once).
  virtual bool constant_mass() const { return true; }
  /// y = op x (unmasked), at the current configuration; x and y distinct, n values each.
  virtual void apply(Operator op, const Vector& x, const Vector& y) const = 0;
  /// op assembled (unmasked), n x n, at the current configuration: for the direct solver.
  virtual SparseMatrix assemble(Operator op) const = 0;
  /// The (n / b, b, b) diagonal blocks of op, b = block_size(): for the Jacobi and block-Jacobi
  /// preconditioners. The default extracts them from assemble(op); a matrix-free system
  /// overrides it with an element loop.
  virtual exec::View<double***> block_diagonal(Operator op) const;
  /// A preconditioner of the system's own for K_eff = c_mass M + c_damping C + c_stiffness K at
  /// the current tangent (after evaluate(true)), masked like K_eff, for LinearSolver::
  /// cg_two_level (asked once per Newton iteration): one that knows the model's structure, such
  /// as a shell tube's rod modes (kernels/shell/rod_coarse_space.hpp). Owned by the system and
  /// valid until the next call; null (the default) where the system has none. May throw
  /// solvers::PreconditionerError.
  virtual const solvers::LinearOperator* effective_preconditioner(double /*c_mass*/,
                                                                  double /*c_damping*/,
                                                                  double /*c_stiffness*/) {
    return nullptr;
  }
};

}  // namespace ctrfe::dynamics
