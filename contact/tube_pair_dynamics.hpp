// SPDX-License-Identifier: MIT
#pragma once
/// @file tube_pair_dynamics.hpp
/// Two nested shell tubes in contact as one dynamics::SecondOrderSystem (docs/contact.md,
/// "Dynamics: contact in the integrators"): the TubePairSystem's shells and contact, each tube's
/// mass, loads and prescribed motions from its kernels::ShellDynamics, and the dissipation of the
/// contact: the damping of the paper's eq. (14) and an optional regularised Coulomb friction.
///
/// **Forces.** The DOFs are the pair's (outer first). f(u) = f_int - f_c: the contact force
/// f_c = sum_i lambda_i G_i^T with the multipliers condensed locally (lambda_i = eps_N / g_i,
/// MultiplierUpdate::local; or the penalty's k_p <-g_i>) is a function of the configuration, so
/// it is part of the internal force and K = K_shells + sum_i k_i G_i^T G_i its tangent
/// (TubePairSystem::assemble; the normal's variation left out, as there).
///
/// **Feasibility.** Under the constraint function a gap g_i <= 0 has no multiplier: evaluate()
/// rejects such a configuration (rejection() names the node, its face and the gap) and
/// admissible_step() keeps every open gap at least keep_fraction of itself in the
/// linearisation (TubePairSystem::max_step), for each Newton correction and each sub-step's guess.
///
/// **Primal-dual iteration** (ContactIteration::primal_dual). Newton on the condensed barrier
/// converges slowly from the wall's side: an iterate that brings a node to a fraction f of the
/// gap its law wants raises eps_N / g and its stiffness by 1 / f and 1 / f^2, and each later
/// correction only doubles the gap (g' = 2 g - F g^2 / eps_N for r = eps_N / g - F), so a node
/// driven to 1e-9 of a 1e-5 mm gap needs a dozen iterations back, during which it dominates the
/// correction. Primal-dual interior-point methods keep the multipliers as iterates instead (see
/// Nocedal & Wright, Numerical Optimization, 2nd ed., ch. 19): the balance is that of the
/// condensed Newton system (f_c = sum_i lambda^_i G_i^T, lambda^ = lambda - w / w_lambda,
/// TubePairSystem's file comment), each correction moves the multipliers by the same fraction
/// of their linearised increment dlambda_i = -(w_i + w_g,i G_i du) / w_lambda,i
/// (follow_correction; clipped at 0, where the law reduces to the barrier's), and w(g_i,
/// lambda_i) = 0 holds only at convergence: constraint_residual() = ||sum_i (lambda^_i -
/// lambda_i) G_i^T|| joins Newton's measure. An overshoot then raises the force along the
/// constraint's tangent, not by 1 / f, and the next correction puts the gap back to eps_N /
/// lambda in one step, w being nearly linear in g there. Configurations with g_i <= 0 are
/// evaluated, not rejected (w is defined for every g); the admissible step still keeps the open
/// gaps in the linearisation. A point that gains a contact point starts at the pair's local
/// multiplier. A sub-step's guess (predict(), with dynamics::Predictor::system) moves the
/// multipliers by their rate over the last accepted step (extrapolate_multipliers), as the
/// constant-velocity guess moves the configuration: a gap of the guess is off by far more than
/// the barrier's 1e-5 mm, so the constraint's linearisation there says little of the force.
///
/// **Dissipation** (damping_force; has_damping() when any coefficient is > 0). Per contactor node
/// i with a contact point, the relative velocity of the contact point v = B_i u_dot
/// (ContactPoint::weight / arm_alpha / arm_beta: the contactor's offset point minus the target
/// face's) split along the normal n_i into v_N and v_T, and the resisting force on the contactor
///   F_i = A_i s(g_i) (c_N v_N + c_T v_T) + mu lambda_i v_T / sqrt(|v_T|^2 + eps_T^2),
/// the target face getting -F_i (distributed by B_i^T: d = sum_i B_i^T F_i). The first term is
/// eq. (14) between the nodes in contact, per unit area (c_N, c_T; A_i the contactor node's
/// tributary area) (contact_laws.hpp, contact_damping): s(g) = 1 for g <=
/// damping_distance, 0 beyond twice it, a C^1 cubic between (a node "in contact" is one within the
/// gaps the barrier keeps under load, eps_N / g ~ 1e-5 / 1e-3 N; the ramp keeps d continuous as
/// nodes come and go). The second is the regularised Coulomb law (regularized_friction) with the
/// node's normal force lambda_i. The damping tangent C = sum_i B_i^T (dF_i / dv) B_i at the
/// velocity of the last damping_force call: A s (c_N n n^T + c_T (I - n n^T)) + mu lambda (I / q -
/// v_T v_T^T / q^3) (I - n n^T). Left out of the tangents: F's change with the configuration
/// (through s(g), lambda, n and B). Regularised friction needs eps_T resolved by the step, like
/// every such law (tests/dynamics/test_friction_and_barrier.cpp: Newton cycles between the two
/// branches of a near-sign function when mu lambda / eps_T >> the step's inertia and stiffness).
///
/// **Prescribed DOFs.** Their velocities are not in the integrator's vectors (zero there), so a
/// contact point on a prescribed node sees its motion as zero in v: the damping and friction at
/// a clamped ring are those of a ring at rest.

#include <memory>
#include <string>
#include <vector>

#include "contact/tube_pair_system.hpp"
#include "core/dynamics/second_order_system.hpp"
#include "kernels/shell/shell_dynamics.hpp"

namespace ctrfe::contact {

/// What changed in the contact over one accepted step (TubePairDynamics::transport, which the
/// integrator calls once per accepted step): the record of the bad states a run must not pass in
/// silence.
struct ContactChanges {
  double time = 0.0;  ///< the step's end
  int gained = 0;     ///< contact points found now, not at the previous accepted state
  int lost = 0;       ///< found then, not now (the node moved out of reach, or off every face)
  /// Of the lost: the largest multiplier it carried at the previous accepted state [N], and its
  /// contact-point index (-1: none lost).
  double max_lost_lambda = 0.0;
  int max_lost_index = -1;
  /// Contactor nodes with candidate faces but no contact point now (projecting outside every
  /// face: off the target's free edge, or onto degenerate faces), and the first of them.
  int unprojected = 0;
  int first_unprojected = -1;
};

/// How Newton treats the contact multipliers (the file comment).
enum class ContactIteration {
  barrier,     ///< lambda_i = eps_N / g_i at every iterate (the condensed barrier)
  primal_dual  ///< lambda_i an iterate of its own, on the constraint's linearisation
};

struct ContactDissipationOptions {
  /// c_N, c_T: eq. (14)'s coefficients per unit contact area [N s / mm^3], >= 0; contactor
  /// node i gets C = c A_i, A_i its tributary area (ContactSurface::tributary_area), so that the
  /// damping a scene asks for means the same on every mesh and element.
  double damping_normal = 0.0;
  double damping_tangential = 0.0;
  double damping_distance = 2e-3;   ///< gap of full damping [mm] (none beyond twice it), > 0
  double friction = 0.0;            ///< mu, >= 0
  double friction_velocity = 1e-3;  ///< eps_T [mm/s], > 0
  /// admissible_step: the fraction of each open gap a step must keep, in [0, 1).
  double keep_fraction = 0.01;
  ContactIteration iteration = ContactIteration::barrier;
  /// primal_dual: each multiplier is kept within [eps_N / (kappa g), kappa eps_N / g] of the
  /// barrier's at its gap (the safeguard of Waechter & Biegler, Math. Program. 106 (2006)
  /// 25-57, eq. (16)), so that a gap closing at a small multiplier still meets a barrier and an
  /// overshoot's multiplier stays bounded; kappa >= 1 (1: the barrier's multipliers). Robot C
  /// cut to 60 mm, 0 -> 60 deg in 2 deg steps: kappa 1e4 42 steps, 4 cuts, 839 Newton
  /// iterations; 100: 263 iterations to 40 deg (1e4: cuts there); 10: 30 steps, no cut, 362; 3:
  /// 346 (docs/robots.md).
  double dual_band = 10.0;
  /// The contact normal's own variation in the stiffness: -lambda B_i^T sym(dn/dy) B_i per
  /// contact point (ContactPoint::normal_rate; the force lambda n turns with the normal field
  /// as the point slides: lambda / R across the bore's circle, positive, against the sliding),
  /// the condensed multiplier's lambda^ with the primal-dual iteration. In assemble(), apply()
  /// and block_diagonal() of the stiffness (on the host). Robot C cut to 60 mm, 0 -> 40 deg: 239
  /// Newton iterations with it, 228 without (docs/robots.md): off by default.
  bool normal_rate_stiffness = false;
  /// primal_dual: predict() moves the multipliers by their rate over the last accepted step
  /// (the file comment). Robot C cut to 60 mm, 0 -> 40 deg with Predictor::system: 151 Newton
  /// iterations with, 228 without.
  bool extrapolate_multipliers = true;
};

class TubePairDynamics final : public dynamics::SecondOrderSystem {
 public:
  using Vector = dynamics::Vector;

  /// `outer` and `inner` are the dynamics of pair.outer() and pair.inner() (the same shell
  /// objects); all three must outlive this object.
  /// @throws std::invalid_argument if they are not, if the pair's multipliers are not local, or
  ///         for an option out of its range (named)
  TubePairDynamics(TubePairSystem& pair, kernels::ShellDynamics& outer,
                   kernels::ShellDynamics& inner, ContactDissipationOptions options);

  TubePairSystem& pair() { return pair_; }
  const TubePairSystem& pair() const { return pair_; }
  const ContactDissipationOptions& options() const { return options_; }
  /// s(g): the share of eq. (14)'s damping at gap g.
  double damping_share(double gap) const;
  /// The last accepted step's contact changes (empty record before the first step).
  const ContactChanges& last_changes() const { return last_changes_; }
  /// Every accepted step's record that lost a contact point or has unprojected nodes, in order.
  const std::vector<ContactChanges>& contact_events() const { return events_; }
  /// What a checkpoint keeps of the contact at an accepted state: the pair's multipliers and
  /// contact history, and the primal-dual iteration's multipliers (so that a resumed run
  /// evaluates that state as the uninterrupted one did).
  struct ContactState {
    TubePairSystem::ContactHistory pair;
    std::vector<double> multiplier;
    std::vector<char> has_multiplier;
    /// The multipliers at the accepted state before (per contact point) and the two states'
    /// times: their rate, for the next guess (extrapolate_multipliers).
    std::vector<double> previous_lambda;
    double previous_time = 0.0, time = 0.0;
  };
  ContactState contact_state() const {
    return {pair_.contact_history(), multiplier_,           has_multiplier_,
            accepted_before_,        accepted_time_before_, accepted_time_};
  }
  /// Before the first evaluate of a resumed run, the shells' states restored.
  /// @throws std::invalid_argument if the sizes are not the pair's
  void set_contact_state(const ContactState& s);
  /// The barrier's stored energy -eps_N sum_i log(g_i / r_s) over the found nodes (r_s the
  /// search radius; 0 for the penalty law: (k_p / 2) sum <-g_i>^2), at the last evaluate.
  double contact_energy() const;

  // dynamics::SecondOrderSystem
  std::size_t dofs() const override { return pair_.dofs(); }
  std::size_t block_size() const override { return 5; }
  bool is_fixed(std::size_t dof) const override { return pair_.is_fixed(dof); }
  std::unique_ptr<Snapshot> save() const override;
  void restore(const Snapshot& s) override;
  void update(const Vector& du) override { pair_.update(du, 1.0); }
  /// The configuration start (+) du, the primal-dual multipliers' previous iterate kept.
  void set_increment(const Snapshot& start, const Vector& du) override;
  bool predict(const Snapshot& start, double t_previous, const Vector& du_previous, double t,
               const Vector& du) override;
  void set_time(double t) override;
  void transport(const Vector& du_step, const Vector& v, const Vector& a) override;
  bool evaluate(bool with_tangent) override;
  void internal_force(const Vector& f) const override;
  void external_force(double t, const Vector& r) const override;
  /// The shells' strain energy (the contact's: contact_energy()).
  double strain_energy() const override { return energy_; }
  std::string rejection() const override { return rejection_; }
  double admissible_step(const Vector& delta) const override;
  double constraint_residual() const override;
  void follow_correction(const Vector& delta, double fraction) override;
  bool has_damping() const override;
  bool constant_damping() const override { return false; }
  void damping_force(const Vector& v, const Vector& d) override;
  bool constant_mass() const override;
  void apply(dynamics::Operator op, const Vector& x, const Vector& y) const override;
  dynamics::SparseMatrix assemble(dynamics::Operator op) const override;
  exec::View<double***> block_diagonal(dynamics::Operator op) const override;

 private:
  /// -lambda sym(dn/dy) of a found contact point: the 3 x 3 of its normal-rate stiffness.
  Eigen::Matrix3d normal_rate_tangent(const ContactPoint& p) const;
  /// dF_i/dv of contact point p at the relative velocity v (see the file comment).
  Eigen::Matrix3d dissipation_tangent(const ContactPoint& p, const Eigen::Vector3d& v) const;
  /// The dissipation options as the contact rows' kernels take them.
  DissipationLaw law() const;
  void split(const Vector& x, const Vector& xo, const Vector& xi) const;
  void join(const Vector& xo, const Vector& xi, const Vector& x) const;

  TubePairSystem& pair_;
  kernels::ShellDynamics& outer_;
  kernels::ShellDynamics& inner_;
  ContactDissipationOptions options_;
  double energy_ = 0.0;
  std::string rejection_;
  // Found flags and multipliers of the last accepted state (the start of the next step's record).
  std::vector<char> accepted_found_;
  std::vector<double> accepted_lambda_;
  ContactChanges last_changes_;
  // Where each contact point stood at the last configuration evaluate() admitted: what a
  // rejection's message reports of it (a face switch or a gap already near 0). Only these
  // fields, not whole ContactPoints (a kilobyte each), are copied on every evaluate.
  struct AdmittedContact {
    bool found = false;
    int face = -1;
    ProjectionStatus status = ProjectionStatus::not_converged;
    double gap = 0.0, lambda = 0.0;
  };
  std::vector<AdmittedContact> last_admitted_;
  std::vector<ContactChanges> events_;
  // The primal-dual iteration's multipliers per contact point (has_multiplier_: it had one at
  // the last evaluate), and the correction being followed: the multipliers at its base (the
  // last admitted evaluate) and their linearised increments.
  std::vector<double> multiplier_;
  std::vector<char> has_multiplier_;
  std::vector<double> base_lambda_, step_lambda_;
  bool base_current_ = false;  // the pair's contact points are the next correction's base
  // The multipliers of the last two accepted states (accepted_lambda_ the last's) and their
  // times, and a sub-step guess's extrapolated multipliers waiting for follow_correction.
  std::vector<double> accepted_before_, guess_lambda_;
  double accepted_time_before_ = 0.0, accepted_time_ = 0.0;
  bool guess_pending_ = false;
  /// Hands the iterate's multipliers to the pair at the configuration just evaluated.
  void place_multipliers();
  bool primal_dual() const { return options_.iteration == ContactIteration::primal_dual; }
  void accept_contacts();
  Vector v_last_;  // the velocity of the last damping_force call
  // Work vectors of the two tubes' sizes (split / join).
  mutable Vector xo_, xi_, yo_, yi_;
  mutable Vector mismatch_;  // constraint_residual's force
};

}  // namespace ctrfe::contact
