// SPDX-License-Identifier: MIT
#pragma once
/// @file tube_pair_system.hpp
/// Two nested shell tubes (an outer and an inner kernels::ShellSystem) coupled by frictionless
/// normal contact as one nonlinear system (docs/contact.md, "Statics: Newton with contact").
///
/// DOFs. The two systems' DOFs concatenated, outer first: global DOF = 5 a + d for outer node a,
/// inner_offset() + 5 b + d for inner node b (d = u_x, u_y, u_z, alpha, beta).
///
/// Contact (role 0: the inner tube's outside surface, offset +t/2 along the director, is the
/// contactor; the outer tube's bore, offset -t/2, the target; with TubePairOptions::symmetric also
/// role 1, the bore's nodes against the inner tube's outside faces). Per contactor node i with a
/// contact point (NodeContact::found(): inside a face or on an interior edge/corner) the gap g_i
/// and its gradient G_i = dg_i/du, a row over the DOFs of the contactor node and of the face's
/// nodes, *including the rotation DOFs*: with y = x + sigma (t/2) V and dV = -V2 d alpha + V1 d
/// beta (kernels/shell/mitc4.hpp),
///   dg/du_b = c_b n,  dg/dalpha_b = -c_b (sigma_b t_b / 2) n . V2_b,
///   dg/dbeta_b = c_b (sigma_b t_b / 2) n . V1_b,
/// c = 1 for the contactor, -N_a(xi*) for face node a (narrow_phase.hpp, GapGradient). Fixed DOFs
/// get 0 in G.
///
/// Multipliers: Bathe & Bouzinov's constraint function method with the multipliers condensed.
/// Every contactor node carries a multiplier lambda_i >= 0; the Newton system
///   [K      -G^T    ] [du     ]   [-r]       r = f_int - f_ext - sum_i lambda_i G_i^T,
///   [w_g G  w_lambda] [dlambda] = [-w]
/// is condensed by eliminating each dlambda_i through its own linearised constraint equation,
/// dlambda_i = -(w_i + w_g,i G_i du) / w_lambda,i:
///   (K + sum_i k_i G_i^T G_i) du = -r - sum_i (w_i / w_lambda,i) G_i^T,  k_i = w_g / w_lambda > 0.
/// MultiplierUpdate::local (default): after each step lambda_i is re-solved locally from
/// w(g_i, lambda_i) = 0, lambda_i = eps_N / g_i (solve_multiplier), so w_i = 0 and
/// k_i = lambda_i / g_i = eps_N / g_i^2; the solver keeps g_i > 0 (fraction to the boundary).
/// MultiplierUpdate::condensed: lambda_i + dlambda_i (predicted_multiplier, clipped at 0), iterates
/// may penetrate. Either way, at convergence r = 0 and g_i lambda_i = eps_N with g_i > 0. A node
/// that gains a contact point starts at eps_N / g (sqrt(eps_N) if already penetrating); one that
/// loses it drops to lambda = 0.
///
/// Offset surfaces: the contact is taken on the offset surfaces y = x +- (t/2) V, the director's
/// rotation included in G (above); within an iteration nothing is frozen.
///
/// Tangent. Block diagonal of the two shells' assembled (masked) K plus sum_i k_i G_i^T G_i. Left
/// out: the geometric term -lambda_i dG_i/du (the variation of the normal n and of the projection's
/// weights N_a(xi*)); it is O(lambda / R) against the retained O(lambda / g) (R the bore radius,
/// g the gap), so Newton converges linearly with a small rate, to the same answer (the residual is
/// exact).
///
/// Contact search at every evaluate(): the contact surfaces are rebuilt from the shells' current
/// positions and directors, the FCL broad phase refitted, the narrow phase run over its candidates.

#include <Eigen/Sparse>
#include <array>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "contact/broad_phase.hpp"
#include "contact/contact_laws.hpp"
#include "contact/contact_point.hpp"
#include "contact/contact_rows.hpp"
#include "contact/contact_surface.hpp"
#include "contact/narrow_phase.hpp"
#include "core/mesh/tube_mesh.hpp"
#include "kernels/shell/shell_system.hpp"

namespace ctrfe::contact {

/// How the multipliers follow the state.
enum class MultiplierUpdate {
  /// lambda_i = eps_N / g_i, the local solution of w(g_i, lambda_i) = 0, at every
  /// update_contacts (where g_i > 0; a penetrating node keeps its condensed update): w_i = 0
  /// throughout, r and K + k_c G^T G are those of the barrier potential -eps_N sum log g_i, and
  /// the static solver's fraction-to-the-boundary step keeps every g_i > 0. The default.
  local,
  /// lambda_i an independent unknown updated by the condensed linearisation after each solve
  /// (Bathe & Bouzinov): iterates may penetrate. In the verification problem the first Newton
  /// step, taken at the open gaps' tiny k_c, penetrates by more than the clearance and the
  /// iteration then cycles between faces; kept for comparison.
  condensed
};

/// The normal contact law of each contactor node (docs/contact.md, "Solvers: condensed, saddle
/// point, penalty").
enum class ContactLaw {
  /// Bathe-Bouzinov's w(g, lambda) = 0 (eps_N): the default.
  constraint_function,
  /// Penalty, lambda = k_p <-g> (contact_laws.hpp, penalty): written as the "constraint"
  /// w = lambda - k_p <-g>, w_g = k_p where g < 0 (else 0), w_lambda = 1, so that the condensed
  /// tangent is K + k_p G^T G over the penetrating nodes and the same code paths (residual,
  /// condensed and saddle-point forms, multiplier update) serve both laws. With
  /// MultiplierUpdate::local lambda = k_p <-g> at every update_contacts (w = 0). Iterates and the
  /// solution penetrate (by ~ lambda / k_p).
  penalty
};

struct TubePairOptions {
  double eps_N = 1e-5;  ///< constraint function regularisation [N mm], > 0
  MultiplierUpdate multipliers = MultiplierUpdate::local;
  /// Broad phase: search radius (a node is watched within r_s of a face's box) and face margin.
  BroadPhaseOptions broad{.search_radius = 0.1, .face_margin = 0.01};
  ProjectionOptions projection;
  ContactLaw law = ContactLaw::constraint_function;
  double penalty_stiffness = 1e4;  ///< k_p [N/mm] (law = penalty), > 0
  /// Also the swapped role: the outer tube's bore nodes against the inner tube's outside faces
  /// (a second broad phase and a second set of contact points after the first), so that
  /// neither surface's nodes pass through the other's faces (two-pass node-to-surface).
  bool symmetric = false;
  /// The normal's variation in the tangent: -lambda_i d2g_i/du2 per contact point (the gap's
  /// Hessian through the projection, narrow_phase.hpp gap_second_variation, and the directors'
  /// second variation: d2V/dalpha2 = d2V/dbeta2 = -V), so that Newton converges quadratically;
  /// for `inside` projections (edge and corner points keep the first-order tangent). The tangent
  /// may then be indefinite (the direct solvers fall back to LU).
  bool geometric_stiffness = false;
};

/// A summary of the contact state.
struct ContactSummary {
  int contactor_nodes = 0;  ///< inner-tube nodes
  int found = 0;            ///< with a contact point (a multiplier)
  int active = 0;           ///< found and lambda > threshold
  double min_gap = 0.0;     ///< over the found nodes [mm] (+inf: none)
  double max_lambda = 0.0;  ///< [N]
  double total_lambda = 0.0;
  double max_constraint = 0.0;   ///< max |w_i| over the found nodes
  double max_penetration = 0.0;  ///< max(0, -min gap) over the found nodes [mm]
  /// Contactor nodes with candidate faces but no contact point (ContactPoint::candidates).
  int unprojected = 0;
  /// Contact-point indices (-1: none): the first unprojected node, the largest |w|, the least gap.
  int first_unprojected = -1, worst_constraint = -1, closest = -1;
};

/// "inner node 12 (face 40, gap 1.2e-05 mm, lambda 0.31 N, w 0, inside)": a contact point for a
/// diagnosis.
std::string describe(const ContactPoint& p);

namespace detail {

/// The workspace of TubePairSystem's column-by-column assembly (assemble(), assemble_shells(),
/// contact_tangent()), kept between calls: per DOF the found contact points whose G row has a
/// nonzero entry there (CSR by DOF, in contact-point order), a dense column accumulator with its
/// column stamps (sized dofs()), and the current column's new row indices.
struct ContactAssembly {
  std::vector<int> start;                // dofs() + 1
  std::vector<std::array<int, 2>> hits;  // (contact point index, entry of its G row)
  std::vector<double> column;
  std::vector<int> stamp;  // the last column that wrote the row's accumulator
  std::vector<int> rows;
};

}  // namespace detail

class TubePairSystem {
 public:
  using Vector = kernels::ShellSystem::Vector;

  /// The systems and meshes must outlive this object; each mesh is its system's (same nodes,
  /// connectivity and thickness). Supports (fix) are read from the systems when used.
  TubePairSystem(kernels::ShellSystem& outer, const mesh::ShellMesh& outer_mesh,
                 kernels::ShellSystem& inner, const mesh::ShellMesh& inner_mesh,
                 TubePairOptions options);
  ~TubePairSystem();
  TubePairSystem(const TubePairSystem&) = delete;
  TubePairSystem& operator=(const TubePairSystem&) = delete;

  std::size_t dofs() const { return outer_.dofs() + inner_.dofs(); }
  std::size_t inner_offset() const { return outer_.dofs(); }
  kernels::ShellSystem& outer() { return outer_; }
  kernels::ShellSystem& inner() { return inner_; }
  const kernels::ShellSystem& outer() const { return outer_; }
  const kernels::ShellSystem& inner() const { return inner_; }
  const TubePairOptions& options() const { return options_; }
  /// The two contact surfaces (at the last evaluate / update_contacts).
  const TubePairSurfaces& surfaces() const { return *surfaces_; }
  bool is_fixed(std::size_t dof) const;

  /// Evaluates both shells (with their tangents if asked) and the contact state
  /// (update_contacts). Returns the total strain energy.
  double evaluate(bool with_tangent);
  /// Contact search and gap rows at the current state; initialises / drops multipliers of
  /// nodes that gain / lose a contact point; evaluates w at (g, lambda).
  void update_contacts();

  /// r = f_int - f_ext - f_c, fixed DOFs zeroed (after evaluate).
  void residual(const Vector& f_ext, const Vector& r) const;
  /// f_int of both shells, nothing masked (after evaluate).
  void internal_force(const Vector& f) const;
  /// f_c = sum_i lambda_i G_i^T with the state multipliers (after update_contacts).
  void contact_force(const Vector& f) const;
  /// f_c with each multiplier replaced by the local solution eps_N / g_i of w = 0 (0 where
  /// g_i <= 0): the fully condensed contact force as a function of the state alone. With
  /// ContactLaw::penalty the local solution is k_p <-g_i>.
  void local_contact_force(const Vector& f) const;
  /// Sets every found node's multiplier to its local solution eps_N / g (where g > 0; penalty:
  /// k_p <-g>) and re-evaluates w.
  void set_local_multipliers();
  /// Sets every found point's multiplier to lambda[p.index] (>= 0) and re-evaluates w there: a
  /// caller that iterates the multipliers itself (TubePairDynamics' primal-dual iteration).
  /// @throws std::invalid_argument if lambda does not have one entry per contact point
  void set_multipliers(const std::vector<double>& lambda);

  /// The masked tangent: block diagonal of the shells' K plus the contact term (after
  /// evaluate(true)).
  Eigen::SparseMatrix<double> assemble() const;
  /// The contact term sum_i k_i G_i^T G_i alone (dofs() x dofs()), with the geometric term if
  /// TubePairOptions::geometric_stiffness.
  Eigen::SparseMatrix<double> contact_tangent() const;
  /// The geometric term -sum_i lambda_i d2g_i/du2 (dofs() x dofs(); empty pattern when the
  /// option is off), fixed DOFs' rows and columns 0.
  Eigen::SparseMatrix<double> geometric_tangent() const;
  /// d2g/du2 of contact point `index` over its row's DOFs (p.dof), count x count; 0 x 0 where
  /// not computed (option off, not found, or not an inside projection).
  const Eigen::MatrixXd& gap_hessian(std::size_t index) const { return hessian_[index]; }
  /// The condensed right-hand side b = -r - sum_i (w_i / w_lambda,i) G_i^T (fixed DOFs 0).
  void condensed_rhs(const Vector& r, const Vector& b) const;

  /// The saddle-point form (docs/contact.md, "Solvers: condensed, saddle point, penalty"). Unknowns
  /// x = (du, dlambda): du over dofs(), then one multiplier increment per found contact point,
  /// numbered in contact-point order (saddle_index). The Newton system
  ///   K du - G^T dlambda = -r,   w_g,i G_i du + w_lambda,i dlambda_i = -w_i,
  /// K the shells' masked tangent without the contact term, with each constraint row multiplied
  /// by -1 / w_g,i, is the symmetric indefinite
  ///   [K  -G^T] [du     ]   [-r     ]
  ///   [-G  -D ] [dlambda] = [w / w_g],   D = diag(w_lambda,i / w_g,i) > 0.
  /// A multiplier with w_g,i <= 1e-12 w_lambda,i (a penalty node that is open; a constraint node
  /// far open) is decoupled: dlambda_i = -w_i / w_lambda,i, written as the row -dlambda_i =
  /// w_i / w_lambda,i with its G^T column moved to the right-hand side (so the matrix stays
  /// symmetric). Eliminating dlambda from it gives the condensed system exactly.
  std::size_t multipliers() const { return multipliers_; }
  /// Row/column of the multiplier of contact point `index` (ContactPoint::index) in the saddle
  /// system (dofs() + this), -1 if it has no contact (after update_contacts).
  long saddle_index(std::size_t index) const { return saddle_index_[index]; }
  /// Whether contact point `node`'s multiplier is coupled (w_g > 1e-12 w_lambda; see above).
  bool saddle_coupled(const ContactPoint& p) const;
  /// The shells' masked tangent alone (block diagonal of the two K, no contact term).
  Eigen::SparseMatrix<double> assemble_shells() const;
  /// The symmetric saddle-point matrix above, (dofs() + multipliers())^2 (after evaluate(true)).
  Eigen::SparseMatrix<double> assemble_saddle() const;
  /// Its right-hand side [-r - sum_decoupled G_i^T w_i / w_lambda,i; w / w_g or w / w_lambda],
  /// fixed DOFs 0 (b of size dofs() + multipliers()).
  void saddle_rhs(const Vector& r, const Vector& b) const;
  /// Applies a saddle-point increment x = (du, dlambda) scaled by `step`: the shells by step du,
  /// lambda_i += step dlambda_i clipped at 0 (with MultiplierUpdate::local the next
  /// update_contacts replaces the multipliers by their local solution, as for update()).
  void update_saddle(const Vector& x, double step = 1.0);

  /// Applies the Newton increment scaled by `step`: both shells' update by step du (fixed DOFs
  /// ignored) and the multipliers' condensed update lambda_i += step dlambda_i,
  /// dlambda_i = -(w_i + w_g,i G_i du) / w_lambda,i, clipped at 0, with G_i and w_i of the last
  /// update_contacts.
  void update(const Vector& du, double step = 1.0);
  /// The condensed linearisation's multiplier increments for the correction du, per contact
  /// point: dlambda_i = -(w_i + w_g,i G_i du) / w_lambda,i (0 where not found), with G_i and w_i
  /// of the last update_contacts.
  void multiplier_increments(const Vector& du, std::vector<double>& dlambda) const;
  /// The largest step in (0, 1] such that no open contact (g_i > 0) closes by more than the
  /// fraction (1 - keep) of its gap in the linearisation: g_i + step G_i du >= keep g_i (the
  /// fraction-to-the-boundary rule of interior-point methods; keep in [0, 1)).
  double max_step(const Vector& du, double keep) const;

  struct State {
    kernels::ShellSystem::State outer, inner;
    std::vector<double> lambda;
    std::vector<char> had_contact;
    std::vector<ContactPoint> contacts;
    std::vector<Eigen::MatrixXd> hessian;
  };
  State save() const;
  void restore(const State& s);
  /// The multipliers and which points had a contact point at the last update_contacts (per
  /// contact point): with the shells' states, what a checkpoint keeps of the contact (the
  /// contact points themselves follow at the next evaluate).
  struct ContactHistory {
    std::vector<double> lambda;
    std::vector<char> had_contact;
  };
  ContactHistory contact_history() const { return {lambda_, had_contact_}; }
  /// @throws std::invalid_argument if the sizes are not one per contact point
  void set_contact_history(const ContactHistory& h);

  /// One per contactor node, valid after update_contacts: the inner tube's nodes (index = node),
  /// then, if symmetric, the outer tube's (index = inner nodes + node).
  const std::vector<ContactPoint>& contacts() const { return contacts_; }
  /// The found contact points' rows on the device (contact_rows.hpp), packed from contacts() when
  /// they changed (a contact search, new local multipliers, a restore).
  const ContactRows& rows() const;
  /// Summary; "active" counts found nodes with lambda > active_threshold [N].
  ContactSummary summary(double active_threshold) const;

 private:
  void refresh_surfaces();
  /// The contact law as a ConstraintFunction at (g, lambda): Bathe-Bouzinov's w, or the penalty's
  /// w = lambda - k_p <-g>.
  ConstraintFunction law_function(const ContactPoint& p) const;
  /// The law's local multiplier at gap g (eps_N / g, or k_p <-g>); invalid for the constraint
  /// function at g <= 0.
  MultiplierSolve local_multiplier(const ContactPoint& p) const;
  /// saddle_index_ and multipliers_ from contacts_.
  void number_multipliers();

  kernels::ShellSystem& outer_;
  kernels::ShellSystem& inner_;
  TubePairOptions options_;
  std::unique_ptr<TubePairSurfaces> surfaces_;
  std::unique_ptr<BroadPhase> broad_;          // inner nodes against bore faces
  std::unique_ptr<BroadPhase> broad_swapped_;  // symmetric: bore nodes against inner faces
  std::vector<double> lambda_;                 // per contact point (index)
  std::vector<double> dlambda_;                // update()'s multiplier increments (work)
  std::vector<char> had_contact_;  // per contact point: found at the last update_contacts
  std::vector<ContactPoint> contacts_;
  std::vector<Eigen::MatrixXd> hessian_;  // per contact point: d2g/du2 (geometric_stiffness)
  mutable ContactRows rows_;
  mutable bool rows_stale_ = true;
  std::vector<long>
      saddle_index_;  // per contact point: multiplier index in the saddle system, or -1
  std::size_t multipliers_ = 0;
  mutable std::vector<Eigen::Triplet<double>> triplets_;  // assemble_saddle()'s workspace
  mutable detail::ContactAssembly work_;  // assemble() / contact_tangent()'s workspace
};

}  // namespace ctrfe::contact
