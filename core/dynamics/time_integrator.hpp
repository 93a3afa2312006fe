// SPDX-License-Identifier: MIT
#pragma once
/// @file time_integrator.hpp
/// The driver: steps a SecondOrderSystem through time with a Scheme, a Newton iteration on the
/// effective system (paper eq. 13) in every sub-step, the linear solves by core/solvers (sparse
/// direct on the assembled K_eff, or CG / MINRES / GMRES on the matrix-free K_eff with a Jacobi or
/// nodal block-Jacobi preconditioner), and adaptive stepping: a step any of whose sub-steps fails
/// to converge is restored and retried at half the size, up to max_cuts times in a row, and the
/// step doubles back towards the nominal one after easy steps. Energies and counts go into an
/// in-memory time series for a results writer.
///
/// Newton convergence, per sub-step: ||R|| <= tolerance * scale + absolute_tolerance, or the
/// last correction below increment_tolerance ||du||. R is the residual of the weighted balance
/// (schemes.hpp) divided by (1 - alpha_f), masked; scale is the largest of the forces that
/// balance in it: ||f||, ||r||, ||M a||, ||C v|| at the iterate, the two parts k_a ||M du|| and
/// ||M a_known|| of the inertia and the step-start forces f_n, r_n, C v_n. So the test is
/// relative and means the same for a free-flying and a loaded structure, and its floor is the
/// rounding of the largest term (at a zero crossing f, r and M a all vanish while the parts of
/// the inertia do not; when a large step kills the motion, f(u_n + du) is small while f_n is
/// not). A non-finite residual, a rejected configuration (evaluate returned false) or a failed
/// linear solve ends the iteration at once.

#include <cstddef>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/dynamics/effective_operator.hpp"
#include "core/dynamics/schemes.hpp"
#include "core/dynamics/second_order_system.hpp"
#include "core/solvers/increment_control.hpp"
#include "core/solvers/krylov.hpp"
#include "core/solvers/newton.hpp"

namespace ctrfe::dynamics {

enum class LinearSolver {
  direct,               ///< SparseDirect on the assembled K_eff: CHOLMOD, LU if not SPD
  cg_jacobi,            ///< CG, point Jacobi (K_eff SPD)
  cg_block_jacobi,      ///< CG, nodal block Jacobi (K_eff SPD)
  minres_jacobi,        ///< MINRES, point Jacobi (K_eff symmetric, maybe indefinite)
  minres_block_jacobi,  ///< MINRES, nodal block Jacobi
  gmres_block_jacobi,   ///< GMRES, nodal block Jacobi with LU blocks (anything non-singular)
  cg_two_level,         ///< CG, the system's own preconditioner (effective_preconditioner)
};
const char* to_string(LinearSolver s);

/// Rayleigh damping C = alpha M + beta K(u), on top of the system's own C if it has one. The
/// K(u) is the tangent at the iterate; its derivative with u is left out of K_eff (as usual).
struct RayleighDamping {
  double alpha = 0.0;  ///< [1/s]
  double beta = 0.0;   ///< [s]
};

enum class Predictor {
  constant_velocity,  ///< du of a sub-step starts at the previous stage's du + (dt_k) v_{k-1}
  zero_increment,     ///< ... at the previous stage's du
  system,             ///< SecondOrderSystem::predict, constant_velocity where it has none
};

struct NewtonOptions {
  int max_iterations = 15;          ///< per sub-step
  double tolerance = 1e-8;          ///< relative, see the file comment
  double absolute_tolerance = 0.0;  ///< in force units
  /// ... or when the last correction was below this fraction of du (2-norms): Newton has reached
  /// the rounding floor of the system's forces (a stiff spring's k (l - L0) is only known to
  /// eps k L0), where the residual test can stall above a tight tolerance.
  double increment_tolerance = 1e-12;
  /// ... or when the residual has stalled (the last iteration did not halve it) below this
  /// fraction of the scale: the rounding floor of forces computed from absolute positions. 0 =
  /// off. A thin shell in small-amplitude motion has its floor at 1e-8 to 1e-6 of the scale
  /// (membrane stiffness times eps |x| against bending forces), where neither test above holds:
  /// round-off moves the corrections along the soft bending modes.
  double floor_tolerance = 0.0;
  /// Backtracking: halve the correction while ||R|| grows, at most 4 times (off by default, as in
  /// the static solver: thin shells' good Newton steps first raise the residual).
  bool line_search = false;
  /// Where the configuration after a correction is rejected (evaluate returns false, e.g. a
  /// contact gap closed through), the correction is halved up to this many times before the
  /// sub-step fails (and the step is cut).
  int max_backtracks = 6;
};

/// Step cutting and growth (increment_control.hpp): the same as for the statics' load steps.
using StepControl = solvers::StepControl;

struct DynamicOptions {
  double dt = 0.0;  ///< nominal (and largest) step
  NewtonOptions newton;
  StepControl stepping;
  Predictor predictor = Predictor::constant_velocity;
  LinearSolver linear_solver = LinearSolver::direct;
  solvers::KrylovParameters krylov{.relative_tolerance = 1e-10, .max_iterations = 20000};
  RayleighDamping rayleigh;
  bool record_series = true;
};

/// One accepted step (or the initial state, step 0 with dt = 0).
struct StepRecord {
  long step = 0;
  double time = 0.0;
  double dt = 0.0;
  int newton_iterations = 0;    ///< over the sub-steps of the accepted attempt
  int cuts = 0;                 ///< failed attempts before this one was accepted
  double kinetic_energy = 0.0;  ///< v . M v / 2 over the free DOFs
  double strain_energy = std::numeric_limits<double>::quiet_NaN();  ///< the system's, NaN if none
  double external_work = 0.0;  ///< sum over sub-steps of (r_{k-1} + r_k) / 2 . (du_k - du_{k-1})
  double damping_work = 0.0;   ///< the same with the damping force C v (energy dissipated)
};

/// The time series as columns, ready for a writer (HDF5 datasets of equal length).
struct TimeSeries {
  std::vector<double> time, dt, kinetic_energy, strain_energy, external_work, damping_work;
  std::vector<int> newton_iterations, cuts;
  std::size_t size() const { return time.size(); }
  void append(const StepRecord& r);
};

/// What a run did.
struct DynamicReport {
  bool completed = false;
  double time = 0.0;  ///< reached
  long steps = 0;     ///< accepted
  long cuts = 0;      ///< failed attempts, all steps
  long newton_iterations = 0;
  long linear_iterations = 0;  ///< Krylov iterations, all solves (0 for direct)
  double smallest_step = std::numeric_limits<double>::infinity();
  double largest_step = 0.0;
  /// Empty on success; otherwise the diagnosis: scheme, sub-step, time, step size, cuts, why
  /// Newton failed, and the residual history of the last attempt.
  std::string message;
  std::vector<double> last_residuals;  ///< ||R|| / scale of the last failed attempt
  std::string last_failure;            ///< why the last failed attempt failed (empty: none)
  double failed_time = std::numeric_limits<double>::quiet_NaN();  ///< start of that attempt
  double failed_step = std::numeric_limits<double>::quiet_NaN();  ///< its step size
};

class TimeIntegrator {
 public:
  /// The system must outlive the integrator; dt must be > 0.
  TimeIntegrator(SecondOrderSystem& system, std::unique_ptr<Scheme> scheme,
                 const DynamicOptions& options);
  ~TimeIntegrator();
  TimeIntegrator(const TimeIntegrator&) = delete;
  TimeIntegrator& operator=(const TimeIntegrator&) = delete;

  /// Starts at t0 from the system's current configuration with velocity v0 (empty View: at
  /// rest); a0 from the equation of motion, M a0 = r(t0) - C v0 - f(u0), solved with the chosen
  /// linear solver. Throws std::runtime_error if that solve fails (M singular on the free DOFs).
  void initialize(double t0, const Vector& v0 = {});
  /// ... with a0 given (tests, restarts).
  void initialize(double t0, const Vector& v0, const Vector& a0);

  /// Steps until t_end (adaptively); returns the counts of this call. After a failure the state
  /// is that of the last accepted step.
  DynamicReport advance_to(double t_end);
  /// One attempt at a step of size h without cutting: true if accepted (state advanced).
  bool try_step(double h);

  double time() const { return t_; }
  const Vector& velocity() const { return v_; }
  const Vector& acceleration() const { return a_; }
  const Scheme& scheme() const { return *scheme_; }
  const DynamicOptions& options() const { return options_; }
  const TimeSeries& series() const { return series_; }
  /// The record of the last accepted step (or of the initial state).
  const StepRecord& last_record() const { return last_; }
  /// The cumulative counts since initialize().
  const DynamicReport& totals() const { return totals_; }
  /// Called with the initial state's record in initialize(), then after every accepted step
  /// (progress, ETA, output).
  std::function<void(const StepRecord&)> on_step;
  /// Asked after every attempt whose sub-steps all converged, with the system at the attempt's
  /// end state and the attempt's step size: false rejects the step as if Newton had failed
  /// (restored, cut, retried smaller; the step grows back after easy steps). An accuracy bound
  /// that Newton's test does not see: how far an output of interest may move in one step, so
  /// that a fast event (a snap) is stepped through finely. None: every converged step stands.
  std::function<bool(double h)> accept_step;

 private:
  struct Attempt;
  class SubStepProblem;
  bool attempt(double h, Attempt& at);
  bool solve_substep(int k, double h, Attempt& at);
  bool linear_solve(const EffectiveCoefficients& c, const Vector& rhs, const Vector& x,
                    std::string& why);
  void mask(const Vector& x) const;
  void record(double dt, int iterations, int cuts, double dw_ext, double dw_damp);

  SecondOrderSystem& system_;
  std::unique_ptr<Scheme> scheme_;
  DynamicOptions options_;
  std::size_t n_;
  Vector free_;
  // State at t_: rates, and the internal, damping and external forces (for alpha_f != 0).
  double t_ = 0.0;
  Vector v_, a_, f_, d_, r_;
  // Cached constant operators (mass, system damping) for the linear solves.
  SparseMatrix m_assembled_, c_assembled_;
  exec::View<double***> m_blocks_, c_blocks_;
  bool initialized_ = false;
  std::optional<solvers::IncrementControl> control_;  // the adaptive step (after the checks)
  long step_count_ = 0;
  int pending_cuts_ = 0;
  double w_ext_ = 0.0, w_damp_ = 0.0;
  StepRecord last_;
  TimeSeries series_;
  DynamicReport totals_;
  std::unique_ptr<Attempt> work_;
  solvers::NewtonSettings newton_settings_;
  // The Krylov solvers live as long as the integrator: their workspace is allocated once.
  solvers::Cg<> cg_;
  solvers::Minres<> minres_;
  solvers::Gmres<> gmres_;
};

}  // namespace ctrfe::dynamics
