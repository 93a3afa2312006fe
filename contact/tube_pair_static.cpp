// SPDX-License-Identifier: MIT
#include "contact/tube_pair_static.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <sstream>

#include "core/exec/execution_space.hpp"
#include "core/solvers/krylov.hpp"
#include "core/solvers/linear_operator.hpp"
#include "core/solvers/preconditioners.hpp"
#include "core/solvers/sparse_direct.hpp"

namespace ctrfe::contact {

namespace {

using Vector = TubePairSystem::Vector;

/// The Euclidean norm, summed serially in index order (the Newton tests' values reproducible).
double norm2(const Vector& v) { return solvers::blas::norm2<exec::Serial>(v); }

/// K du = b by CHOLMOD, LU where K is not positive definite. False if both fail or du is not
/// finite.
bool direct_solve(const Eigen::SparseMatrix<double>& K, const Vector& b, const Vector& du) {
  for (auto method : {solvers::SparseDirectMethod::cholmod, solvers::SparseDirectMethod::lu}) {
    try {
      solvers::SparseDirect direct(K, method);
      direct.solve(b, du);
      bool finite = true;
      for (std::size_t i = 0; i < du.size(); ++i) finite = finite && std::isfinite(du(i));
      if (finite) return true;
    } catch (const solvers::FactorizationError&) {
      // not positive definite: try LU
    }
  }
  return false;
}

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

/// One Newton linear solve (after evaluate(true) and residual): x = du (condensed) or
/// (du, dlambda) (saddle point), sized here. Returns false with `failure` set on failure.
bool linear_solve(TubePairSystem& system, const TubePairStaticOptions& o, const Vector& r,
                  Vector& x, TubePairStaticReport& rep, std::string& failure) {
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
        ok = direct_solve(K, b, x);
        if (!ok) failure = "linear solve failed (CHOLMOD and LU)";
      } else {
        // The assembled combined tangent as the operator (not matrix-free).
        const solvers::CsrOperator<> A{solvers::CsrOperator<>::Matrix(K)};
        const solvers::BlockJacobi<> M(A.block_diagonal(5));
        for (std::size_t k = 0; k < n; ++k) x(k) = 0.0;
        solvers::Cg<> cg(o.krylov);
        res = cg.solve(A, M, b, x);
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
        solvers::Minres<> minres(o.krylov);
        res = minres.solve(A, M, b, x);
        krylov = true;
      }
    }
  } catch (const std::exception& e) {  // FactorizationError, PreconditionerError
    ok = false;
    failure = std::string("linear solve failed: ") + e.what();
  }
  if (krylov) {
    ok = res.converged;
    rep.krylov_iterations += static_cast<long>(res.iterations);
    rep.max_krylov_iterations =
        std::max(rep.max_krylov_iterations, static_cast<long>(res.iterations));
    if (!ok) failure = "Krylov solve failed: " + res.reason;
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

}  // namespace

TubePairStaticReport solve_tube_pair_static(TubePairSystem& system,
                                            const std::function<void(double, const Vector&)>& load,
                                            const std::function<void(double)>& prescribe,
                                            const TubePairStaticOptions& options) {
  TubePairStaticReport rep;
  const std::size_t n = system.dofs();
  Vector f_ext("pair_static::f_ext", n), r("pair_static::r", n), du("pair_static::du", n);
  const bool saddle = is_saddle(options.linear_solver);
  const bool penalty_law = system.options().law == ContactLaw::penalty;
  // The step: du (condensed) or (du, dlambda) (saddle point) scaled by `step`.
  auto apply_step = [&](double step) {
    if (saddle)
      system.update_saddle(du, step);
    else
      system.update(du, step);
  };
  double scale = options.force_scale;
  if (!(scale > 0.0)) {
    load(0.0, f_ext);
    scale = norm2(f_ext);
    load(1.0, f_ext);
    scale = std::max(scale, norm2(f_ext));
    if (!(scale > 0.0)) scale = 1.0;
  }
  rep.force_scale = scale;
  double mu = 0.0, dmu = 1.0 / options.load_steps;
  std::string failure;
  while (mu < 1.0 - 1e-14) {
    const double target = std::min(1.0, mu + dmu);
    const TubePairSystem::State saved = system.save();
    if (prescribe) prescribe(target);
    load(target, f_ext);
    std::vector<double> history, constraints;
    bool ok = false;
    int it = 0;
    failure.clear();
    for (; it <= options.max_iterations; ++it) {
      system.evaluate(true);
      system.residual(f_ext, r);
      const double res = norm2(r) / scale;
      const double wmax = system.summary(options.active_threshold).max_constraint;
      history.push_back(res);
      constraints.push_back(wmax);
      if (!std::isfinite(res) || !std::isfinite(wmax)) {
        failure = "non-finite residual";
        break;
      }
      if (res <= options.tolerance && wmax <= options.constraint_tolerance) {
        ok = true;
        break;
      }
      if (it == options.max_iterations) {
        failure = "iteration limit";
        break;
      }
      if (!linear_solve(system, options, r, du, rep, failure)) break;
      if (penalty_law) {
        // Penalty: penetration is the law; only limit how deep an open node goes in one step.
        const double step = penalty_max_step(system, du, options.penalty_step_limit);
        apply_step(step);
        rep.min_step = std::min(rep.min_step, step);
        continue;
      }
      // Fraction to the boundary: no open gap closes by more than (1 - keep) of itself in the
      // linearisation; then backtrack while the true gaps show a penetration the state had not.
      double step = options.keep_fraction >= 0.0 ? system.max_step(du, options.keep_fraction) : 1.0;
      const double g_before = system.summary(options.active_threshold).min_gap;
      if (options.keep_fraction >= 0.0 && g_before > 0.0) {
        const TubePairSystem::State before = system.save();
        for (int ls = 0;; ++ls) {
          apply_step(step);
          system.update_contacts();
          if (system.summary(options.active_threshold).min_gap > 0.0 ||
              ls == options.max_backtracks)
            break;
          system.restore(before);
          step *= 0.5;
        }
      } else {
        apply_step(step);
      }
      rep.min_step = std::min(rep.min_step, step);
    }
    rep.iterations += it;
    rep.last_residuals = history;
    rep.last_constraints = constraints;
    if (ok) {
      mu = target;
      ++rep.load_steps;
      rep.iterations_per_step.push_back(it);
      if (it <= options.grow_iterations) dmu = std::min(2.0 * dmu, 1.0 / options.load_steps);
      continue;
    }
    const std::string contact_state = contact_diagnosis(system, options.active_threshold);
    system.restore(saved);
    if (++rep.cuts > options.max_cuts) {
      std::ostringstream m;
      m << "Newton failed (" << failure << ") at load factor " << target << ", iteration " << it
        << ", after " << options.max_cuts << " step cuts (last increment " << dmu
        << "); residual history:";
      for (double h : history) m << " " << h;
      m << "; max |w| history:";
      for (double h : constraints) m << " " << h;
      m << contact_state;
      rep.message = m.str();
      rep.load_factor = mu;
      system.evaluate(false);
      rep.contact = system.summary(options.active_threshold);
      return rep;
    }
    dmu *= 0.5;
  }
  rep.converged = true;
  rep.load_factor = 1.0;
  rep.contact = system.summary(options.active_threshold);
  return rep;
}

}  // namespace ctrfe::contact
