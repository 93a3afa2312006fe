// SPDX-License-Identifier: MIT
#include "kernels/shell/static_solver.hpp"

#include <cmath>
#include <memory>
#include <sstream>

#include "core/exec/profiling.hpp"
#include "core/solvers/increment_control.hpp"
#include "core/solvers/newton.hpp"
#include "core/solvers/preconditioners.hpp"
#include "core/solvers/sparse_direct.hpp"

namespace ctrfe::kernels {

namespace {

using Vector = ShellSystem::Vector;

/// du = -K^{-1} r by the sparse direct solver (CHOLMOD, LU past a limit point).
bool direct_solve(const ShellSystem& system, const Vector& r, const Vector& du, std::string& why) {
  exec::profiling::ScopedRegion region("linear_solve");
  Vector rhs("static::minus_r", r.size());
  for (std::size_t i = 0; i < r.size(); ++i) rhs(i) = -r(i);
  return solvers::solve_cholmod_or_lu(system.assemble(), rhs, du, why);
}

/// The Krylov solvers of a static solve and their preconditioner, kept for the whole solve: the
/// solvers' workspace is allocated once, and the rod two-level preconditioner's sparsity patterns
/// and coarse symbolic factorisation do not change between Newton iterations (only the values are
/// refilled).
struct KrylovSolvers {
  solvers::Cg<> cg;
  solvers::Minres<> minres;
  std::unique_ptr<RodTwoLevelPreconditioner> rod;
  Vector rhs;
};

/// du = -K^{-1} r by preconditioned Krylov on the matrix-free tangent; records the iterations.
bool krylov_solve(const ShellSystem& system, const StaticOptions& o, const Vector& r,
                  const Vector& du, StaticReport& rep, KrylovSolvers& k) {
  exec::profiling::ScopedRegion region("linear_solve");
  const ShellTangentOperator K(system);
  if (k.rhs.size() != r.size()) k.rhs = Vector("static::minus_r", r.size());
  for (std::size_t i = 0; i < r.size(); ++i) {
    k.rhs(i) = -r(i);
    du(i) = 0.0;
  }
  k.cg.parameters() = o.krylov;
  k.minres.parameters() = o.krylov;
  solvers::SolveResult res;
  if (o.linear_solver == LinearSolverKind::cg_two_level) {
    {
      exec::profiling::ScopedRegion setup("preconditioner");
      if (k.rod) {
        k.rod->update();
      } else {
        k.rod = std::make_unique<RodTwoLevelPreconditioner>(system, o.two_level);
      }
    }
    res = k.cg.solve(K, *k.rod, k.rhs, du);
  } else {
    const exec::View<double***> blocks = system.block_diagonal();
    if (o.linear_solver == LinearSolverKind::cg_jacobi) {
      res = k.cg.solve(K, solvers::Jacobi<>(diagonal_of_blocks(blocks)), k.rhs, du);
    } else {
      const solvers::BlockJacobi<> M(blocks);
      res = o.linear_solver == LinearSolverKind::minres_block_jacobi
                ? k.minres.solve(K, M, k.rhs, du)
                : k.cg.solve(K, M, k.rhs, du);
    }
  }
  rep.linear_iterations.push_back(static_cast<long>(res.iterations));
  return res.converged;
}

/// One load level's Newton problem: f_int(u) - lambda f_ext = 0 with the residual scaled by
/// ||f_ext(1)||, and the optional backtracking on ||r||.
class LoadLevel final : public solvers::NewtonProblem {
 public:
  LoadLevel(ShellSystem& system, const StaticOptions& o, StaticReport& rep, double scale)
      : system_(system),
        o_(o),
        rep_(rep),
        scale_(scale),
        f_ext_("static::f_ext", system.dofs()),
        r_("static::r", system.dofs()),
        du_("static::du", system.dofs()),
        trial_("static::trial", system.dofs()) {}
  const Vector& f_ext() const { return f_ext_; }

  bool evaluate(solvers::NewtonMeasure& m) override {
    system_.evaluate(true);
    system_.residual(f_ext_, r_);
    m.norm = solvers::blas::norm2<>(r_);
    m.scale = scale_;
    return true;
  }
  bool converged(const solvers::NewtonMeasure& m) override { return m.relative() <= o_.tolerance; }
  bool solve(std::string& why) override {
    if (o_.linear_solver == LinearSolverKind::direct) return direct_solve(system_, r_, du_, why);
    const bool ok = krylov_solve(system_, o_, r_, du_, rep_, krylov_);
    if (!ok) why = "Krylov solve did not converge";
    return ok;
  }
  int search_halvings(const solvers::NewtonMeasure& /*m*/) override {
    return o_.line_search ? 4 : 0;
  }
  void place(double step) override {
    if (placed_) {
      system_.restore(before_);
    } else if (o_.line_search) {
      before_ = system_.save();
    }
    placed_ = true;
    for (std::size_t i = 0; i < du_.size(); ++i) trial_(i) = step * du_(i);
    system_.update(trial_);
  }
  bool acceptable(double /*step*/, const solvers::NewtonMeasure& m) override {
    system_.evaluate(false);
    system_.residual(f_ext_, r_);
    return solvers::blas::norm2<>(r_) / scale_ < m.relative();
  }
  void commit(double /*step*/) override { placed_ = false; }

 private:
  ShellSystem& system_;
  const StaticOptions& o_;
  StaticReport& rep_;
  double scale_;
  Vector f_ext_, r_, du_, trial_;
  ShellSystem::State before_;
  bool placed_ = false;
  KrylovSolvers krylov_;
};

}  // namespace

StaticReport solve_static(ShellSystem& system,
                          const std::function<void(double, const Vector&)>& load,
                          const std::function<void(double)>& prescribe,
                          const StaticOptions& options) {
  StaticReport rep;
  Vector f_one("static::f_ext", system.dofs());
  load(1.0, f_one);
  // Absolute when there is no applied load.
  LoadLevel level(system, options, rep, std::max(solvers::blas::norm2<>(f_one), 1.0));
  const solvers::NewtonSettings newton{.max_iterations = options.max_iterations};
  // A load step that converges in at most 4 iterations doubles the next one.
  solvers::IncrementControl control(
      1.0 / options.load_steps,
      solvers::StepControl{.max_cuts = options.max_cuts, .easy_iterations = 4, .grow_after = 1});
  solvers::NewtonOutcome outcome;
  double lambda = 0.0, target = 0.0;
  const solvers::PathOutcome path =
      solvers::follow_path(control, 0.0, 1.0, [&](double dlambda, bool last, int& iterations) {
        target = last ? 1.0 : lambda + dlambda;
        const ShellSystem::State saved = system.save();
        if (prescribe) prescribe(target);
        load(target, level.f_ext());
        solvers::newton_iterate(level, newton, outcome);
        rep.iterations += outcome.iterations;
        rep.last_residuals = outcome.residuals;
        iterations = outcome.iterations;
        if (outcome.converged) {
          lambda = target;
          ++rep.load_steps;
          rep.iterations_per_step.push_back(outcome.iterations);
          return true;
        }
        system.restore(saved);
        ++rep.cuts;
        return false;
      });
  rep.converged = path.completed;
  rep.load_factor = path.completed ? 1.0 : lambda;
  if (!path.completed) {
    std::ostringstream m;
    m << "Newton failed (" << outcome.why << ") at load factor " << target << " after "
      << options.max_cuts << " step cuts in a row (last increment " << path.failed_step
      << "); residual history:";
    for (double h : outcome.residuals) m << " " << h;
    rep.message = m.str();
  }
  return rep;
}

}  // namespace ctrfe::kernels
