// SPDX-License-Identifier: MIT
#pragma once
/// @file static_solver.hpp
/// Geometrically nonlinear statics of a ShellSystem: Newton-Raphson with load stepping, an optional
/// backtracking line search on the residual norm, and automatic step cutting (a load step whose
/// Newton iteration fails is restored and retried at half the increment, up to max_cuts times;
/// the step grows back after easy steps). Linear solves: the sparse direct solver assembled from
/// the element tangents (CHOLMOD, LU where the tangent is not positive definite), or matrix-free
/// Krylov on the stored element tangents with a Jacobi, nodal block-Jacobi or rod two-level
/// preconditioner (rod_coarse_space.hpp; rebuilt at every Newton iteration).

#include <functional>
#include <string>
#include <vector>

#include "core/solvers/krylov.hpp"
#include "kernels/shell/rod_coarse_space.hpp"
#include "kernels/shell/shell_system.hpp"

namespace ctrfe::kernels {

enum class LinearSolverKind {
  direct,
  cg_block_jacobi,
  cg_jacobi,
  minres_block_jacobi,
  /// CG with the rod two-level preconditioner (StaticOptions::two_level; needs its layout).
  cg_two_level,
};

struct StaticOptions {
  int load_steps = 10;      ///< initial number of equal load increments
  double tolerance = 1e-8;  ///< on ||r|| / ||f_ext(1)|| (or absolute when f_ext = 0)
  int max_iterations = 25;  ///< Newton iterations per load step
  int max_cuts = 8;         ///< halvings of a failed load step in a row before giving up
  /// Backtracking on ||r|| (off by default: for thin shells a good Newton step first raises the
  /// residual through membrane forces, and a residual-norm search would reject it).
  bool line_search = false;
  LinearSolverKind linear_solver = LinearSolverKind::direct;
  /// Krylov stopping: Newton's quadratic convergence needs the linear residual well below the
  /// Newton tolerance.
  solvers::KrylovParameters krylov{.relative_tolerance = 1e-10, .max_iterations = 50000};
  /// cg_two_level: the tube's rings (layout = tube_rings(mesh), required), stations, smoother.
  /// The pattern is built at the first Newton iteration and refilled at each later one.
  RodCoarseOptions two_level;
};

struct StaticReport {
  bool converged = false;
  double load_factor = 0.0;  ///< reached
  int load_steps = 0;        ///< accepted
  int cuts = 0;              ///< step cuts taken
  long iterations = 0;       ///< Newton iterations, all steps
  std::vector<int> iterations_per_step;
  std::vector<double> last_residuals;   ///< relative residual history of the last step
  std::vector<long> linear_iterations;  ///< per Newton iteration (Krylov; 0 for direct)
  std::string message;                  ///< diagnosis when not converged
};

/// Solves f_int(u) = lambda f_ext for lambda from 0 to 1. `load(lambda, f)` fills the external
/// load vector; `prescribe(lambda)` may move supported nodes (called at each load level before
/// Newton; may be empty).
StaticReport solve_static(ShellSystem& system,
                          const std::function<void(double, const ShellSystem::Vector&)>& load,
                          const std::function<void(double)>& prescribe,
                          const StaticOptions& options);

}  // namespace ctrfe::kernels
