// SPDX-License-Identifier: MIT
#pragma once
/// @file robot_actuation.hpp
/// The assembled robot actuated in time (paper section 3.2): the inner tube's base ring turned
/// about the axis on the motor's schedule (actuation_schedule.hpp), the outer tube's base
/// clamped, both tubes' inertia (kernels::ShellDynamics), the contact with eq. (14)'s damping and
/// friction (contact::TubePairDynamics), stepped by an implicit scheme (the Bathe method by
/// default) with step cuts where Newton fails.
///
/// **Through the snap.** Outside a snap the tip follows the motor slowly and a step of the
/// nominal size (1 deg of motor turn) is accurate; in a snap alpha(L) swings by a hundred
/// degrees in milliseconds, where the same step, though Newton may converge in it (the scheme is
/// unconditionally stable), would jump over the event. So every converged step must also keep
/// the change of alpha(L) within max_tip_turn_deg (TimeIntegrator::accept_step): the step is
/// cut through the event and grows back after it.
///
/// **Energy balance**, per accepted step, in mJ (N mm): the motor's input work W_in = integral
/// of T dalpha_m (T the base ring's reaction torque about the axis: the moments of the shells'
/// internal forces at its prescribed DOFs, trapezoidal between steps) against the strain energy
/// of both shells U, the barrier's stored energy U_c, the kinetic energy K (free DOFs) and the
/// work dissipated by the contact damping and friction D: W_in = (U + U_c + K + D) - (the same
/// at the start), to the time discretisation's error.

#include <functional>
#include <string>
#include <vector>

#include "apps/drivers/actuation_schedule.hpp"
#include "apps/drivers/robot_assembly.hpp"
#include "contact/tube_pair_dynamics.hpp"
#include "core/dynamics/schemes.hpp"
#include "core/dynamics/time_integrator.hpp"

namespace ctrfe::drivers {

struct ActuationStep {
  long step = 0;  ///< 0: the assembled state
  double time = 0.0, dt = 0.0;
  std::size_t leg = 0;       ///< the leg's index in the schedule
  std::string direction;     ///< the leg's
  double alpha_m_deg = 0.0;  ///< the motor angle (from assembly)
  double alpha_L_deg = 0.0;  ///< the relative twist at the distal end, unwrapped, 0 at assembly
  int newton = 0;            ///< Newton iterations of the accepted attempt (all sub-steps)
  int cuts = 0;              ///< failed or rejected attempts before it
  std::string cut_reason;    ///< why the last of them failed (empty without cuts)
  int contacts = 0;          ///< contact points found
  /// Contactor nodes with candidate faces but no contact point (beyond every face: off the
  /// bore's end beyond the fringe, or in a corner's dead zone): such a node feels no barrier.
  int unprojected = 0;
  double max_lambda = 0.0;    ///< the largest contact force [N]
  double total_lambda = 0.0;  ///< their sum [N]
  double strain_energy = 0.0, contact_energy = 0.0, kinetic_energy = 0.0;  ///< [mJ]
  double damping_work = 0.0;  ///< dissipated since the start [mJ]
  double input_work = 0.0;    ///< the motor's since the start [mJ]
  double motor_torque = 0.0;  ///< the base ring's reaction about the axis [N mm]
  double seconds = 0.0;       ///< wall time since the start
};

/// A snap of one leg: the run of steps where alpha(L) moved most against the motor.
struct TipSnap {
  std::string direction;
  double alpha_m_deg = 0.0;         ///< the motor angle at the event's end
  double alpha_L_before_deg = 0.0;  ///< alpha(L) before the event (consecutive steps whose
  double alpha_L_after_deg = 0.0;   ///< slope d alpha(L) / d alpha_m exceeded snap_slope) and after
};

/// An accepted state to go on from (a checkpoint's: robot_run.hpp): the time schemes are
/// one-step methods, so the configuration, the rates and the contact's multipliers at t_n
/// determine the rest, and a resumed run repeats the uninterrupted one (to the bit when no step
/// was cut before: the step size restarts at nominal).
struct ActuationResume {
  double time = 0.0;
  std::size_t leg = 0;     ///< the leg being run
  double unwrapped = 0.0;  ///< alpha(L) since assembly, unwrapped [rad]
  /// The accepted steps so far, the assembled state's first. Of each only step, time, dt, leg,
  /// the angles, motor_torque and input_work are used (the snaps and the input work's trapezoid
  /// go on from them); the direction is the leg's.
  std::vector<ActuationStep> history;
  kernels::ShellSystem::State outer, inner;
  std::vector<double> velocity, acceleration;  ///< the pair's DOFs (TubePairDynamics)
  contact::TubePairDynamics::ContactState contact;
};

struct RobotActuationOptions {
  /// The motor's schedule; the assembled state is its first angle. Not empty.
  std::vector<ActuationLeg> legs;
  double dt = 0.0;                ///< nominal step [s], > 0
  double max_tip_turn_deg = 5.0;  ///< largest change of alpha(L) in one accepted step, > 0
  /// A step whose |d alpha(L) / d alpha_m| exceeds this is part of a snap (the quasi-static
  /// curve's steepest slope away from a fold is a few: robot C's kinematic curve 3.2 at 0 deg).
  double snap_slope = 10.0;
  /// The primal-dual iteration by default (contact/tube_pair_dynamics.hpp): Newton on the
  /// condensed barrier drives the nodes at the overlap's ends into the bore and needs many cuts
  /// and iterations to bring them back (docs/robots.md, "Towards the snap").
  contact::ContactDissipationOptions dissipation{.iteration =
                                                     contact::ContactIteration::primal_dual};
  /// Newton's absolute tolerance as a fraction of the robot's holding_force (the force scale of
  /// its bending, which the assembly's statics converged to the same fraction of). The
  /// integrator's relative test alone stalls: the forces in balance while the tubes barely move
  /// are the barrier's (1e-3 N), and the shells' rounding floor is 2.5e-6 of them.
  double force_tolerance = 1e-5;
  dynamics::NewtonOptions newton{.max_iterations = 30,
                                 .tolerance = 1e-8,
                                 .absolute_tolerance = 0.0,
                                 .increment_tolerance = 1e-12,
                                 .floor_tolerance = 1e-6,
                                 .line_search = false,
                                 .max_backtracks = 6};
  dynamics::StepControl stepping{.max_cuts = 10, .easy_iterations = 8, .grow_after = 2};
  /// System: the contact's multipliers extrapolated in time with the configuration's
  /// constant-velocity guess (TubePairDynamics::predict; the tubes' own predictors add nothing).
  dynamics::Predictor predictor = dynamics::Predictor::system;
  std::string scheme = "bathe";  ///< core/dynamics make_scheme names
  dynamics::SchemeParameters scheme_parameters;
  dynamics::RayleighDamping rayleigh;                 ///< on top of the contact's dissipation
  std::string mass = "lumped";                        ///< "lumped" | "consistent"
  std::function<void(const ActuationStep&)> on_step;  ///< after every accepted step
  /// After on_step: true asks for the state to go on from, which checkpoint() then receives
  /// (it may throw to leave the run there). Never asked after the last step.
  std::function<bool(const ActuationStep&)> checkpoint_due;
  std::function<void(const ActuationResume&)> checkpoint;
  /// Go on from this state (of the same robot, assembled as this run's) instead of the start.
  const ActuationResume* resume = nullptr;
};

struct ActuationReport {
  bool completed = false;
  std::string message;  ///< the integrator's diagnosis when not completed
  std::vector<ActuationStep> steps;
  std::vector<TipSnap> snaps;  ///< per leg, where one happened
  dynamics::DynamicReport totals;
};

/// The snaps of a run's steps, per leg (ActuationStep::direction): of the runs of consecutive
/// steps with |d alpha(L)| > slope |d alpha_m|, the one whose alpha(L) moved most; none for a
/// leg without such a step.
std::vector<TipSnap> find_snaps(const std::vector<ActuationStep>& steps, double slope);

/// Actuates the assembled robot from its current (assembled, at rest) state through the legs.
/// @throws std::invalid_argument for an option out of its range (named)
ActuationReport actuate_robot(AssembledRobot& robot, const RobotActuationOptions& options);

}  // namespace ctrfe::drivers
