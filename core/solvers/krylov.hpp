// SPDX-License-Identifier: MIT
#pragma once
/// @file krylov.hpp
/// Krylov solvers for A x = b with a matrix-free operator A and a preconditioner M ~ A^{-1}, both
/// LinearOperators:
///
/// | solver   | A                         | M                   | minimises / reference          |
/// |----------|---------------------------|---------------------|--------------------------------|
/// | Cg       | symmetric positive def.   | SPD                 | ||e||_A; Hestenes-Stiefel 1952 |
/// | Minres   | symmetric, maybe indefin. | SPD                 | ||r||_{M^{-1}}; Paige-Saunders |
/// | Gmres    | any non-singular          | any (right-precond.)| ||r||_2 per cycle; Saad-Schultz|
///
/// All three stop when ||r_k||_2 <= max(relative_tolerance * ||b||_2, absolute_tolerance), with
/// r_k = b - A x_k the unpreconditioned residual in the 2-norm for every solver, so that a
/// tolerance means the same thing whichever solver Newton picks. Which estimate of ||r_k|| each
/// uses (all equal to the true residual norm in exact arithmetic):
/// - Cg: the recursively updated residual r_{k+1} = r_k - alpha A p_k;
/// - Minres: a recursively updated residual vector (see krylov.cpp), not the M^{-1}-norm phibar;
/// - Gmres: |g_{j+1}| from the Givens-rotated least-squares problem, recomputed exactly as
///   ||b - A x|| at each restart.
/// In floating point a recursive residual can drift from b - A x_k by about eps ||A|| ||x|| k; the
/// tests check the true residual of the answers.
///
/// Numerical failure is returned in SolveResult (converged = false, reason), never thrown, so that
/// Newton can cut its step; misuse (sizes that do not match) throws std::invalid_argument.
///
/// Workspace: each solver object owns its vectors and reuses them while n (and, for Gmres, the
/// restart length) stays the same, so a Newton loop that calls solve() many times allocates once.
/// workspace_allocations() counts the (re)allocations. A solver object is not thread-safe; use one
/// per thread.
///
/// Execution: the vector kernels (blas:: below) and hence the solvers are templated on the
/// execution space. Reductions are deterministic for a given thread count (parallel.hpp), so a
/// solve is bitwise reproducible on a given backend and thread count; across thread counts the
/// dot products round differently and answers agree to rounding (tests: 1e-12 relative).

#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "core/exec/execution_space.hpp"
#include "core/exec/parallel.hpp"
#include "core/exec/view.hpp"
#include "core/solvers/linear_operator.hpp"

namespace ctrfe::solvers {

/// BLAS-1 style vector kernels on Views, one labelled dispatch each ("krylov::dot", ...; labels
/// are kept under 16 characters so that the std::string a dispatch takes fits the small-string
/// buffer and no call allocates). Sizes are the caller's responsibility (the solvers check once
/// per solve, not per kernel).
namespace blas {

/// x . y (n + n reads).
template <class ExecSpace = exec::DefaultExecutionSpace>
double dot(const Vector& x, const Vector& y) {
  double s = 0.0;
  exec::parallel_reduce(
      "krylov::dot", exec::RangePolicy<ExecSpace>(0, x.size()),
      CTRFE_LAMBDA(x, y)(std::size_t i, double& acc) { acc += x(i) * y(i); }, s);
  return s;
}

/// ||x||_2 = sqrt(x . x) (n reads). No scaling against overflow: solver vectors are O(1)-scaled
/// residuals far from 1e154.
template <class ExecSpace = exec::DefaultExecutionSpace>
double norm2(const Vector& x) {
  double s = 0.0;
  exec::parallel_reduce(
      "krylov::norm2", exec::RangePolicy<ExecSpace>(0, x.size()),
      CTRFE_LAMBDA(x)(std::size_t i, double& acc) { acc += x(i) * x(i); }, s);
  return std::sqrt(s);
}

/// y = y + a x (2n reads, n writes).
template <class ExecSpace = exec::DefaultExecutionSpace>
void axpy(double a, const Vector& x, const Vector& y) {
  exec::parallel_for(
      "krylov::axpy", exec::RangePolicy<ExecSpace>(0, x.size()),
      CTRFE_LAMBDA(a, x, y)(std::size_t i) { y(i) += a * x(i); });
}

/// CG's step in one pass: x = x + alpha p, r = r - alpha q, and returns ||r||_2 of the new r
/// (4n reads, 2n writes). The same values, bit for bit, as axpy, axpy and norm2 in turn.
template <class ExecSpace = exec::DefaultExecutionSpace>
double advance(double alpha, const Vector& p, const Vector& q, const Vector& x, const Vector& r) {
  double s = 0.0;
  exec::parallel_reduce(
      "krylov::advance", exec::RangePolicy<ExecSpace>(0, x.size()),
      CTRFE_LAMBDA(alpha, p, q, x, r)(std::size_t i, double& acc) {
        x(i) += alpha * p(i);
        r(i) += -alpha * q(i);
        acc += r(i) * r(i);
      },
      s);
  return std::sqrt(s);
}

/// y = a x + b y (2n reads, n writes).
template <class ExecSpace = exec::DefaultExecutionSpace>
void axpby(double a, const Vector& x, double b, const Vector& y) {
  exec::parallel_for(
      "krylov::axpby", exec::RangePolicy<ExecSpace>(0, x.size()),
      CTRFE_LAMBDA(a, x, b, y)(std::size_t i) { y(i) = a * x(i) + b * y(i); });
}

/// y = x (n reads, n writes).
template <class ExecSpace = exec::DefaultExecutionSpace>
void copy(const Vector& x, const Vector& y) {
  exec::parallel_for(
      "krylov::copy", exec::RangePolicy<ExecSpace>(0, x.size()),
      CTRFE_LAMBDA(x, y)(std::size_t i) { y(i) = x(i); });
}

/// y = a x (n reads, n writes; y may be x).
template <class ExecSpace = exec::DefaultExecutionSpace>
void scale(double a, const Vector& x, const Vector& y) {
  exec::parallel_for(
      "krylov::scale", exec::RangePolicy<ExecSpace>(0, x.size()),
      CTRFE_LAMBDA(a, x, y)(std::size_t i) { y(i) = a * x(i); });
}

/// x = a everywhere (n writes).
template <class ExecSpace = exec::DefaultExecutionSpace>
void fill(double a, const Vector& x) {
  exec::parallel_for(
      "krylov::fill", exec::RangePolicy<ExecSpace>(0, x.size()),
      CTRFE_LAMBDA(a, x)(std::size_t i) { x(i) = a; });
}

/// r = b - A x: one operator application, then n + n reads and n writes.
template <class ExecSpace = exec::DefaultExecutionSpace>
void residual(const LinearOperator& a, const Vector& b, const Vector& x, const Vector& r) {
  a.apply(x, r);  // r = A x
  exec::parallel_for(
      "krylov::resid", exec::RangePolicy<ExecSpace>(0, b.size()),
      CTRFE_LAMBDA(b, r)(std::size_t i) { r(i) = b(i) - r(i); });
}

}  // namespace blas

/// Stopping and bookkeeping parameters shared by the Krylov solvers (an aggregate: set the fields
/// you need, `KrylovParameters{.relative_tolerance = 1e-10}`).
struct KrylovParameters {
  /// Stop when ||r||_2 <= relative_tolerance * ||b||_2 (dimensionless). Default 1e-8: Newton's
  /// inexact linear solves need far less; tighten for reference solutions.
  double relative_tolerance = 1e-8;
  /// ... or when ||r||_2 <= absolute_tolerance, in the units of b (whichever is larger wins).
  /// Default 0: relative only.
  double absolute_tolerance = 0.0;
  /// Iterations (operator applications inside the loop) before giving up. Gmres counts inner
  /// iterations over all restart cycles.
  std::size_t max_iterations = 1000;
  /// Gmres only: the Krylov basis length m of GMRES(m); the workspace holds m + 2 vectors.
  std::size_t restart = 50;
  /// Append ||r_k|| for k = 0, 1, ... to SolveResult::residual_history.
  bool record_history = false;
};

/// What a solve did. `residual_norm` is the solver's estimate of ||b - A x||_2 at exit (see the
/// file comment for which estimate), `relative_residual` = residual_norm / ||b|| (0 if b = 0).
struct SolveResult {
  bool converged = false;
  std::size_t iterations = 0;
  double initial_residual_norm = 0.0;  ///< ||b - A x_0||_2
  double residual_norm = 0.0;          ///< ||r|| at exit
  double relative_residual = 0.0;      ///< residual_norm / ||b||_2
  /// ||r_k||, k = 0 .. iterations (iterations + 1 values) when record_history is set, else empty.
  std::vector<double> residual_history;
  /// Empty when converged; otherwise why not, with the iteration number, e.g. "maximum
  /// iterations (1000) reached ..." or "p.Ap = -3e-2 <= 0 at iteration 7: A is not positive
  /// definite".
  std::string reason;
};

/// Preconditioned conjugate gradients (Hestenes & Stiefel 1952), in the preconditioned form of
/// Saad, "Iterative Methods for Sparse Linear Systems", 2nd ed., SIAM 2003, chapter 9.
///
/// Requires A and M symmetric positive definite. Detects p.Ap <= 0 (A not SPD, e.g. the indefinite
/// systems contact multipliers produce: use Minres) and r.Mr <= 0 (M not SPD) and returns them as
/// failures with the iteration number instead of iterating on with a meaningless alpha.
///
/// Error bound (Saad ch. 6; Greenbaum, "Iterative Methods for Solving Linear Systems", SIAM
/// 1997, ch. 3): ||x - x_k||_A <= 2 ((sqrt(kappa) - 1) / (sqrt(kappa) + 1))^k
/// ||x - x_0||_A with kappa the condition number of M A; at most as many iterations as M A has
/// distinct eigenvalues (exact arithmetic).
///
/// Per iteration: 1 A apply, 1 M apply, 3 dot products, 3 vector updates in 4 dispatches of its
/// own ((p, A p); x, r and ||r|| in one pass; (r, z); p); workspace 4 vectors.
template <class ExecSpace = exec::DefaultExecutionSpace>
class Cg {
 public:
  Cg() = default;
  explicit Cg(const KrylovParameters& parameters) : parameters_(parameters) {}

  /// Solves A x = b with preconditioner M.
  /// @param[in]     a  SPD operator, size n
  /// @param[in]     m  SPD preconditioner z = M r, M ~ A^{-1}, size n
  /// @param[in]     b  right-hand side, n values
  /// @param[in,out] x  initial guess on entry, the iterate at exit (converged or not)
  /// @return convergence report; throws std::invalid_argument if the sizes do not match
  SolveResult solve(const LinearOperator& a, const LinearOperator& m, const Vector& b,
                    const Vector& x);
  /// Unpreconditioned (M = I; costs one extra vector copy per iteration, no operator call).
  SolveResult solve(const LinearOperator& a, const Vector& b, const Vector& x);

  KrylovParameters& parameters() { return parameters_; }
  const KrylovParameters& parameters() const { return parameters_; }
  /// Times the workspace was (re)allocated: 1 after the first solve, then unchanged while n is.
  std::size_t workspace_allocations() const { return workspace_allocations_; }

 private:
  void reserve(std::size_t n);

  KrylovParameters parameters_;
  Vector r_, z_, p_, q_;  // residual, preconditioned residual, search direction, A p
  std::size_t workspace_allocations_ = 0;
};

/// Single-reduction preconditioned CG (Chronopoulos & Gear, "s-step iterative methods for
/// symmetric linear systems", J. Comput. Appl. Math. 25(2), 1989; the preconditioned form of
/// Carson, Rozloznik, Strakos, Tichy & Tuma, "The numerical stability analysis of pipelined
/// conjugate gradient methods: historical context and methodology", SIAM J. Sci. Comput. 40(5),
/// 2018, Alg. "CGCG"): Cg's iterates in exact arithmetic, with A p kept by the recurrence
/// s = w + beta s (w = A u, u = M r) so that both inner products of a step, (r, u) and (w, u),
/// are taken together after M and A. One iteration is four dispatches with one-dispatch A and M:
/// the fused update (p, s, x, r and ||r||), M r, A u, and the two dots — 2 of its own against
/// Cg's 4, one fewer auxiliary recurrence than PipelinedCg.
///
/// Stability: the residual gap b - A x - r grows with the errors of the one extra recurrence
/// (s), which Carson et al. 2018 bound like Cg's with an extra amplification by the ratios
/// ||r_j|| / ||r_i||; in their experiments its attainable accuracy is close to Cg's, where
/// PipelinedCg's (three more recurrences) is orders of magnitude worse. The tests check the true
/// residual of its answers.
///
/// Requires A and M SPD; reports (p, A p) <= 0 and (r, M r) <= 0 as Cg does. Workspace 5 vectors.
template <class ExecSpace = exec::DefaultExecutionSpace>
class SingleReductionCg {
 public:
  SingleReductionCg() = default;
  explicit SingleReductionCg(const KrylovParameters& parameters) : parameters_(parameters) {}

  /// Solves A x = b with preconditioner M. Parameters and return as Cg::solve.
  SolveResult solve(const LinearOperator& a, const LinearOperator& m, const Vector& b,
                    const Vector& x);

  KrylovParameters& parameters() { return parameters_; }
  const KrylovParameters& parameters() const { return parameters_; }
  std::size_t workspace_allocations() const { return workspace_allocations_; }

 private:
  void reserve(std::size_t n);

  KrylovParameters parameters_;
  Vector r_, u_, w_, p_, s_;  // residual, u = M r, w = A u, direction p, s = A p
  std::size_t workspace_allocations_ = 0;
};

/// Pipelined preconditioned CG (Ghysels & Vanroose, "Hiding global synchronization latency in
/// the preconditioned Conjugate Gradient algorithm", Parallel Computing 40(7), 2014, Alg. 4):
/// the same Krylov iterates as Cg in exact arithmetic, rearranged so that one iteration is three
/// dispatches with one-dispatch A and M: M w, A m, and one fused pass that updates all eight
/// vectors and reduces (r, u), (w, u) and (r, r) together — Cg needs 4 of its own plus A and M.
/// It carries the auxiliary recurrences s = A p, q = M s, z = A q, u = M r and w = A u.
///
/// Stability: in floating point those extra recurrences let the recursive residual drift further
/// from b - A x than Cg's, so the attainable accuracy is lower (Cools, Yetkin, Agullo, Giraud,
/// Vanroose, SIAM J. Matrix Anal. Appl. 39(1), 2018: the gap grows with the iteration count and
/// the condition number; residual replacement restores it). For Newton's inexact solves
/// (relative tolerances 1e-6 .. 1e-8) it is harmless; for reference solutions use Cg. The tests
/// check the true residual of its answers.
///
/// Requires A and M SPD; reports (p, A p) <= 0 and (r, M r) <= 0 as Cg does. Workspace 9 vectors.
template <class ExecSpace = exec::DefaultExecutionSpace>
class PipelinedCg {
 public:
  PipelinedCg() = default;
  explicit PipelinedCg(const KrylovParameters& parameters) : parameters_(parameters) {}

  /// Solves A x = b with preconditioner M. Parameters and return as Cg::solve.
  SolveResult solve(const LinearOperator& a, const LinearOperator& m, const Vector& b,
                    const Vector& x);

  KrylovParameters& parameters() { return parameters_; }
  const KrylovParameters& parameters() const { return parameters_; }
  std::size_t workspace_allocations() const { return workspace_allocations_; }

 private:
  void reserve(std::size_t n);

  KrylovParameters parameters_;
  // r residual, u = M r, w = A u, m = M w, n = A m; p direction, s = A p, q = M s, z = A q.
  Vector r_, u_, w_, m_, n_, p_, s_, q_, z_;
  std::size_t workspace_allocations_ = 0;
};

/// MINRES (Paige & Saunders, SIAM J. Numer. Anal. 12(4), 1975) with an SPD preconditioner, in the
/// recurrences and variable names of Saunders' reference minres.m (which SciPy's minres also
/// follows); see S.-C. T. Choi, "Iterative methods for singular linear equations and
/// least-squares problems", PhD thesis, Stanford 2006, ch. 2, for the derivation.
///
/// For symmetric A, definite or not (saddle-point systems [K B^T; B 0] from contact multipliers).
/// M must be SPD: MINRES minimises ||r_k||_{M^{-1}} over x_0 + K_k(M A, M r_0), and r.Mr < 0 is
/// reported as a failure with the iteration number. The M^{-1}-norm is monotonically
/// non-increasing; with M = I it is the 2-norm (the stopping test's norm), otherwise the 2-norm
/// need not be monotone.
///
/// Per iteration: 1 A apply, 1 M apply, 3 dot products (incl. the residual norm), 6 vector
/// updates; workspace 8 vectors.
template <class ExecSpace = exec::DefaultExecutionSpace>
class Minres {
 public:
  Minres() = default;
  explicit Minres(const KrylovParameters& parameters) : parameters_(parameters) {}

  /// Solves A x = b, A symmetric, M SPD. Parameters and return as Cg::solve.
  SolveResult solve(const LinearOperator& a, const LinearOperator& m, const Vector& b,
                    const Vector& x);
  /// Unpreconditioned (M = I).
  SolveResult solve(const LinearOperator& a, const Vector& b, const Vector& x);

  KrylovParameters& parameters() { return parameters_; }
  const KrylovParameters& parameters() const { return parameters_; }
  std::size_t workspace_allocations() const { return workspace_allocations_; }

 private:
  void reserve(std::size_t n);

  KrylovParameters parameters_;
  // r: residual b - A x (updated by recurrence); r1, r2: the two latest unnormalised Lanczos
  // vectors beta_k u_k (unpreconditioned); y: M r2 then A v; v: preconditioned Lanczos vector;
  // w, w1, w2: the last three search directions of the x update.
  Vector r_, r1_, r2_, y_, v_, w_, w1_, w2_;
  std::size_t workspace_allocations_ = 0;
};

/// Restarted GMRES(m) (Saad & Schultz, SIAM J. Sci. Stat. Comput. 7(3), 1986) with modified
/// Gram-Schmidt Arnoldi and Givens rotations (Saad 2003, ch. 6), **right-preconditioned**
/// (Saad 2003, ch. 9): it solves A M u = b, x = M u, so the residual it
/// minimises and tests is the true residual b - A x, not M (b - A x). M must stay the same during a
/// solve (no flexible variant).
///
/// Full GMRES (restart >= iterations needed) minimises ||r_k||_2 over x_0 + K_k(A M, r_0): the
/// residuals are non-increasing and it needs at most as many iterations as the minimal polynomial
/// of A M has degree (A M diagonalisable with k distinct eigenvalues: <= k). Restarting bounds the
/// memory at m + 2 vectors but can slow or stall convergence on strongly non-normal A.
///
/// Per inner iteration j (0-based): 1 A apply, 1 M apply, j + 2 dot products, j + 2 vector
/// updates (Gram-Schmidt against j + 1 basis vectors, normalisation); per cycle one more M apply
/// and one A apply to form x and the restart residual.
template <class ExecSpace = exec::DefaultExecutionSpace>
class Gmres {
 public:
  Gmres() = default;
  explicit Gmres(const KrylovParameters& parameters) : parameters_(parameters) {}

  /// Solves A x = b with right preconditioner M. Parameters and return as Cg::solve;
  /// throws std::invalid_argument also when parameters().restart == 0.
  SolveResult solve(const LinearOperator& a, const LinearOperator& m, const Vector& b,
                    const Vector& x);
  /// Unpreconditioned (M = I).
  SolveResult solve(const LinearOperator& a, const Vector& b, const Vector& x);

  KrylovParameters& parameters() { return parameters_; }
  const KrylovParameters& parameters() const { return parameters_; }
  /// Times the workspace was (re)allocated: 1 after the first solve, then unchanged while n and
  /// the restart length are.
  std::size_t workspace_allocations() const { return workspace_allocations_; }

 private:
  void reserve(std::size_t n, std::size_t restart);

  KrylovParameters parameters_;
  std::vector<Vector> basis_;  // v_0 .. v_m: the Arnoldi basis (m + 1 vectors)
  Vector z_;                   // M v_j, then M (V y)
  std::vector<double> h_;      // Hessenberg matrix, (m + 1) x m, column-major, Givens-rotated
  std::vector<double> cs_, sn_, g_, y_;  // rotations, rotated rhs beta e_1, least-squares solution
  std::size_t restart_ = 0;
  std::size_t workspace_allocations_ = 0;
};

extern template class SingleReductionCg<exec::Serial>;
extern template class SingleReductionCg<exec::OpenMP>;
extern template class SingleReductionCg<exec::DefaultExecutionSpace>;
extern template class Cg<exec::Serial>;
extern template class Cg<exec::OpenMP>;
extern template class Cg<exec::DefaultExecutionSpace>;
extern template class PipelinedCg<exec::Serial>;
extern template class PipelinedCg<exec::OpenMP>;
extern template class PipelinedCg<exec::DefaultExecutionSpace>;
extern template class Minres<exec::Serial>;
extern template class Minres<exec::OpenMP>;
extern template class Minres<exec::DefaultExecutionSpace>;
extern template class Gmres<exec::Serial>;
extern template class Gmres<exec::OpenMP>;
extern template class Gmres<exec::DefaultExecutionSpace>;

}  // namespace ctrfe::solvers
