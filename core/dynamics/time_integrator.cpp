// SPDX-License-Identifier: MIT
#include "core/dynamics/time_integrator.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "core/exec/parallel.hpp"
#include "core/exec/profiling.hpp"
#include "core/solvers/preconditioners.hpp"
#include "core/solvers/scientific.hpp"
#include "core/solvers/sparse_direct.hpp"

namespace ctrfe::dynamics {

namespace blas = solvers::blas;
using solvers::scientific;

const char* to_string(LinearSolver s) {
  switch (s) {
    case LinearSolver::direct:
      return "direct";
    case LinearSolver::cg_jacobi:
      return "cg_jacobi";
    case LinearSolver::cg_block_jacobi:
      return "cg_block_jacobi";
    case LinearSolver::minres_jacobi:
      return "minres_jacobi";
    case LinearSolver::minres_block_jacobi:
      return "minres_block_jacobi";
    case LinearSolver::gmres_block_jacobi:
      return "gmres_block_jacobi";
    case LinearSolver::cg_two_level:
      return "cg_two_level";
  }
  return "?";
}

void TimeSeries::append(const StepRecord& r) {
  time.push_back(r.time);
  dt.push_back(r.dt);
  kinetic_energy.push_back(r.kinetic_energy);
  strain_energy.push_back(r.strain_energy);
  external_work.push_back(r.external_work);
  damping_work.push_back(r.damping_work);
  newton_iterations.push_back(r.newton_iterations);
  cuts.push_back(r.cuts);
}

/// The work space of one step attempt, allocated once.
struct TimeIntegrator::Attempt {
  std::unique_ptr<SecondOrderSystem::Snapshot> start;
  std::vector<Stage> stages;  // 0 = step start (aliases v_, a_), then one per sub-step
  SubStep sub;
  // Iterate of the current sub-step and the forces there.
  Vector du, a, v, f, r, d, ma, res, delta, rhs, tmp, du_trial;
  Vector ma_n;            // M a_n, for alpha_m != 0
  Vector r_prev, d_prev;  // at the previous stage, for the work integrals
  int iterations = 0;     // Newton iterations of this attempt (all sub-steps)
  int max_substep_iterations = 0;
  long linear_iterations = 0;
  double dw_ext = 0.0, dw_damp = 0.0;
  // Diagnosis of a failure.
  int failed_substep = -1;
  std::string why;
  std::vector<double> history;
};

namespace {

Vector make(const char* label, std::size_t n) { return Vector(label, n); }

/// sqrt(sum_i p_i x_i^2): norms over the free DOFs (support reactions are not residuals).
double masked_norm(const Vector& x, const Vector& p) {
  double s = 0.0;
  exec::parallel_reduce(
      "dyn::mnorm", exec::RangePolicy<>(0, x.size()),
      CTRFE_LAMBDA(p, x)(std::size_t i, double& acc) { acc += p(i) * x(i) * x(i); }, s);
  return std::sqrt(s);
}

/// sum_i p_i (x_i + y_i) / 2 * dz_i: a trapezoidal work increment over the free DOFs.
double masked_work(const Vector& x, const Vector& y, const Vector& z1, const Vector& z0,
                   const Vector& p) {
  double s = 0.0;
  exec::parallel_reduce(
      "dyn::work", exec::RangePolicy<>(0, x.size()),
      CTRFE_LAMBDA(p, x, y, z1, z0)(std::size_t i, double& acc) {
        acc += p(i) * 0.5 * (x(i) + y(i)) * (z1(i) - z0(i));
      },
      s);
  return s;
}

bool all_finite(const Vector& x) {
  int bad = 0;
  exec::parallel_reduce(
      "dyn::finite", exec::RangePolicy<>(0, x.size()),
      CTRFE_LAMBDA(x)(std::size_t i, int& acc) { acc += std::isfinite(x(i)) ? 0 : 1; }, bad);
  return bad == 0;
}

}  // namespace

TimeIntegrator::TimeIntegrator(SecondOrderSystem& system, std::unique_ptr<Scheme> scheme,
                               const DynamicOptions& options)
    : system_(system),
      scheme_(std::move(scheme)),
      options_(options),
      n_(system.dofs()),
      free_(free_mask(system)),
      v_(make("dyn::v", n_)),
      a_(make("dyn::a", n_)),
      f_(make("dyn::f", n_)),
      d_(make("dyn::d", n_)),
      r_(make("dyn::r", n_)),
      work_(std::make_unique<Attempt>()) {
  if (!scheme_) throw std::invalid_argument("TimeIntegrator: no scheme");
  if (!(options_.dt > 0.0) || !std::isfinite(options_.dt))
    throw std::invalid_argument("TimeIntegrator: the nominal step dt must be > 0");
  if (options_.newton.max_iterations < 1 || options_.stepping.max_cuts < 0)
    throw std::invalid_argument("TimeIntegrator: max_iterations >= 1 and max_cuts >= 0 needed");
  Attempt& w = *work_;
  for (Vector* x : {&w.du, &w.a, &w.v, &w.f, &w.r, &w.d, &w.ma, &w.res, &w.delta, &w.rhs, &w.tmp,
                    &w.du_trial, &w.ma_n, &w.r_prev, &w.d_prev})
    *x = make("dyn::work", n_);
  w.sub.a_known = make("dyn::a_known", n_);
  w.sub.v_known = make("dyn::v_known", n_);
  w.stages.resize(static_cast<std::size_t>(scheme_->substeps()) + 1);
  w.stages[0] = Stage{0.0, make("dyn::du0", n_), v_, a_};
  for (std::size_t k = 1; k < w.stages.size(); ++k)
    w.stages[k] = Stage{0.0, make("dyn::du_k", n_), make("dyn::v_k", n_), make("dyn::a_k", n_)};
  h_ = options_.dt;
}

TimeIntegrator::~TimeIntegrator() = default;

void TimeIntegrator::mask(const Vector& x) const {
  const Vector p = free_;
  exec::parallel_for(
      "dyn::mask", exec::RangePolicy<>(0, x.size()),
      CTRFE_LAMBDA(p, x)(std::size_t i) { x(i) *= p(i); });
}

void TimeIntegrator::initialize(double t0, const Vector& v0) {
  Vector zero;
  initialize(t0, v0, zero);
}

void TimeIntegrator::initialize(double t0, const Vector& v0, const Vector& a0) {
  for (const Vector* x : {&v0, &a0})
    if (x->is_allocated() && x->size() != n_)
      throw std::invalid_argument("TimeIntegrator::initialize: a vector of size " +
                                  std::to_string(x->size()) + " for " + std::to_string(n_) +
                                  " DOFs");
  t_ = t0;
  if (v0.is_allocated())
    blas::copy<>(v0, v_);
  else
    blas::fill<>(0.0, v_);
  mask(v_);
  if (system_.constant_mass()) {
    m_assembled_ = {};
    m_blocks_ = {};
    if (options_.linear_solver == LinearSolver::direct)
      m_assembled_ = system_.assemble(Operator::mass);
    else
      m_blocks_ = system_.block_diagonal(Operator::mass);
  }
  c_assembled_ = {};
  c_blocks_ = {};
  if (system_.has_damping() && system_.constant_damping()) {
    // A constant C (viscous dashpots) is assembled once; any other at every linear solve.
    if (options_.linear_solver == LinearSolver::direct)
      c_assembled_ = system_.assemble(Operator::damping);
    else
      c_blocks_ = system_.block_diagonal(Operator::damping);
  }
  system_.set_time(t0);
  if (!system_.evaluate(true))
    throw std::runtime_error("TimeIntegrator::initialize: the system rejects its initial state");
  system_.internal_force(f_);
  system_.external_force(t0, r_);
  Attempt& w = *work_;
  // d = C v + alpha M v + beta K v
  blas::fill<>(0.0, d_);
  if (system_.has_damping()) system_.damping_force(v_, d_);
  if (options_.rayleigh.alpha != 0.0) {
    system_.apply(Operator::mass, v_, w.tmp);
    blas::axpy<>(options_.rayleigh.alpha, w.tmp, d_);
  }
  if (options_.rayleigh.beta != 0.0) {
    system_.apply(Operator::stiffness, v_, w.tmp);
    blas::axpy<>(options_.rayleigh.beta, w.tmp, d_);
  }
  if (a0.is_allocated()) {
    blas::copy<>(a0, a_);
  } else {
    // M a0 = r - C v0 - f(u0)
    const Vector rhs = w.rhs;
    const Vector r = r_, d = d_, f = f_;
    exec::parallel_for(
        "dyn::a0_rhs", exec::RangePolicy<>(0, n_),
        CTRFE_LAMBDA(rhs, r, d, f)(std::size_t i) { rhs(i) = r(i) - d(i) - f(i); });
    mask(rhs);
    blas::fill<>(0.0, a_);
    std::string why;
    if (!linear_solve(EffectiveCoefficients{1.0, 0.0, 0.0}, rhs, a_, why))
      throw std::runtime_error("TimeIntegrator::initialize: M a0 = r - C v0 - f(u0) failed (" +
                               why + ")");
  }
  mask(a_);
  initialized_ = true;
  h_ = options_.dt;
  easy_ = 0;
  step_count_ = 0;
  pending_cuts_ = 0;
  w_ext_ = w_damp_ = 0.0;
  totals_ = DynamicReport{};
  totals_.time = t0;
  series_ = TimeSeries{};
  record(0.0, 0, 0, 0.0, 0.0);
}

void TimeIntegrator::record(double dt, int iterations, int cuts, double dw_ext, double dw_damp) {
  w_ext_ += dw_ext;
  w_damp_ += dw_damp;
  StepRecord rec;
  rec.step = step_count_;
  rec.time = t_;
  rec.dt = dt;
  rec.newton_iterations = iterations;
  rec.cuts = cuts;
  Vector& mv = work_->tmp;
  system_.apply(Operator::mass, v_, mv);
  double ke = 0.0;
  const Vector v = v_, p = free_;
  exec::parallel_reduce(
      "dyn::kinetic", exec::RangePolicy<>(0, n_),
      CTRFE_LAMBDA(p, v, mv)(std::size_t i, double& acc) { acc += p(i) * v(i) * mv(i); }, ke);
  rec.kinetic_energy = 0.5 * ke;
  rec.strain_energy = system_.strain_energy();
  rec.external_work = w_ext_;
  rec.damping_work = w_damp_;
  last_ = rec;
  if (options_.record_series) series_.append(rec);
  if (on_step) on_step(rec);
}

bool TimeIntegrator::linear_solve(const EffectiveCoefficients& c, const Vector& rhs,
                                  const Vector& x, std::string& why) {
  exec::profiling::ScopedRegion region("linear_solve");
  if (options_.linear_solver == LinearSolver::direct) {
    const SparseMatrix k = assemble_effective(system_, c, free_, m_assembled_, c_assembled_);
    for (auto method : {solvers::SparseDirectMethod::cholmod, solvers::SparseDirectMethod::lu}) {
      try {
        const solvers::SparseDirect direct(k, method);
        direct.solve(rhs, x);
        if (all_finite(x)) return true;
        why = std::string("non-finite solution from ") + solvers::to_string(method);
      } catch (const solvers::FactorizationError& e) {
        why = e.what();  // not positive definite: LU next
      } catch (const std::invalid_argument& e) {
        why = e.what();  // not symmetric: LU next
      }
    }
    return false;
  }
  const EffectiveOperator op(system_, c, free_);
  // Not for cg_two_level, whose preconditioner the system builds.
  const auto effective_blocks = [&] {
    return effective_block_diagonal(system_, c, free_, m_blocks_, c_blocks_);
  };
  blas::fill<>(0.0, x);
  solvers::SolveResult res;
  try {
    switch (options_.linear_solver) {
      case LinearSolver::cg_jacobi:
      case LinearSolver::minres_jacobi: {
        const solvers::Jacobi<> m(solvers::diagonal_of_blocks(effective_blocks()));
        if (options_.linear_solver == LinearSolver::cg_jacobi)
          res = solvers::Cg<>(options_.krylov).solve(op, m, rhs, x);
        else
          res = solvers::Minres<>(options_.krylov).solve(op, m, rhs, x);
        break;
      }
      case LinearSolver::cg_block_jacobi:
      case LinearSolver::minres_block_jacobi: {
        const solvers::BlockJacobi<> m(effective_blocks());
        if (options_.linear_solver == LinearSolver::cg_block_jacobi)
          res = solvers::Cg<>(options_.krylov).solve(op, m, rhs, x);
        else
          res = solvers::Minres<>(options_.krylov).solve(op, m, rhs, x);
        break;
      }
      case LinearSolver::gmres_block_jacobi: {
        const solvers::BlockJacobi<> m(
            effective_blocks(),
            solvers::BlockJacobiParameters{.factorization = solvers::BlockFactorization::lu});
        res = solvers::Gmres<>(options_.krylov).solve(op, m, rhs, x);
        break;
      }
      case LinearSolver::cg_two_level: {
        const solvers::LinearOperator* m =
            system_.effective_preconditioner(c.mass, c.damping, c.stiffness);
        if (!m) {
          why = "cg_two_level: the system has no preconditioner of its own";
          return false;
        }
        res = solvers::Cg<>(options_.krylov).solve(op, *m, rhs, x);
        break;
      }
      case LinearSolver::direct:
        break;
    }
  } catch (const solvers::PreconditionerError& e) {
    why = std::string(to_string(options_.linear_solver)) + " preconditioner: " + e.what();
    return false;
  }
  work_->linear_iterations += static_cast<long>(res.iterations);
  if (!res.converged) {
    why = std::string(to_string(options_.linear_solver)) + ": " + res.reason;
    return false;
  }
  return true;
}

bool TimeIntegrator::solve_substep(int k, double h, Attempt& w) {
  SubStep& s = w.sub;
  scheme_->substep(k, h, w.stages, s);
  mask(s.a_known);
  mask(s.v_known);
  const Stage& prev = w.stages[static_cast<std::size_t>(k)];
  Stage& out = w.stages[static_cast<std::size_t>(k) + 1];
  const double t_k = t_ + s.fraction * h;
  const double wf = 1.0 / (1.0 - s.alpha_f);  // the balance is divided by (1 - alpha_f)
  const double w_a = (1.0 - s.alpha_m) * wf, w_an = s.alpha_m * wf, w_n = s.alpha_f * wf;
  const RayleighDamping& ray = options_.rayleigh;
  const bool needs_tangent_for_residual = ray.beta != 0.0;
  const EffectiveCoefficients c{w_a * s.k_a + ray.alpha * s.k_v, s.k_v, 1.0 + ray.beta * s.k_v};
  if (k == 0 && s.alpha_m != 0.0) system_.apply(Operator::mass, a_, w.ma_n);
  // The part of the residual's scale that is fixed over the sub-step. The inertia of a_known:
  // a = k_a du + a_known cancels to O((omega h)^2) of its terms at small steps, so their size,
  // not that of M a, sets the rounding floor of R. The step-start forces: u = u_n + du cancels
  // when a large step kills the motion (rho_inf small), so f(u) is only known to eps ||f_n||.
  system_.apply(Operator::mass, s.a_known, w.tmp);
  double known_scale = std::max({w_a * masked_norm(w.tmp, free_), masked_norm(f_, free_),
                                 masked_norm(d_, free_), masked_norm(r_, free_)});
  if (s.alpha_m != 0.0) known_scale = std::max(known_scale, w_an * masked_norm(w.ma_n, free_));

  // Predictor.
  blas::copy<>(prev.du, w.du);
  if (options_.predictor != Predictor::zero_increment)
    blas::axpy<>((s.fraction - prev.fraction) * h, prev.v, w.du);
  if (options_.predictor == Predictor::system)
    system_.predict(*w.start, t_ + prev.fraction * h, prev.du, t_k, w.du);
  mask(w.du);
  {
    // The guess is a correction from the previous stage, whose configuration the system
    // evaluated last: keep it feasible as Newton's corrections are kept.
    blas::copy<>(w.du, w.delta);
    blas::axpy<>(-1.0, prev.du, w.delta);
    const double admissible = std::clamp(system_.admissible_step(w.delta), 0.0, 1.0);
    if (admissible < 1.0) {
      blas::copy<>(prev.du, w.du);
      blas::axpy<>(admissible, w.delta, w.du);
    }
  }

  // R(du) at the system's current iterate; false if the system rejects the configuration.
  const auto residual = [&](const Vector& du, bool with_tangent, double& norm, double& scale) {
    system_.set_increment(*w.start, du);
    system_.set_time(t_k);
    if (!system_.evaluate(with_tangent || needs_tangent_for_residual)) return false;
    system_.internal_force(w.f);
    system_.external_force(t_k, w.r);
    {
      const Vector a = w.a, v = w.v, ak = s.a_known, vk = s.v_known, d = du;
      const double ka = s.k_a, kv = s.k_v;
      exec::parallel_for(
          "dyn::rates", exec::RangePolicy<>(0, n_),
          CTRFE_LAMBDA(a, v, ak, vk, d, ka, kv)(std::size_t i) {
            a(i) = ka * d(i) + ak(i);
            v(i) = kv * d(i) + vk(i);
          });
    }
    mask(w.a);
    mask(w.v);
    blas::fill<>(0.0, w.d);
    if (system_.has_damping()) system_.damping_force(w.v, w.d);
    if (ray.alpha != 0.0 || ray.beta != 0.0) {
      if (ray.alpha != 0.0) {
        system_.apply(Operator::mass, w.v, w.tmp);
        blas::axpy<>(ray.alpha, w.tmp, w.d);
      }
      if (ray.beta != 0.0) {
        system_.apply(Operator::stiffness, w.v, w.tmp);
        blas::axpy<>(ray.beta, w.tmp, w.d);
      }
    }
    system_.apply(Operator::mass, w.a, w.ma);
    {
      const Vector res = w.res, ma = w.ma, man = w.ma_n, d = w.d, f = w.f, r = w.r, dn = d_,
                   fn = f_, rn = r_;
      const bool with_n = s.alpha_f != 0.0, with_an = s.alpha_m != 0.0;
      exec::parallel_for(
          "dyn::residual", exec::RangePolicy<>(0, n_),
          CTRFE_LAMBDA(res, ma, man, d, f, r, dn, fn, rn, with_n, with_an, w_a, w_an,
                       w_n)(std::size_t i) {
            double x = w_a * ma(i) + d(i) + f(i) - r(i);
            if (with_an) x += w_an * man(i);
            if (with_n) x += w_n * (dn(i) + fn(i) - rn(i));
            res(i) = x;
          });
    }
    mask(w.res);
    norm = masked_norm(w.res, free_);
    system_.apply(Operator::mass, du, w.tmp);
    scale =
        std::max({masked_norm(w.f, free_), masked_norm(w.r, free_), masked_norm(w.ma, free_),
                  masked_norm(w.d, free_), w_a * s.k_a * masked_norm(w.tmp, free_), known_scale});
    return true;
  };

  const NewtonOptions& nw = options_.newton;
  w.history.clear();
  double last_correction = std::numeric_limits<double>::infinity();
  double previous_norm = std::numeric_limits<double>::infinity();
  double applied = 0.0;  // the fraction of the last correction w.delta that du holds
  for (int it = 0;; ++it) {
    double norm = 0.0, scale = 0.0;
    bool admitted = residual(w.du, true, norm, scale);
    // A rejected configuration after a correction: back along it, halving.
    for (int b = 0; !admitted && it > 0 && b < nw.max_backtracks; ++b) {
      applied *= 0.5;
      blas::axpy<>(-applied, w.delta, w.du);
      last_correction = applied * masked_norm(w.delta, free_);
      admitted = residual(w.du, true, norm, scale);
    }
    if (!admitted) {
      const std::string reason = system_.rejection();
      w.why =
          "the system rejected the configuration (evaluate returned false" +
          (reason.empty() ? std::string() : ": " + reason) + ")" +
          (it > 0 ? " after " + std::to_string(nw.max_backtracks) + " halvings of the correction"
                  : std::string());
      w.failed_substep = k;
      return false;
    }
    const double rel = scale > 0.0 ? norm / scale : norm;
    w.history.push_back(rel);
    if (!std::isfinite(norm)) {
      w.why = "non-finite residual";
      w.failed_substep = k;
      return false;
    }
    const bool stalled = norm <= nw.floor_tolerance * scale && norm > 0.5 * previous_norm;
    previous_norm = norm;
    if (norm <= nw.tolerance * scale + nw.absolute_tolerance ||
        last_correction <= nw.increment_tolerance * masked_norm(w.du, free_) || stalled) {
      w.iterations += it;
      w.max_substep_iterations = std::max(w.max_substep_iterations, it);
      break;
    }
    if (it == nw.max_iterations) {
      w.why = "no convergence in " + std::to_string(nw.max_iterations) + " Newton iterations";
      w.iterations += it;
      w.failed_substep = k;
      return false;
    }
    blas::scale<>(-1.0, w.res, w.rhs);
    std::string why;
    if (!linear_solve(c, w.rhs, w.delta, why)) {
      w.why = "linear solve failed: " + why;
      w.iterations += it;
      w.failed_substep = k;
      return false;
    }
    mask(w.delta);
    // The system's feasible fraction (a barrier's gaps kept open), 1 for most.
    const double admissible = std::clamp(system_.admissible_step(w.delta), 0.0, 1.0);
    if (!(admissible > 0.0)) {
      w.why = "the system admits no step along the correction";
      w.iterations += it;
      w.failed_substep = k;
      return false;
    }
    if (nw.line_search) {
      double step = admissible;
      for (int ls = 0; ls < 4; ++ls) {
        blas::copy<>(w.du, w.du_trial);
        blas::axpy<>(step, w.delta, w.du_trial);
        double tn = 0.0, ts = 0.0;
        if (residual(w.du_trial, false, tn, ts) && std::isfinite(tn) && tn < norm) break;
        step *= 0.5;
      }
      blas::axpy<>(step, w.delta, w.du);
      applied = step;
    } else {
      blas::axpy<>(admissible, w.delta, w.du);
      applied = admissible;
    }
    last_correction = applied * masked_norm(w.delta, free_);
  }

  // The converged sub-step becomes stage k + 1; work integrals over it.
  out.fraction = s.fraction;
  blas::copy<>(w.du, out.du);
  blas::copy<>(w.v, out.v);
  blas::copy<>(w.a, out.a);
  w.dw_ext += masked_work(w.r_prev, w.r, out.du, prev.du, free_);
  w.dw_damp += masked_work(w.d_prev, w.d, out.du, prev.du, free_);
  blas::copy<>(w.r, w.r_prev);
  blas::copy<>(w.d, w.d_prev);
  return true;
}

bool TimeIntegrator::attempt(double h, Attempt& w) {
  exec::profiling::ScopedRegion region("time_step");
  w.start = system_.save();
  w.iterations = 0;
  w.max_substep_iterations = 0;
  w.linear_iterations = 0;
  w.dw_ext = w.dw_damp = 0.0;
  w.failed_substep = -1;
  w.why.clear();
  blas::copy<>(r_, w.r_prev);
  blas::copy<>(d_, w.d_prev);
  for (int k = 0; k < scheme_->substeps(); ++k)
    if (!solve_substep(k, h, w)) {
      system_.restore(*w.start);
      return false;
    }
  const Stage& end = w.stages.back();
  t_ += h;
  blas::copy<>(end.v, v_);
  blas::copy<>(end.a, a_);
  blas::copy<>(w.f, f_);
  blas::copy<>(w.d, d_);
  blas::copy<>(w.r, r_);
  system_.transport(end.du, v_, a_);
  mask(v_);
  mask(a_);
  return true;
}

bool TimeIntegrator::try_step(double h) {
  if (!initialized_) throw std::logic_error("TimeIntegrator: initialize() first");
  Attempt& w = *work_;
  const bool ok = attempt(h, w);
  totals_.newton_iterations += w.iterations;
  totals_.linear_iterations += w.linear_iterations;
  if (ok) {
    ++step_count_;
    ++totals_.steps;
    totals_.time = t_;
    totals_.smallest_step = std::min(totals_.smallest_step, h);
    totals_.largest_step = std::max(totals_.largest_step, h);
    record(h, w.iterations, pending_cuts_, w.dw_ext, w.dw_damp);
    pending_cuts_ = 0;
  } else {
    ++totals_.cuts;
    ++pending_cuts_;
    totals_.last_residuals = w.history;
  }
  return ok;
}

DynamicReport TimeIntegrator::advance_to(double t_end) {
  if (!initialized_) throw std::logic_error("TimeIntegrator: initialize() first");
  DynamicReport rep;
  const double nominal = options_.dt;
  const double eps = 1e-12 * nominal;
  int cuts_in_row = 0;
  Attempt& w = *work_;
  while (t_ < t_end - eps) {
    double h = h_;
    bool clipped = false;
    if (t_end - t_ <= h * (1.0 + 1e-9)) {
      h = t_end - t_;
      clipped = true;
    }
    const double t_start = t_;
    const bool ok = try_step(h);
    rep.newton_iterations += w.iterations;
    rep.linear_iterations += w.linear_iterations;
    if (ok) {
      if (clipped) t_ = t_end;  // no round-off sliver left for another step
      ++rep.steps;
      rep.smallest_step = std::min(rep.smallest_step, h);
      rep.largest_step = std::max(rep.largest_step, h);
      cuts_in_row = 0;
      easy_ = w.max_substep_iterations <= options_.stepping.easy_iterations ? easy_ + 1 : 0;
      if (easy_ >= options_.stepping.grow_after && h_ < nominal) {
        h_ = std::min(2.0 * h_, nominal);
        easy_ = 0;
      }
      continue;
    }
    ++rep.cuts;
    ++cuts_in_row;
    easy_ = 0;
    rep.last_residuals = w.history;
    rep.failed_time = totals_.failed_time = t_start;
    rep.failed_step = totals_.failed_step = h;
    if (cuts_in_row > options_.stepping.max_cuts) {
      std::ostringstream m;
      m.precision(12);
      m << scheme_->describe() << ": Newton failed in sub-step " << (w.failed_substep + 1) << "/"
        << scheme_->substeps()
        << " (to t = " << t_start + (w.failed_substep >= 0 ? w.sub.fraction : 1.0) * h
        << ") of the step from t = " << t_start << " with dt = " << scientific(h) << " after "
        << options_.stepping.max_cuts << " step cuts (nominal dt " << scientific(nominal)
        << "): " << w.why << "; relative residual history:";
      for (double x : w.history) m << " " << scientific(x);
      rep.message = m.str();
      totals_.message = rep.message;
      rep.time = t_;
      return rep;
    }
    h_ = 0.5 * h;
  }
  rep.completed = true;
  rep.time = t_;
  totals_.completed = true;
  return rep;
}

}  // namespace ctrfe::dynamics
