// SPDX-License-Identifier: MIT
// Krylov solvers: CG, MINRES, GMRES(m). Each solver body reads as its algorithm, one maths
// comment per step; the vector kernels are the blas:: dispatches of krylov.hpp.
//
// Memory movement summary, per iteration, in passes over an n-vector (8n bytes each; "A" and "M"
// are one operator / preconditioner application, whose own traffic depends on the operator):
//
//   CG      A + M + 14 passes: p.q (2), x += alpha p (3), r -= alpha q (3), ||r|| (1), r.z (2),
//           p = z + beta p (3). With M = I the copy z = r adds 2.
//   MINRES  A + M + 23 passes: v = y / beta (2), y -= (beta/beta_old) r1 (3), v.y (2),
//           y -= (alpha/beta) r2 (3), r2.y (2), w = (v - eps w1 - delta w2) / gamma (4),
//           x += phi w (3), r = s^2 r - (phibar c / beta) r2 (3), ||r|| (1), and the View swaps
//           that rotate the Lanczos and direction vectors move no data.
//   GMRES   inner step j (0-based): A + M + 5 (j + 1) + 3 passes: j + 1 dots (2 each) and
//           axpys (3 each) of modified Gram-Schmidt, ||w|| (1), v_{j+1} = w / h (2).
//           Per restart cycle of k steps: V y (3k - 1), M, x += z (3), r = b - A x (A + 3),
//           ||r|| (1), v_0 = r / beta (2).
//
// Scalars: every dot product is one reduction (one synchronisation point); CG has 3 per
// iteration, MINRES 3, GMRES j + 2.
#include "core/solvers/krylov.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <utility>

#include "core/solvers/scientific.hpp"

namespace ctrfe::solvers {

namespace {

void check_sizes(const LinearOperator& a, const LinearOperator& m, const Vector& b, const Vector& x,
                 const char* who) {
  const std::size_t n = a.size();
  if (m.size() != n || b.size() != n || x.size() != n)
    throw std::invalid_argument(std::string(who) + ": sizes do not match: A " + std::to_string(n) +
                                ", M " + std::to_string(m.size()) + ", b " +
                                std::to_string(b.size()) + ", x " + std::to_string(x.size()));
  if (n > 0 && b.data() == x.data())
    throw std::invalid_argument(std::string(who) + ": b and x alias");
}

/// The stopping test and the bookkeeping of SolveResult, shared by the three solvers.
class Monitor {
 public:
  Monitor(const KrylovParameters& p, SolveResult& result, double b_norm)
      : p_(p),
        result_(result),
        b_norm_(b_norm),
        threshold_(std::max(p.relative_tolerance * b_norm, p.absolute_tolerance)) {}

  /// Records ||r_k|| after iteration k (k = 0: the initial residual). True when the solve ends
  /// here: converged, or the residual is no longer finite (reason set).
  bool record(std::size_t k, double r_norm) {
    result_.iterations = k;
    result_.residual_norm = r_norm;
    result_.relative_residual = r_norm / b_norm_;
    if (k == 0) result_.initial_residual_norm = r_norm;
    if (p_.record_history) result_.residual_history.push_back(r_norm);
    if (!std::isfinite(r_norm)) {
      result_.reason = "residual norm " + scientific(r_norm) + " at iteration " +
                       std::to_string(k) + ": NaN or Inf in the operator, the preconditioner or b";
      return true;
    }
    result_.converged = r_norm <= threshold_;
    return result_.converged;
  }
  /// Replaces the latest ||r_k|| (GMRES: the recomputed true residual at a restart).
  bool replace(double r_norm) {
    if (p_.record_history && !result_.residual_history.empty()) {
      result_.residual_history.pop_back();
    }
    return record(result_.iterations, r_norm);
  }
  bool out_of_iterations(std::size_t k) const { return k >= p_.max_iterations; }
  SolveResult& fail(std::string reason) {
    result_.converged = false;
    result_.reason = std::move(reason);
    return result_;
  }
  SolveResult& max_iterations_reached() {
    return fail("maximum iterations (" + std::to_string(p_.max_iterations) +
                ") reached; relative residual " + scientific(result_.relative_residual) +
                " > tolerance " + scientific(threshold_ / b_norm_));
  }

 private:
  const KrylovParameters& p_;
  SolveResult& result_;
  double b_norm_;
  double threshold_;
};

std::string non_finite(const char* what, double value, std::size_t k) {
  return std::string(what) + " = " + scientific(value) + " at iteration " + std::to_string(k) +
         ": NaN or Inf in the operator or the preconditioner";
}

/// Why CG (either form) cannot go on with (r, M r) = rho at iteration k; empty when it can.
std::string preconditioner_breakdown(double rho, std::size_t k) {
  if (!std::isfinite(rho)) return non_finite("r.Mr", rho, k);
  if (!(rho > 0.0))
    return "r.Mr = " + scientific(rho) + " <= 0 at iteration " + std::to_string(k) +
           ": the preconditioner is not positive definite";
  return {};
}

/// Why CG (either form) cannot go on with the curvature (p, A p) = p_ap at iteration k; empty when
/// it can.
std::string operator_breakdown(double p_ap, std::size_t k) {
  if (!std::isfinite(p_ap)) return non_finite("p.Ap", p_ap, k);
  if (!(p_ap > 0.0))
    return "p.Ap = " + scientific(p_ap) + " <= 0 at iteration " + std::to_string(k) +
           ": the operator is not positive definite (use Minres or Gmres)";
  return {};
}

/// b = 0: x = 0 solves A x = 0 exactly for non-singular A, whatever the tolerances.
template <class S>
SolveResult zero_rhs(const Vector& x, const KrylovParameters& p) {
  blas::fill<S>(0.0, x);
  SolveResult r;
  r.converged = true;
  if (p.record_history) r.residual_history.push_back(0.0);
  return r;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// CG (preconditioned conjugate gradient; Saad 2003, ch. 9)
//   r_0 = b - A x_0, z_0 = M r_0, p_0 = z_0
//   alpha_k = (r_k, z_k) / (p_k, A p_k)
//   x_{k+1} = x_k + alpha_k p_k,  r_{k+1} = r_k - alpha_k A p_k
//   z_{k+1} = M r_{k+1},  beta_k = (r_{k+1}, z_{k+1}) / (r_k, z_k),  p_{k+1} = z_{k+1} + beta_k p_k

template <class S>
void Cg<S>::reserve(std::size_t n) {
  if (r_.size() == n && r_.is_allocated()) return;
  r_ = Vector("cg::r", n);
  z_ = Vector("cg::z", n);
  p_ = Vector("cg::p", n);
  q_ = Vector("cg::q", n);
  ++workspace_allocations_;
}

template <class S>
SolveResult Cg<S>::solve(const LinearOperator& a, const Vector& b, const Vector& x) {
  return solve(a, IdentityOperator<S>(a.size()), b, x);
}

template <class S>
SolveResult Cg<S>::solve(const LinearOperator& a, const LinearOperator& m, const Vector& b,
                         const Vector& x) {
  check_sizes(a, m, b, x, "Cg::solve");
  const double b_norm = blas::norm2<S>(b);
  if (b_norm == 0.0) return zero_rhs<S>(x, parameters_);
  reserve(b.size());
  SolveResult result;
  Monitor monitor(parameters_, result, b_norm);

  blas::residual<S>(a, b, x, r_);  // r = b - A x
  if (monitor.record(0, blas::norm2<S>(r_))) return result;
  m.apply(r_, z_);                    // z = M r
  double rho = blas::dot<S>(r_, z_);  // rho = (r, z)
  if (std::string why = preconditioner_breakdown(rho, 0); !why.empty())
    return monitor.fail(std::move(why));
  blas::copy<S>(z_, p_);  // p = z

  for (std::size_t k = 1;; ++k) {
    if (monitor.out_of_iterations(k - 1)) return monitor.max_iterations_reached();
    a.apply(p_, q_);                          // q = A p
    const double p_q = blas::dot<S>(p_, q_);  // (p, A p)
    if (std::string why = operator_breakdown(p_q, k); !why.empty())
      return monitor.fail(std::move(why));
    const double alpha = rho / p_q;
    // x = x + alpha p, r = r - alpha q, ||r||: one pass.
    if (monitor.record(k, blas::advance<S>(alpha, p_, q_, x, r_))) return result;
    m.apply(r_, z_);                               // z = M r
    const double rho_next = blas::dot<S>(r_, z_);  // (r_{k+1}, z_{k+1})
    if (std::string why = preconditioner_breakdown(rho_next, k); !why.empty())
      return monitor.fail(std::move(why));
    const double beta = rho_next / rho;
    rho = rho_next;
    blas::axpby<S>(1.0, z_, beta, p_);  // p = z + beta p
  }
}

namespace {

/// beta_i = gamma_i / gamma_{i-1} and (p_i, A p_i) = delta_i - beta_i gamma_i / alpha_{i-1} from
/// gamma_i = (r_i, u_i) and delta_i = (A u_i, u_i), u = M r: the recurrence that lets the
/// single-reduction and the pipelined CG take both inner products of a step at once (first
/// step: beta = 0, (p, A p) = delta).
struct StepCoefficients {
  double beta, p_ap;
};
StepCoefficients step_coefficients(bool first, double gamma, double delta, double gamma_old,
                                   double alpha_old) {
  if (first) return {0.0, delta};
  const double beta = gamma / gamma_old;
  return {beta, delta - beta * gamma / alpha_old};
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Single-reduction CG (Chronopoulos & Gear 1989)
//   r_0 = b - A x_0, u_0 = M r_0, w_0 = A u_0
//   i = 0, 1, ...: gamma_i = (r_i, u_i), delta_i = (w_i, u_i)
//     beta_i = gamma_i / gamma_{i-1}, alpha_i = gamma_i / (delta_i - beta_i gamma_i / alpha_{i-1})
//     (i = 0: beta = 0, alpha = gamma / delta)
//     p = u + beta p, s = w + beta s, x += alpha p, r -= alpha s
//     u = M r, w = A u

template <class S>
void SingleReductionCg<S>::reserve(std::size_t n) {
  if (r_.size() == n && r_.is_allocated()) return;
  r_ = Vector("srcg::r", n);
  u_ = Vector("srcg::u", n);
  w_ = Vector("srcg::w", n);
  p_ = Vector("srcg::p", n);
  s_ = Vector("srcg::s", n);
  ++workspace_allocations_;
}

template <class S>
SolveResult SingleReductionCg<S>::solve(const LinearOperator& a, const LinearOperator& m,
                                        const Vector& b, const Vector& x) {
  check_sizes(a, m, b, x, "SingleReductionCg::solve");
  const double b_norm = blas::norm2<S>(b);
  if (b_norm == 0.0) return zero_rhs<S>(x, parameters_);
  reserve(b.size());
  SolveResult result;
  Monitor monitor(parameters_, result, b_norm);
  const Vector r = r_, u = u_, w = w_, p = p_, sv = s_;
  const std::size_t n = b.size();
  const auto dots = [&] {  // (r, u), (w, u) in one pass
    exec::Array<double, 2> d;
    exec::parallel_reduce(
        "srcg::dots", exec::RangePolicy<S>(0, n),
        CTRFE_LAMBDA(r, u, w)(std::size_t i, exec::Array<double, 2> & acc) {
          acc[0] += r(i) * u(i);
          acc[1] += w(i) * u(i);
        },
        d);
    return d;
  };

  blas::residual<S>(a, b, x, r);  // r = b - A x
  if (monitor.record(0, blas::norm2<S>(r))) return result;
  m.apply(r, u);  // u = M r
  a.apply(u, w);  // w = A u
  exec::Array<double, 2> d = dots();
  double gamma_old = 0.0, alpha_old = 0.0;
  for (std::size_t k = 1;; ++k) {
    if (monitor.out_of_iterations(k - 1)) return monitor.max_iterations_reached();
    const double gamma = d[0], delta = d[1];
    if (std::string why = preconditioner_breakdown(gamma, k - 1); !why.empty())
      return monitor.fail(std::move(why));
    const bool first = k == 1;
    const auto [beta, p_ap] = step_coefficients(first, gamma, delta, gamma_old, alpha_old);
    if (std::string why = operator_breakdown(p_ap, k); !why.empty())
      return monitor.fail(std::move(why));
    const double alpha = gamma / p_ap;
    double rr = 0.0;
    exec::parallel_reduce(
        "srcg::update", exec::RangePolicy<S>(0, n),
        CTRFE_LAMBDA(first, alpha, beta, x, r, u, w, p, sv)(std::size_t i, double& acc) {
          // The previous directions are not read on the first step (they hold stale values).
          const double pi = first ? u(i) : u(i) + beta * p(i);
          const double si = first ? w(i) : w(i) + beta * sv(i);
          p(i) = pi;
          sv(i) = si;
          x(i) += alpha * pi;
          const double ri = r(i) - alpha * si;
          r(i) = ri;
          acc += ri * ri;
        },
        rr);
    gamma_old = gamma;
    alpha_old = alpha;
    if (monitor.record(k, std::sqrt(rr))) return result;
    m.apply(r, u);  // u = M r
    a.apply(u, w);  // w = A u
    d = dots();
  }
}

// ---------------------------------------------------------------------------------------------
// Pipelined CG (Ghysels & Vanroose 2014, Alg. 4)
//   r_0 = b - A x_0, u_0 = M r_0, w_0 = A u_0
//   i = 0, 1, ...: gamma_i = (r_i, u_i), delta = (w_i, u_i), m_i = M w_i, n_i = A m_i
//     beta_i = gamma_i / gamma_{i-1}, alpha_i = gamma_i / (delta - beta_i gamma_i / alpha_{i-1})
//     (i = 0: beta = 0, alpha = gamma / delta)
//     z = n + beta z, q = m + beta q, s = w + beta s, p = u + beta p
//     x += alpha p, r -= alpha s, u -= alpha q, w -= alpha z
// The dots of step i + 1 are taken in the same pass as the updates of step i.

template <class S>
void PipelinedCg<S>::reserve(std::size_t n) {
  if (r_.size() == n && r_.is_allocated()) return;
  r_ = Vector("pcg::r", n);
  u_ = Vector("pcg::u", n);
  w_ = Vector("pcg::w", n);
  m_ = Vector("pcg::m", n);
  n_ = Vector("pcg::n", n);
  p_ = Vector("pcg::p", n);
  s_ = Vector("pcg::s", n);
  q_ = Vector("pcg::q", n);
  z_ = Vector("pcg::z", n);
  ++workspace_allocations_;
}

template <class S>
SolveResult PipelinedCg<S>::solve(const LinearOperator& a, const LinearOperator& m, const Vector& b,
                                  const Vector& x) {
  check_sizes(a, m, b, x, "PipelinedCg::solve");
  const double b_norm = blas::norm2<S>(b);
  if (b_norm == 0.0) return zero_rhs<S>(x, parameters_);
  reserve(b.size());
  SolveResult result;
  Monitor monitor(parameters_, result, b_norm);
  const Vector r = r_, u = u_, w = w_, mv = m_, nv = n_, p = p_, sv = s_, q = q_, z = z_;
  const std::size_t n = b.size();

  blas::residual<S>(a, b, x, r);  // r = b - A x
  m.apply(r, u);                  // u = M r
  a.apply(u, w);                  // w = A u
  exec::Array<double, 3> dots;    // (r, u), (w, u), (r, r)
  exec::parallel_reduce(
      "pcg::dots", exec::RangePolicy<S>(0, n),
      CTRFE_LAMBDA(r, u, w)(std::size_t i, exec::Array<double, 3> & acc) {
        acc[0] += r(i) * u(i);
        acc[1] += w(i) * u(i);
        acc[2] += r(i) * r(i);
      },
      dots);
  if (monitor.record(0, std::sqrt(dots[2]))) return result;
  double gamma_old = 0.0, alpha_old = 0.0;
  for (std::size_t k = 1;; ++k) {
    if (monitor.out_of_iterations(k - 1)) return monitor.max_iterations_reached();
    const double gamma = dots[0], delta = dots[1];
    if (std::string why = preconditioner_breakdown(gamma, k - 1); !why.empty())
      return monitor.fail(std::move(why));
    m.apply(w, mv);   // m = M w
    a.apply(mv, nv);  // n = A m
    const bool first = k == 1;
    const auto [beta, p_ap] = step_coefficients(first, gamma, delta, gamma_old, alpha_old);
    if (std::string why = operator_breakdown(p_ap, k); !why.empty())
      return monitor.fail(std::move(why));
    const double alpha = gamma / p_ap;
    exec::parallel_reduce(
        "pcg::update", exec::RangePolicy<S>(0, n),
        CTRFE_LAMBDA(first, alpha, beta, x, r, u, w, mv, nv, p, sv, q, z)(
            std::size_t i, exec::Array<double, 3> & acc) {
          // The previous directions are not read on the first step (they hold stale values).
          const double zi = first ? nv(i) : nv(i) + beta * z(i);
          const double qi = first ? mv(i) : mv(i) + beta * q(i);
          const double si = first ? w(i) : w(i) + beta * sv(i);
          const double pi = first ? u(i) : u(i) + beta * p(i);
          z(i) = zi;
          q(i) = qi;
          sv(i) = si;
          p(i) = pi;
          x(i) += alpha * pi;
          const double ri = r(i) - alpha * si;
          const double ui = u(i) - alpha * qi;
          const double wi = w(i) - alpha * zi;
          r(i) = ri;
          u(i) = ui;
          w(i) = wi;
          acc[0] += ri * ui;
          acc[1] += wi * ui;
          acc[2] += ri * ri;
        },
        dots);
    gamma_old = gamma;
    alpha_old = alpha;
    if (monitor.record(k, std::sqrt(dots[2]))) return result;
  }
}

// ---------------------------------------------------------------------------------------------
// MINRES (Paige & Saunders 1975; the variables of Saunders' minres.m; Choi 2006, ch. 2)
//
// Preconditioned Lanczos on A with the M inner product. With u_k the unpreconditioned Lanczos
// vectors (stored unnormalised as beta_k u_k in r1, r2) and v_k = M u_k:
//   beta_{k+1} u_{k+1} = A v_k - alpha_k u_k - beta_k u_{k-1},  alpha_k = (v_k, A v_k),
//   beta_{k+1} = sqrt((beta_{k+1} u_{k+1}, M beta_{k+1} u_{k+1})),
// so A V_k = U_{k+1} T_k with T_k the (k+1) x k tridiagonal (beta, alpha, beta). MINRES solves
// min ||beta_1 e_1 - T_k y|| by a QR factorisation of T_k updated with one rotation
// Q_k = [c s; s -c] per step, and x_k = x_0 + V_k y_k by the three-term recurrence
//   w_k = (v_k - eps_k w_{k-2} - delta_k w_{k-1}) / gamma_k,  x_k = x_{k-1} + phi_k w_k.
// phibar_k = ||r_k||_{M^{-1}}. The 2-norm residual, which the stopping test needs, follows from
// r_k = U_{k+1} (beta_1 e_1 - T_k y_k) = phibar_k U_{k+1} Q_k^T e_{k+1} and
// Q_k^T e_{k+1} = s_k Q_{k-1}^T e_k - c_k e_{k+1}:
//   r_k = s_k^2 r_{k-1} - (phibar_k c_k / beta_{k+1}) (beta_{k+1} u_{k+1}).

template <class S>
void Minres<S>::reserve(std::size_t n) {
  if (r_.size() == n && r_.is_allocated()) return;
  r_ = Vector("minres::r", n);
  r1_ = Vector("minres::r1", n);
  r2_ = Vector("minres::r2", n);
  y_ = Vector("minres::y", n);
  v_ = Vector("minres::v", n);
  w_ = Vector("minres::w", n);
  w1_ = Vector("minres::w1", n);
  w2_ = Vector("minres::w2", n);
  ++workspace_allocations_;
}

template <class S>
SolveResult Minres<S>::solve(const LinearOperator& a, const Vector& b, const Vector& x) {
  return solve(a, IdentityOperator<S>(a.size()), b, x);
}

template <class S>
SolveResult Minres<S>::solve(const LinearOperator& a, const LinearOperator& m, const Vector& b,
                             const Vector& x) {
  check_sizes(a, m, b, x, "Minres::solve");
  const double b_norm = blas::norm2<S>(b);
  if (b_norm == 0.0) return zero_rhs<S>(x, parameters_);
  reserve(b.size());
  SolveResult result;
  Monitor monitor(parameters_, result, b_norm);

  blas::residual<S>(a, b, x, r_);  // r = b - A x
  if (monitor.record(0, blas::norm2<S>(r_))) return result;
  blas::copy<S>(r_, r2_);                         // r2 = beta_1 u_1 = r_0
  m.apply(r2_, y_);                               // y = M r2
  const double beta1_sq = blas::dot<S>(r2_, y_);  // beta_1^2 = (r_0, M r_0)
  if (!std::isfinite(beta1_sq)) return monitor.fail(non_finite("r.Mr", beta1_sq, 0));
  if (!(beta1_sq > 0.0))
    return monitor.fail("r.Mr = " + scientific(beta1_sq) +
                        " <= 0 at iteration 0: the preconditioner is not positive definite "
                        "(MINRES needs an SPD preconditioner)");
  double beta = std::sqrt(beta1_sq);
  double beta_old = 0.0;
  double phibar = beta;        // ||r_k||_{M^{-1}}
  double cs = -1.0, sn = 0.0;  // the previous rotation Q_{k-1}; this start makes step 1 uniform
  double dbar = 0.0, eps = 0.0;
  blas::fill<S>(0.0, w_);
  blas::fill<S>(0.0, w2_);

  for (std::size_t k = 1;; ++k) {
    if (monitor.out_of_iterations(k - 1)) return monitor.max_iterations_reached();
    // Lanczos step.
    blas::scale<S>(1.0 / beta, y_, v_);                   // v_k = M u_k = y / beta_k
    a.apply(v_, y_);                                      // y = A v_k
    if (k > 1) blas::axpy<S>(-beta / beta_old, r1_, y_);  // y -= beta_k u_{k-1}
    const double alpha = blas::dot<S>(v_, y_);            // alpha_k = (v_k, A v_k)
    blas::axpy<S>(-alpha / beta, r2_, y_);                // y -= alpha_k u_k
    std::swap(r1_, r2_);                                  // r1 = beta_k u_k
    std::swap(r2_, y_);                                   // r2 = beta_{k+1} u_{k+1}
    m.apply(r2_, y_);                                     // y = M r2
    beta_old = beta;
    const double beta_sq = blas::dot<S>(r2_, y_);  // beta_{k+1}^2
    if (!std::isfinite(beta_sq)) return monitor.fail(non_finite("r.Mr", beta_sq, k));
    if (beta_sq < 0.0)
      return monitor.fail("r.Mr = " + scientific(beta_sq) + " < 0 at iteration " +
                          std::to_string(k) +
                          ": the preconditioner is not positive definite (MINRES needs an SPD "
                          "preconditioner)");
    beta = std::sqrt(beta_sq);

    // Apply Q_{k-1} to the new column (eps_k, delta_k, alpha_k, beta_{k+1}) of T_k.
    const double eps_k = eps;  // eps_k, from the step before
    const double delta = cs * dbar + sn * alpha;
    const double gbar = sn * dbar - cs * alpha;
    eps = sn * beta;  // eps_{k+1}
    dbar = -cs * beta;
    // Q_k annihilates beta_{k+1}: gamma_k = ||(gbar, beta_{k+1})||.
    const double gamma = std::hypot(gbar, beta);
    if (gamma == 0.0)
      return monitor.fail("breakdown at iteration " + std::to_string(k) +
                          ": T_k is singular (A singular on the Krylov space?)");
    cs = gbar / gamma;
    sn = beta / gamma;
    const double phi = cs * phibar;
    phibar = sn * phibar;

    // w_k = (v_k - eps_k w_{k-2} - delta_k w_{k-1}) / gamma_k (w1 = w_{k-2}, w2 = w_{k-1})
    std::swap(w1_, w2_);  // w1 = w_{k-2}; w2 holds the free w_{k-3} buffer
    std::swap(w2_, w_);   // w2 = w_{k-1}; w is free
    {
      const Vector w = w_, w1 = w1_, w2 = w2_, v = v_;
      const double inv_gamma = 1.0 / gamma;
      const double e_k = eps_k, d = delta;
      exec::parallel_for(
          "minres::w", exec::RangePolicy<S>(0, w.size()),
          CTRFE_LAMBDA(w, w1, w2, v, e_k, d, inv_gamma)(std::size_t i) {
            w(i) = (v(i) - e_k * w1(i) - d * w2(i)) * inv_gamma;
          });
    }
    blas::axpy<S>(phi, w_, x);  // x_k = x_{k-1} + phi_k w_k

    // r_k = s_k^2 r_{k-1} - (phibar_k c_k / beta_{k+1}) r2 (r = 0 on a lucky breakdown beta = 0)
    if (beta > 0.0) {
      blas::axpby<S>(-phibar * cs / beta, r2_, sn * sn, r_);
    } else {
      blas::fill<S>(0.0, r_);
    }
    if (monitor.record(k, blas::norm2<S>(r_))) return result;
    if (beta == 0.0)
      return monitor.fail("Lanczos breakdown (beta = 0) at iteration " + std::to_string(k) +
                          " with relative residual " + scientific(result.relative_residual));
  }
}

// ---------------------------------------------------------------------------------------------
// GMRES(m), right-preconditioned, MGS Arnoldi, Givens rotations (Saad 2003, ch. 6 and 9)
//   r_0 = b - A x_0, beta = ||r_0||, v_0 = r_0 / beta, g = beta e_1
//   for j = 0 .. m-1: w = A M v_j; h_ij = (w, v_i), w -= h_ij v_i (i <= j, modified G-S);
//     h_{j+1,j} = ||w||, v_{j+1} = w / h_{j+1,j}; rotate column j by the previous Givens
//     rotations, a new one annihilates h_{j+1,j}; |g_{j+1}| = ||b - A x_{j+1}||
//   y = R^{-1} g, x = x_0 + M V y; restart from x while not converged

template <class S>
void Gmres<S>::reserve(std::size_t n, std::size_t restart) {
  if (restart_ == restart && z_.size() == n && z_.is_allocated()) return;
  basis_.assign(restart + 1, Vector());
  for (std::size_t i = 0; i <= restart; ++i) basis_[i] = Vector("gmres::v", n);
  z_ = Vector("gmres::z", n);
  h_.assign((restart + 1) * restart, 0.0);
  cs_.assign(restart, 0.0);
  sn_.assign(restart, 0.0);
  g_.assign(restart + 1, 0.0);
  y_.assign(restart, 0.0);
  restart_ = restart;
  ++workspace_allocations_;
}

template <class S>
SolveResult Gmres<S>::solve(const LinearOperator& a, const Vector& b, const Vector& x) {
  return solve(a, IdentityOperator<S>(a.size()), b, x);
}

template <class S>
SolveResult Gmres<S>::solve(const LinearOperator& a, const LinearOperator& m, const Vector& b,
                            const Vector& x) {
  check_sizes(a, m, b, x, "Gmres::solve");
  if (parameters_.restart == 0) throw std::invalid_argument("Gmres::solve: restart must be >= 1");
  const double b_norm = blas::norm2<S>(b);
  if (b_norm == 0.0) return zero_rhs<S>(x, parameters_);
  const std::size_t mm = parameters_.restart;
  reserve(b.size(), mm);
  SolveResult result;
  Monitor monitor(parameters_, result, b_norm);
  std::vector<Vector>& v = basis_;
  const auto h = [&](std::size_t i, std::size_t j) -> double& { return h_[i + j * (mm + 1)]; };

  blas::residual<S>(a, b, x, v[0]);  // r = b - A x
  double beta = blas::norm2<S>(v[0]);
  if (monitor.record(0, beta)) return result;
  std::size_t k = 0;  // inner iterations over all cycles

  for (;;) {
    blas::scale<S>(1.0 / beta, v[0], v[0]);  // v_0 = r / beta
    std::fill(g_.begin(), g_.end(), 0.0);
    g_[0] = beta;       // g = beta e_1
    std::size_t j = 0;  // steps in this cycle
    bool stop = false;  // converged, non-finite or broken down: leave after the x update
    std::string breakdown;
    while (j < mm && !monitor.out_of_iterations(k)) {
      m.apply(v[j], z_);      // z = M v_j
      a.apply(z_, v[j + 1]);  // w = A z
      for (std::size_t i = 0; i <= j; ++i) {
        h(i, j) = blas::dot<S>(v[j + 1], v[i]);   // h_ij = (w, v_i)
        blas::axpy<S>(-h(i, j), v[i], v[j + 1]);  // w = w - h_ij v_i
      }
      const double h_next = blas::norm2<S>(v[j + 1]);  // h_{j+1,j} = ||w||
      for (std::size_t i = 0; i < j; ++i) {            // apply the previous rotations
        const double t = cs_[i] * h(i, j) + sn_[i] * h(i + 1, j);
        h(i + 1, j) = -sn_[i] * h(i, j) + cs_[i] * h(i + 1, j);
        h(i, j) = t;
      }
      const double denom = std::hypot(h(j, j), h_next);  // the rotation annihilating h_{j+1,j}
      if (denom == 0.0) {
        breakdown = "breakdown at iteration " + std::to_string(k + 1) +
                    ": A M v_j lies in span(v_0..v_{j-1}) with a zero pivot (A M singular?)";
        stop = true;
        break;
      }
      cs_[j] = h(j, j) / denom;
      sn_[j] = h_next / denom;
      h(j, j) = denom;
      h(j + 1, j) = 0.0;
      g_[j + 1] = -sn_[j] * g_[j];  // |g_{j+1}| = ||r_{j+1}||
      g_[j] = cs_[j] * g_[j];
      ++j;
      ++k;
      if (monitor.record(k, std::abs(g_[j]))) {
        stop = true;
        break;
      }
      if (h_next == 0.0) {  // lucky breakdown: the residual is zero, the test above stopped us
        stop = true;
        break;
      }
      blas::scale<S>(1.0 / h_next, v[j], v[j]);  // v_{j+1} = w / h_{j+1,j}
    }

    // y = R^{-1} g (back substitution on the rotated j x j upper triangle)
    for (std::size_t i = j; i-- > 0;) {
      double s = g_[i];
      for (std::size_t l = i + 1; l < j; ++l) s -= h(i, l) * y_[l];
      y_[i] = s / h(i, i);
    }
    if (j > 0) {
      const Vector& t = v[j];  // v_j is no longer needed: t = V y
      blas::scale<S>(y_[0], v[0], t);
      for (std::size_t i = 1; i < j; ++i) blas::axpy<S>(y_[i], v[i], t);
      m.apply(t, z_);             // z = M V y
      blas::axpy<S>(1.0, z_, x);  // x = x + z
    }
    if (!breakdown.empty()) return monitor.fail(breakdown);
    if (stop) return result;
    if (monitor.out_of_iterations(k)) return monitor.max_iterations_reached();

    blas::residual<S>(a, b, x, v[0]);  // restart: r = b - A x, recomputed exactly
    beta = blas::norm2<S>(v[0]);
    if (monitor.replace(beta)) return result;
  }
}

template class Cg<exec::Serial>;
template class Cg<exec::OpenMP>;
template class SingleReductionCg<exec::Serial>;
template class SingleReductionCg<exec::OpenMP>;
template class SingleReductionCg<exec::DefaultExecutionSpace>;
template class Cg<exec::DefaultExecutionSpace>;
template class PipelinedCg<exec::Serial>;
template class PipelinedCg<exec::OpenMP>;
template class PipelinedCg<exec::DefaultExecutionSpace>;
template class Minres<exec::Serial>;
template class Minres<exec::OpenMP>;
template class Minres<exec::DefaultExecutionSpace>;
template class Gmres<exec::Serial>;
template class Gmres<exec::OpenMP>;
template class Gmres<exec::DefaultExecutionSpace>;

}  // namespace ctrfe::solvers
