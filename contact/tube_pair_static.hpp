// SPDX-License-Identifier: MIT
#pragma once
/// @file tube_pair_static.hpp
/// Statics of two tubes in contact (TubePairSystem): Newton-Raphson with load stepping and step
/// cutting, the condensed constraint-function tangent factorised by the sparse direct solver
/// (CHOLMOD; LU where the tangent is not positive definite). A load parameter mu runs from 0 to 1;
/// at each level `prescribe(mu)` may move supports and `load(mu, f)` fills the external load of
/// both tubes (outer DOFs first). A step converges when
///   ||r|| / force_scale <= tolerance  and  max_i |w_i| <= constraint_tolerance,
/// r the residual with the contact forces, w_i the constraint function of each contact node. A
/// failed step is restored (shells and multipliers) and retried at half the increment; the
/// increment grows back after easy steps. Each Newton step is limited so that no open gap closes
/// by more than (1 - keep_fraction) of itself (linearised), then halved while the new state
/// penetrates: with the local multipliers (the default) every iterate keeps g > 0, so a node's
/// barrier stiffness eps_N / g^2 grows as its gap closes (most iterations of a load step go to
/// closing the clearance). The geometric contact term is not in the tangent
/// (tube_pair_system.hpp): the final convergence is fast but not exactly quadratic.
///
/// Linear solvers (TubePairLinearSolver; docs/contact.md, "Solvers: condensed, saddle point,
/// penalty"): the condensed tangent K + sum_i k_i G_i^T G_i by the direct solver (default) or by
/// CG with 5 x 5 nodal block Jacobi (on the assembled tangent wrapped as a CsrOperator), or the
/// symmetric saddle-point system of TubePairSystem::assemble_saddle by LU or by MINRES with a
/// block-diagonal preconditioner. The Newton loop is the same for all four; with the local
/// multipliers the saddle-point du equals the condensed one in exact arithmetic (elimination),
/// and the solved dlambda is overwritten by the local solution at the next update_contacts.
///
/// Penalty law (TubePairOptions::law = penalty): the fraction-to-the-boundary rule and the
/// backtracking on penetration are off (the penalty solution penetrates); instead each step is
/// limited so that no open node (g > 0) goes deeper than penalty_step_limit in the linearisation
/// (without it, the first step, taken with no contact stiffness at open nodes, passes the inner
/// tube through the wall and out of the broad phase's search radius).

#include <functional>
#include <string>
#include <vector>

#include "contact/tube_pair_system.hpp"
#include "core/solvers/krylov.hpp"

namespace ctrfe::contact {

/// The linear solver of each Newton iteration.
enum class TubePairLinearSolver {
  /// Condensed tangent, CHOLMOD (LU where not positive definite). The default.
  direct,
  /// Condensed tangent, CG with 5 x 5 nodal block Jacobi (Cholesky of each node's block of the
  /// combined tangent, contact terms included).
  cg_block_jacobi,
  /// Symmetric saddle-point system, SparseLU (the reference for saddle_minres).
  saddle_direct,
  /// Symmetric saddle-point system, MINRES with the block-diagonal preconditioner
  /// diag(nodal blocks of K^{-1}, multiplier scaling; SaddlePreconditioner).
  saddle_minres
};

/// The multiplier rows' part of saddle_minres' preconditioner (SPD either way).
enum class SaddlePreconditioner {
  /// 1 / |A_jj| = w_g / w_lambda: the multiplier block's own diagonal. Where a contact is
  /// closed (w_lambda / w_g ~ eps_N / lambda^2, 1e-7 here) this is far from the Schur complement
  /// G K^{-1} G^T + D that MINRES needs scaled.
  diagonal,
  /// 1 / (D_jj + sum_b g_b^T B_b^{-1} g_b): the diagonal of the Schur complement with K replaced
  /// by its nodal blocks B_b (g_b the row's entries at node b), the usual block-diagonal
  /// saddle-point preconditioner (Murphy, Golub & Wathen 2000 with approximate blocks). Default.
  schur_diagonal
};

/// One load step of solve_tube_pair_static, as on_step reports it.
struct TubePairStaticStep {
  double load_factor = 0.0;  ///< the step's target mu
  bool accepted = false;
  int iterations = 0;     ///< Newton iterations of this try
  int cuts = 0;           ///< cuts so far, all steps
  double residual = 0.0;  ///< ||r|| / force_scale at the try's last iterate
  int active = 0;         ///< contact points with lambda > active_threshold
  double seconds = 0.0;   ///< since the solve began
};

struct TubePairStaticOptions {
  int load_steps = 4;       ///< initial number of equal increments of mu
  double tolerance = 1e-8;  ///< on ||r|| / force_scale
  /// On max |w_i| (the units of g [mm] and lambda [N] alike: w ~ g - eps_N / lambda in contact).
  double constraint_tolerance = 1e-10;
  /// > 0: the force scale; otherwise max(||f_ext(0)||, ||f_ext(1)||), or 1 (absolute) if both
  /// vanish.
  double force_scale = 0.0;
  int max_iterations = 60;   ///< Newton iterations per step
  int max_cuts = 8;          ///< halvings of a failed step in a row before giving up
  int grow_iterations = 30;  ///< a step taking at most this many iterations doubles the next one
  double active_threshold = 0.0;  ///< summary: a found node is active when lambda > this [N]
  /// Step limit (TubePairSystem::max_step): an open gap may close to no less than keep times
  /// itself per Newton iteration (linearised); then the step is halved (up to max_backtracks)
  /// while the new state has a penetration (min gap <= 0) and the old one had none. Negative:
  /// full Newton steps.
  double keep_fraction = 0.01;
  int max_backtracks = 10;
  TubePairLinearSolver linear_solver = TubePairLinearSolver::direct;
  /// cg_block_jacobi and saddle_minres: stopping test ||b - A x|| <= relative_tolerance ||b||;
  /// a solve that does not converge fails the Newton step (which is then cut).
  solvers::KrylovParameters krylov{.relative_tolerance = 1e-10, .max_iterations = 50000};
  SaddlePreconditioner saddle_preconditioner = SaddlePreconditioner::schur_diagonal;
  /// Penalty law only: an open node may go at most this deep per Newton step (linearised) [mm].
  double penalty_step_limit = 0.01;
  /// Called after every load step tried (accepted or cut), for progress reports.
  std::function<void(const TubePairStaticStep&)> on_step;
};

struct TubePairStaticReport {
  bool converged = false;
  double load_factor = 0.0;  ///< mu reached
  int load_steps = 0;        ///< accepted steps
  int cuts = 0;
  long iterations = 0;  ///< Newton iterations, all tries
  std::vector<int> iterations_per_step;
  std::vector<double> last_residuals;    ///< ||r|| / force_scale, the last step's iterations
  std::vector<double> last_constraints;  ///< max |w|, the last step's iterations
  ContactSummary contact;                ///< at the end
  double force_scale = 0.0;
  double min_step = 1.0;       ///< smallest Newton step factor taken (step limit and backtracking)
  std::string message;         ///< diagnosis when not converged
  int linear_solves = 0;       ///< all tries
  long krylov_iterations = 0;  ///< summed over the linear solves (Krylov solvers only)
  long max_krylov_iterations = 0;  ///< of one solve
  double linear_seconds = 0.0;     ///< wall time in assembly + preconditioner + linear solve
};

TubePairStaticReport solve_tube_pair_static(
    TubePairSystem& system, const std::function<void(double, const TubePairSystem::Vector&)>& load,
    const std::function<void(double)>& prescribe, const TubePairStaticOptions& options);

}  // namespace ctrfe::contact
