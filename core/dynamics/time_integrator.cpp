// SPDX-License-Identifier: MIT
#include "core/dynamics/time_integrator.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "core/exec/parallel.hpp"
#include "core/exec/profiling.hpp"
#include "core/solvers/newton.hpp"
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
  // The last sub-step's Newton iteration (the failed one's diagnosis: why, residual history).
  solvers::NewtonOutcome newton;
  int failed_substep = -1;
  // The fraction of delta = guess - previous stage's du that the sub-step's first iterate holds
  // (0 when the guess is that du): where the guess is rejected, Newton moves back towards it.
  double guess_fraction = 0.0;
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
      work_(std::make_unique<Attempt>()),
      cg_(options.krylov),
      minres_(options.krylov),
      gmres_(options.krylov) {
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
  control_.emplace(options_.dt, options_.stepping);
  newton_settings_ = solvers::NewtonSettings{.max_iterations = options_.newton.max_iterations,
                                             .max_backtracks = options_.newton.max_backtracks};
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
  control_.emplace(options_.dt, options_.stepping);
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
    SparseMatrix k;
    {
      exec::profiling::ScopedRegion assembly("assemble");
      k = assemble_effective(system_, c, free_, m_assembled_, c_assembled_);
    }
    exec::profiling::ScopedRegion factor("factor_solve");
    return solvers::solve_cholmod_or_lu(k, rhs, x, why);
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
          res = cg_.solve(op, m, rhs, x);
        else
          res = minres_.solve(op, m, rhs, x);
        break;
      }
      case LinearSolver::cg_block_jacobi:
      case LinearSolver::minres_block_jacobi: {
        const solvers::BlockJacobi<> m(effective_blocks());
        if (options_.linear_solver == LinearSolver::cg_block_jacobi)
          res = cg_.solve(op, m, rhs, x);
        else
          res = minres_.solve(op, m, rhs, x);
        break;
      }
      case LinearSolver::gmres_block_jacobi: {
        const solvers::BlockJacobi<> m(
            effective_blocks(),
            solvers::BlockJacobiParameters{.factorization = solvers::BlockFactorization::lu});
        res = gmres_.solve(op, m, rhs, x);
        break;
      }
      case LinearSolver::cg_two_level: {
        const solvers::LinearOperator* m =
            system_.effective_preconditioner(c.mass, c.damping, c.stiffness);
        if (!m) {
          why = "cg_two_level: the system has no preconditioner of its own";
          return false;
        }
        res = cg_.solve(op, *m, rhs, x);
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

/// One sub-step's Newton problem on the effective system (paper eq. 13): the increment du from
/// the step start is the unknown, R the weighted balance divided by (1 - alpha_f) and masked, its
/// scale the largest of the forces that balance in it (the file comment of the header).
class TimeIntegrator::SubStepProblem final : public solvers::NewtonProblem {
 public:
  SubStepProblem(TimeIntegrator& in, Attempt& w, double t_k, const EffectiveCoefficients& c,
                 double w_a, double w_an, double w_n, double known_scale)
      : in_(in),
        w_(w),
        s_(w.sub),
        nw_(in.options_.newton),
        t_k_(t_k),
        c_(c),
        w_a_(w_a),
        w_an_(w_an),
        w_n_(w_n),
        known_scale_(known_scale) {}

  bool evaluate(solvers::NewtonMeasure& m) override {
    if (!residual(w_.du, true, m.norm, m.scale)) return false;
    m.constraint = in_.system_.constraint_residual();
    m.norm = std::hypot(m.norm, m.constraint);
    return true;
  }
  std::string rejection() const override { return in_.system_.rejection(); }
  bool converged(const solvers::NewtonMeasure& m) override {
    const bool stalled = m.norm <= nw_.floor_tolerance * m.scale && m.norm > 0.5 * previous_norm_;
    previous_norm_ = m.norm;
    // A small correction or a stall says nothing of the system's own equations (their
    // unknowns are not in the correction): those must hold to the tolerance in any case.
    if (m.constraint > nw_.tolerance * m.scale + nw_.absolute_tolerance) return false;
    return m.norm <= nw_.tolerance * m.scale + nw_.absolute_tolerance ||
           last_correction_ <= nw_.increment_tolerance * masked_norm(w_.du, in_.free_) || stalled;
  }
  bool solve(std::string& why) override {
    blas::scale<>(-1.0, w_.res, w_.rhs);
    if (!in_.linear_solve(c_, w_.rhs, w_.delta, why)) return false;
    in_.mask(w_.delta);
    return true;
  }
  double admissible_step() override {
    // The system's feasible fraction (a barrier's gaps kept open), 1 for most.
    return std::clamp(in_.system_.admissible_step(w_.delta), 0.0, 1.0);
  }
  int search_halvings(const solvers::NewtonMeasure& /*m*/) override {
    return nw_.line_search ? 4 : 0;
  }
  void place(double step) override {
    if (!nw_.line_search) return;  // the admissible step is taken: commit moves du
    blas::copy<>(w_.du, w_.du_trial);
    blas::axpy<>(step, w_.delta, w_.du_trial);
  }
  bool acceptable(double /*step*/, const solvers::NewtonMeasure& m) override {
    double tn = 0.0, ts = 0.0;
    if (!residual(w_.du_trial, false, tn, ts)) return false;
    tn = std::hypot(tn, in_.system_.constraint_residual());
    return std::isfinite(tn) && tn < m.norm;
  }
  void commit(double step) override {
    blas::axpy<>(step, w_.delta, w_.du);
    last_correction_ = step * masked_norm(w_.delta, in_.free_);
    held_ = step;
    in_.system_.follow_correction(w_.delta, held_);
  }
  void retreat(double step) override {
    blas::axpy<>(-step, w_.delta, w_.du);
    last_correction_ = step * masked_norm(w_.delta, in_.free_);
    held_ = std::max(0.0, held_ - step);
    in_.system_.follow_correction(w_.delta, held_);
  }
  double guess_fraction() const override { return w_.guess_fraction; }

 private:
  /// R(du) at the system's current iterate; false if the system rejects the configuration.
  bool residual(const Vector& du, bool with_tangent, double& norm, double& scale) {
    SecondOrderSystem& system = in_.system_;
    const RayleighDamping& ray = in_.options_.rayleigh;
    system.set_increment(*w_.start, du);
    system.set_time(t_k_);
    if (!system.evaluate(with_tangent || ray.beta != 0.0)) return false;
    system.internal_force(w_.f);
    system.external_force(t_k_, w_.r);
    {
      const Vector a = w_.a, v = w_.v, ak = s_.a_known, vk = s_.v_known, d = du;
      const double ka = s_.k_a, kv = s_.k_v;
      exec::parallel_for(
          "dyn::rates", exec::RangePolicy<>(0, in_.n_),
          CTRFE_LAMBDA(a, v, ak, vk, d, ka, kv)(std::size_t i) {
            a(i) = ka * d(i) + ak(i);
            v(i) = kv * d(i) + vk(i);
          });
    }
    in_.mask(w_.a);
    in_.mask(w_.v);
    blas::fill<>(0.0, w_.d);
    if (system.has_damping()) system.damping_force(w_.v, w_.d);
    if (ray.alpha != 0.0) {
      system.apply(Operator::mass, w_.v, w_.tmp);
      blas::axpy<>(ray.alpha, w_.tmp, w_.d);
    }
    if (ray.beta != 0.0) {
      system.apply(Operator::stiffness, w_.v, w_.tmp);
      blas::axpy<>(ray.beta, w_.tmp, w_.d);
    }
    system.apply(Operator::mass, w_.a, w_.ma);
    {
      const Vector res = w_.res, ma = w_.ma, man = w_.ma_n, d = w_.d, f = w_.f, r = w_.r,
                   dn = in_.d_, fn = in_.f_, rn = in_.r_;
      const bool with_n = s_.alpha_f != 0.0, with_an = s_.alpha_m != 0.0;
      const double w_a = w_a_, w_an = w_an_, w_n = w_n_;
      exec::parallel_for(
          "dyn::residual", exec::RangePolicy<>(0, in_.n_),
          CTRFE_LAMBDA(res, ma, man, d, f, r, dn, fn, rn, with_n, with_an, w_a, w_an,
                       w_n)(std::size_t i) {
            double x = w_a * ma(i) + d(i) + f(i) - r(i);
            if (with_an) x += w_an * man(i);
            if (with_n) x += w_n * (dn(i) + fn(i) - rn(i));
            res(i) = x;
          });
    }
    in_.mask(w_.res);
    const Vector& free = in_.free_;
    norm = masked_norm(w_.res, free);
    system.apply(Operator::mass, du, w_.tmp);
    scale = std::max({masked_norm(w_.f, free), masked_norm(w_.r, free), masked_norm(w_.ma, free),
                      masked_norm(w_.d, free), w_a_ * s_.k_a * masked_norm(w_.tmp, free),
                      known_scale_});
    return true;
  }

  TimeIntegrator& in_;
  Attempt& w_;
  const SubStep& s_;
  const NewtonOptions& nw_;
  double t_k_;
  EffectiveCoefficients c_;
  double w_a_, w_an_, w_n_, known_scale_;
  double last_correction_ = std::numeric_limits<double>::infinity();
  double previous_norm_ = std::numeric_limits<double>::infinity();
  double held_ = w_.guess_fraction;  // the fraction of delta the iterate holds
};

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
    w.guess_fraction = masked_norm(w.delta, free_) > 0.0 ? admissible : 0.0;
    system_.follow_correction(w.delta, w.guess_fraction);
  }

  SubStepProblem problem(*this, w, t_k, c, w_a, w_an, w_n, known_scale);
  solvers::newton_iterate(problem, newton_settings_, w.newton);
  w.iterations += w.newton.iterations;
  if (!w.newton.converged) {
    w.failed_substep = k;
    return false;
  }
  w.max_substep_iterations = std::max(w.max_substep_iterations, w.newton.iterations);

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
  blas::copy<>(r_, w.r_prev);
  blas::copy<>(d_, w.d_prev);
  for (int k = 0; k < scheme_->substeps(); ++k)
    if (!solve_substep(k, h, w)) {
      system_.restore(*w.start);
      return false;
    }
  if (accept_step && !accept_step(h)) {
    w.newton.why = "the step's acceptance test (accept_step) rejected its end state";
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
    totals_.last_residuals = w.newton.residuals;
    totals_.last_failure = w.newton.why;
  }
  return ok;
}

DynamicReport TimeIntegrator::advance_to(double t_end) {
  if (!initialized_) throw std::logic_error("TimeIntegrator: initialize() first");
  DynamicReport rep;
  Attempt& w = *work_;
  const solvers::PathOutcome path =
      solvers::follow_path(*control_, t_, t_end, [&](double h, bool last, int& iterations) {
        const double t_start = t_;
        const bool ok = try_step(h);
        rep.newton_iterations += w.iterations;
        rep.linear_iterations += w.linear_iterations;
        iterations = w.max_substep_iterations;
        if (ok) {
          if (last) t_ = t_end;  // no round-off sliver left for another step
          ++rep.steps;
          rep.smallest_step = std::min(rep.smallest_step, h);
          rep.largest_step = std::max(rep.largest_step, h);
          return true;
        }
        ++rep.cuts;
        rep.last_residuals = w.newton.residuals;
        rep.failed_time = totals_.failed_time = t_start;
        rep.failed_step = totals_.failed_step = h;
        return false;
      });
  rep.time = t_;
  if (path.completed) {
    rep.completed = totals_.completed = true;
    return rep;
  }
  const double h = path.failed_step, t_start = t_;
  std::ostringstream m;
  m.precision(12);
  if (w.failed_substep >= 0)
    m << scheme_->describe() << ": Newton failed in sub-step " << (w.failed_substep + 1) << "/"
      << scheme_->substeps() << " (to t = " << t_start + w.sub.fraction * h << ")";
  else
    m << scheme_->describe() << ": converged but rejected";
  m << " of the step from t = " << t_start << " with dt = " << scientific(h) << " after "
    << options_.stepping.max_cuts << " step cuts (nominal dt " << scientific(options_.dt)
    << "): " << w.newton.why << "; relative residual history:";
  for (double x : w.newton.residuals) m << " " << scientific(x);
  rep.message = totals_.message = m.str();
  return rep;
}

}  // namespace ctrfe::dynamics
