// SPDX-License-Identifier: MIT
#include "contact/tube_pair_static.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <sstream>

#include "core/exec/execution_space.hpp"
#include "core/solvers/increment_control.hpp"
#include "core/solvers/krylov.hpp"
#include "core/solvers/linear_operator.hpp"
#include "core/solvers/newton.hpp"
#include "core/solvers/preconditioners.hpp"
#include "core/solvers/sparse_direct.hpp"

namespace ctrfe::contact {

namespace {

using Vector = TubePairSystem::Vector;

/// The Euclidean norm, summed serially in index order (the Newton tests' values reproducible).
double norm2(const Vector& v) { return solvers::blas::norm2<exec::Serial>(v); }

/// The 5 x 5 diagonal blocks of the leading n x n part of A (n a multiple of 5).
exec::View<double***> nodal_blocks(const Eigen::SparseMatrix<double>& A, std::size_t n) {
  exec::View<double***> blocks("pair_static::blocks", n / 5, 5, 5);
  for (int c = 0; c < A.outerSize(); ++c)
    for (Eigen::SparseMatrix<double>::InnerIterator it(A, c); it; ++it) {
      const auto i = static_cast<std::size_t>(it.row()), j = static_cast<std::size_t>(it.col());
      if (i < n && j < n && i / 5 == j / 5) blocks(i / 5, i % 5, j % 5) += it.value();
    }
  return blocks;
}

/// saddle_minres' preconditioner: blockdiag(B_b^{-1}) on the displacement DOFs (B_b the nodal
/// blocks of K), 1 / s_j on multiplier j (SaddlePreconditioner). SPD.
class SaddleBlockPreconditioner final : public solvers::LinearOperator {
 public:
  SaddleBlockPreconditioner(const TubePairSystem& system, const Eigen::SparseMatrix<double>& A,
                            SaddlePreconditioner kind)
      : n_(system.dofs()),
        m_(system.multipliers()),
        nodal_(nodal_blocks(A, system.dofs())),
        inv_multiplier_(m_, 1.0),
        r_("saddle_pc::r", n_),
        z_("saddle_pc::z", n_) {
    const exec::View<double***>& inv = nodal_.inverse_blocks();
    for (const ContactPoint& p : system.contacts()) {
      if (!p.found) continue;
      const auto j =
          static_cast<std::size_t>(system.saddle_index(static_cast<std::size_t>(p.index)));
      if (!system.saddle_coupled(p)) continue;  // row -dlambda_j: scale 1
      double s = p.cf.w_lambda / p.cf.w_g;
      if (kind == SaddlePreconditioner::schur_diagonal)
        for (int b = 0; 5 * b < p.count; ++b) {
          const std::size_t node = p.dof[static_cast<std::size_t>(5 * b)] / 5;
          for (std::size_t d = 0; d < 5; ++d)
            for (std::size_t e = 0; e < 5; ++e)
              s += p.grad[static_cast<std::size_t>(5 * b) + d] * inv(node, d, e) *
                   p.grad[static_cast<std::size_t>(5 * b) + e];
        }
      inv_multiplier_[j] = 1.0 / s;
    }
  }
  std::size_t size() const override { return n_ + m_; }
  void apply(const Vector& r, const Vector& z) const override {
    solvers::check_conformant(*this, r, z, "SaddleBlockPreconditioner::apply");
    for (std::size_t k = 0; k < n_; ++k) r_(k) = r(k);
    nodal_.apply(r_, z_);
    for (std::size_t k = 0; k < n_; ++k) z(k) = z_(k);
    for (std::size_t j = 0; j < m_; ++j) z(n_ + j) = inv_multiplier_[j] * r(n_ + j);
  }

 private:
  std::size_t n_, m_;
  solvers::BlockJacobi<> nodal_;
  std::vector<double> inv_multiplier_;
  Vector r_, z_;  // workspace
};

bool is_saddle(TubePairLinearSolver s) {
  return s == TubePairLinearSolver::saddle_direct || s == TubePairLinearSolver::saddle_minres;
}

/// The Krylov solvers of a static solve, kept for the whole solve (their workspace is allocated
/// once).
struct KrylovSolvers {
  solvers::Cg<> cg;
  solvers::Minres<> minres;
};

/// One Newton linear solve (after evaluate(true) and residual): x = du (condensed) or
/// (du, dlambda) (saddle point), sized here. Returns false with `failure` set on failure.
bool linear_solve(TubePairSystem& system, const TubePairStaticOptions& o, const Vector& r,
                  Vector& x, TubePairStaticReport& rep, KrylovSolvers& kept, std::string& failure) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t n = system.dofs();
  bool ok = false;
  solvers::SolveResult res;
  bool krylov = false;
  try {
    if (!is_saddle(o.linear_solver)) {
      if (x.size() != n) x = Vector("pair_static::du", n);
      Vector b("pair_static::b", n);
      system.condensed_rhs(r, b);
      const Eigen::SparseMatrix<double> K = system.assemble();
      if (o.linear_solver == TubePairLinearSolver::direct) {
        ok = solvers::solve_cholmod_or_lu(K, b, x, failure);
      } else {
        // The assembled combined tangent as the operator (not matrix-free).
        const solvers::CsrOperator<> A{solvers::CsrOperator<>::Matrix(K)};
        const solvers::BlockJacobi<> M(A.block_diagonal(5));
        for (std::size_t k = 0; k < n; ++k) x(k) = 0.0;
        kept.cg.parameters() = o.krylov;
        res = kept.cg.solve(A, M, b, x);
        krylov = true;
      }
    } else {
      const std::size_t size = n + system.multipliers();
      x = Vector("pair_static::x", size);
      Vector b("pair_static::b", size);
      system.saddle_rhs(r, b);
      const Eigen::SparseMatrix<double> S = system.assemble_saddle();
      if (o.linear_solver == TubePairLinearSolver::saddle_direct) {
        solvers::SparseDirect direct(S, solvers::SparseDirectMethod::lu);
        direct.solve(b, x);
        ok = true;
        for (std::size_t i = 0; i < size; ++i) ok = ok && std::isfinite(x(i));
        if (!ok) failure = "saddle-point LU gave a non-finite solution";
      } else {
        const solvers::CsrOperator<> A{solvers::CsrOperator<>::Matrix(S)};
        const SaddleBlockPreconditioner M(system, S, o.saddle_preconditioner);
        kept.minres.parameters() = o.krylov;
        res = kept.minres.solve(A, M, b, x);
        krylov = true;
      }
    }
  } catch (const std::exception& e) {  // FactorizationError, PreconditionerError
    ok = false;
    failure = e.what();
  }
  if (krylov) {
    ok = res.converged;
    rep.krylov_iterations += static_cast<long>(res.iterations);
    rep.max_krylov_iterations =
        std::max(rep.max_krylov_iterations, static_cast<long>(res.iterations));
    if (!ok) failure = "Krylov: " + res.reason;
  }
  ++rep.linear_solves;
  rep.linear_seconds +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return ok;
}

/// Penalty law: the largest step in (0, 1] such that no open node (g > 0) goes below -limit in
/// the linearisation g + step G du.
double penalty_max_step(const TubePairSystem& system, const Vector& du, double limit) {
  double step = 1.0;
  for (const ContactPoint& p : system.contacts()) {
    if (!p.found || !(p.gap > 0.0)) continue;
    double dg = 0.0;
    for (int k = 0; k < p.count; ++k)
      dg += p.grad[static_cast<std::size_t>(k)] * du(p.dof[static_cast<std::size_t>(k)]);
    if (p.gap + dg < -limit) step = std::min(step, (p.gap + limit) / -dg);
  }
  return step;
}

/// The contact state of an iterate, node by node: the largest |w|, the least gap, and the nodes
/// with candidate faces but no contact point.
std::string contact_diagnosis(const TubePairSystem& system, double active_threshold) {
  const ContactSummary s = system.summary(active_threshold);
  const std::vector<ContactPoint>& cp = system.contacts();
  std::ostringstream m;
  if (s.worst_constraint >= 0)
    m << "; largest |w| at " << describe(cp[static_cast<std::size_t>(s.worst_constraint)]);
  if (s.closest >= 0) m << "; least gap at " << describe(cp[static_cast<std::size_t>(s.closest)]);
  if (s.unprojected > 0)
    m << "; " << s.unprojected << " nodes with candidate faces but no contact point (first: "
      << describe(cp[static_cast<std::size_t>(s.first_unprojected)]) << ")";
  return m.str();
}

/// One load level's Newton problem: the residual with the contact forces and the constraint
/// functions, the step kept inside the barrier (fraction to the boundary, then halved while the
/// new state penetrates) or, for the penalty law, limited in depth.
class PairLoadLevel final : public solvers::NewtonProblem {
 public:
  PairLoadLevel(TubePairSystem& system, const TubePairStaticOptions& o, TubePairStaticReport& rep)
      : system_(system),
        o_(o),
        rep_(rep),
        saddle_(is_saddle(o.linear_solver)),
        penalty_(system.options().law == ContactLaw::penalty),
        f_ext_("pair_static::f_ext", system.dofs()),
        r_("pair_static::r", system.dofs()),
        du_("pair_static::du", system.dofs()) {}
  const Vector& f_ext() const { return f_ext_; }

  bool evaluate(solvers::NewtonMeasure& m) override {
    system_.evaluate(true);
    system_.residual(f_ext_, r_);
    m.norm = norm2(r_);
    m.scale = rep_.force_scale;
    m.constraint = system_.summary(o_.active_threshold).max_constraint;
    return true;
  }
  bool converged(const solvers::NewtonMeasure& m) override {
    return m.relative() <= o_.tolerance && m.constraint <= o_.constraint_tolerance;
  }
  bool solve(std::string& why) override {
    return linear_solve(system_, o_, r_, du_, rep_, krylov_, why);
  }
  double admissible_step() override {
    // Penalty: penetration is the law; only limit how deep an open node goes in one step.
    if (penalty_) return penalty_max_step(system_, du_, o_.penalty_step_limit);
    // Fraction to the boundary: no open gap closes by more than (1 - keep) of itself in the
    // linearisation.
    return o_.keep_fraction >= 0.0 ? system_.max_step(du_, o_.keep_fraction) : 1.0;
  }
  int search_halvings(const solvers::NewtonMeasure& /*m*/) override {
    // Then backtrack while the true gaps show a penetration the state had not.
    searching_ =
        !penalty_ && o_.keep_fraction >= 0.0 && system_.summary(o_.active_threshold).min_gap > 0.0;
    return searching_ ? o_.max_backtracks : 0;
  }
  void place(double step) override {
    if (!searching_) {
      apply_step(step);
      return;
    }
    if (placed_)
      system_.restore(before_);
    else
      before_ = system_.save();
    placed_ = true;
    apply_step(step);
    system_.update_contacts();
  }
  bool acceptable(double /*step*/, const solvers::NewtonMeasure& /*m*/) override {
    return system_.summary(o_.active_threshold).min_gap > 0.0;
  }
  void commit(double step) override {
    placed_ = false;
    rep_.min_step = std::min(rep_.min_step, step);
  }

 private:
  // The step: du (condensed) or (du, dlambda) (saddle point) scaled by `step`.
  void apply_step(double step) {
    if (saddle_)
      system_.update_saddle(du_, step);
    else
      system_.update(du_, step);
  }

  TubePairSystem& system_;
  const TubePairStaticOptions& o_;
  TubePairStaticReport& rep_;
  bool saddle_, penalty_;
  Vector f_ext_, r_, du_;
  KrylovSolvers krylov_;
  TubePairSystem::State before_;
  bool placed_ = false, searching_ = false;
};

}  // namespace

TubePairStaticReport solve_tube_pair_static(TubePairSystem& system,
                                            const std::function<void(double, const Vector&)>& load,
                                            const std::function<void(double)>& prescribe,
                                            const TubePairStaticOptions& options) {
  TubePairStaticReport rep;
  PairLoadLevel level(system, options, rep);
  double scale = options.force_scale;
  if (!(scale > 0.0)) {
    load(0.0, level.f_ext());
    scale = norm2(level.f_ext());
    load(1.0, level.f_ext());
    scale = std::max(scale, norm2(level.f_ext()));
    if (!(scale > 0.0)) scale = 1.0;
  }
  rep.force_scale = scale;
  const solvers::NewtonSettings newton{.max_iterations = options.max_iterations};
  solvers::IncrementControl control(1.0 / options.load_steps,
                                    solvers::StepControl{.max_cuts = options.max_cuts,
                                                         .easy_iterations = options.grow_iterations,
                                                         .grow_after = 1});
  solvers::NewtonOutcome outcome;
  const auto started = std::chrono::steady_clock::now();
  double mu = 0.0, target = 0.0;
  std::string contact_state;
  const solvers::PathOutcome path =
      solvers::follow_path(control, 0.0, 1.0, [&](double dmu, bool last, int& iterations) {
        target = last ? 1.0 : mu + dmu;
        const TubePairSystem::State saved = system.save();
        if (prescribe) prescribe(target);
        load(target, level.f_ext());
        solvers::newton_iterate(level, newton, outcome);
        rep.iterations += outcome.iterations;
        rep.last_residuals = outcome.residuals;
        rep.last_constraints = outcome.constraints;
        iterations = outcome.iterations;
        const auto report = [&](bool accepted) {
          if (!options.on_step) return;
          options.on_step(TubePairStaticStep{
              .load_factor = target,
              .accepted = accepted,
              .iterations = outcome.iterations,
              .cuts = rep.cuts,
              .residual = outcome.residuals.empty() ? 0.0 : outcome.residuals.back(),
              .active = system.summary(options.active_threshold).active,
              .seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started)
                             .count()});
        };
        if (outcome.converged) {
          mu = target;
          ++rep.load_steps;
          rep.iterations_per_step.push_back(outcome.iterations);
          report(true);
          return true;
        }
        contact_state = contact_diagnosis(system, options.active_threshold);
        ++rep.cuts;
        report(false);
        system.restore(saved);
        return false;
      });
  rep.converged = path.completed;
  rep.load_factor = path.completed ? 1.0 : mu;
  if (!path.completed) {
    std::ostringstream m;
    m << "Newton failed (" << outcome.why << ") at load factor " << target << ", iteration "
      << outcome.iterations << ", after " << options.max_cuts
      << " step cuts in a row (last increment " << path.failed_step << "); residual history:";
    for (double h : outcome.residuals) m << " " << h;
    m << "; max |w| history:";
    for (double h : outcome.constraints) m << " " << h;
    m << contact_state;
    rep.message = m.str();
    system.evaluate(false);
  }
  rep.contact = system.summary(options.active_threshold);
  return rep;
}

}  // namespace ctrfe::contact
