// SPDX-License-Identifier: MIT
#pragma once
/// @file scene.hpp
/// A resolved, validated scene: the tube set, the actuation sweep and the options of each fidelity.
/// io/scene_loader reads it from TOML (docs/scenes.md); every fidelity runs from this struct alone.

#include <string>
#include <vector>

#include "core/model/tube.hpp"

namespace ctrfe {

enum class Fidelity { kinematic, rod, shell };

/// How the inner tube's straight transmission enters the two-tube kinematic model (eq. 15).
enum class MotorRelation {
  /// alpha_m = alpha(0) - alpha'(0) l_s GJ_outer / (GJ_outer + GJ_inner): torque continuity in the
  /// straight part (docs/kinematic.md derives it). The N-tube model integrates the straight part,
  /// which
  /// is the same thing.
  derived,
  /// eq. (15) read with section 4's indices (1 = inner): GJ_inner in the numerator.
  paper,
};

/// Rotation sweep of one tube's base ("motor"), the other bases held at their base_rotation.
struct ActuationSweep {
  std::string tube;            ///< name of the actuated tube
  std::size_t tube_index = 0;  ///< its index in Scene::tubes
  double from_deg = 0.0;       ///< start of the CW sweep (end of the CCW sweep)
  double to_deg = 360.0;       ///< end of the CW sweep (start of the CCW sweep)
  double step_deg = 1.0;       ///< output spacing of the sampled states, > 0
  bool cw = true;              ///< run from_deg -> to_deg
  bool ccw = true;             ///< run to_deg -> from_deg
};

struct KinematicOptions {
  MotorRelation motor_relation = MotorRelation::derived;
  /// Largest change of the linearised twist phase per integration step [rad]; sets the steps.
  double max_phase_step = 0.1;
  double newton_tolerance = 1e-12;  ///< on the base-angle residual [rad]
  int max_newton_iterations = 30;
  int backbone_points = 121;  ///< points of the stored backbone curves
};

/// The shell fidelity (apps/drivers/shell_run.hpp, docs/scenes.md [shell]): a tube as MITC
/// shells, its base turned through the actuation sweep in time by the implicit dynamics of
/// core/dynamics. One tube per scene (tube-tube contact, contact/ and docs/contact.md, is a
/// library, not behind `ctrfe run`).
struct ShellOptions {
  /// "custom" | "coarse" | "medium" | "paper": a preset of element, n_circ and element_length
  /// (core/model/shell_mesh_plan.hpp), each of them overridable; custom takes them as given.
  std::string mesh = "custom";
  std::string element = "mitc4";  ///< "mitc4" | "mitc6"
  int n_circ = 16;                ///< elements around
  double element_length = 1.25;   ///< target element length along the tube [mm]
  double rate_deg_per_s = 36.0;   ///< base turning rate; the step is actuation.step_deg / rate
  std::string mass = "lumped";    ///< "lumped" | "consistent"
  std::string scheme = "bathe";   ///< core/dynamics make_scheme names
  double gamma = 0.5;             ///< Bathe methods' sub-step split, in (0, 1)
  double rho_infinity =
      -1.0;  ///< rho-bathe / generalized-alpha, in [0, 1]; < 0: the scheme's default
  double hht_alpha = -0.05;                    ///< hht, in [-1/3, 0]
  double rayleigh_alpha = 0.0;                 ///< Rayleigh damping C = alpha M + beta K [1/s]
  double rayleigh_beta = 0.0;                  ///< [s]
  std::string linear_solver = "cg_two_level";  ///< direct | cg_block_jacobi | cg_two_level
  double newton_tolerance = 1e-8;              ///< relative residual
  double increment_tolerance = 1e-6;  ///< relative Newton correction (see docs/dynamics.md)
  double krylov_tolerance = 1e-6;     ///< relative, per linear solve
  int max_newton_iterations = 15;
  int max_cuts = 8;                  ///< step halvings in a row before the run fails
  double backbone_every_deg = 30.0;  ///< spacing of the stored centrelines (ParaView)
};

/// Tube-tube contact at the shell fidelity of a two-tube scene (docs/scenes.md, [contact];
/// contact/tube_pair_dynamics.hpp): the dissipation of eq. (14) per unit contact area, so that
/// it means the same on every mesh, Coulomb friction, and the barrier's strength.
struct ContactOptions {
  double damping_normal = 0.0;      ///< c_N [N s / mm^3]
  double damping_tangential = 0.0;  ///< c_T [N s / mm^3]
  double friction = 0.0;            ///< mu
  double friction_velocity = 1e-3;  ///< eps_T of the regularised Coulomb law [mm/s]
  double barrier = 1e-4;            ///< eps_N: lambda = eps_N / g [N mm]
};

/// Bounds on a run's work ([limits] in docs/scenes.md): the scene loader refuses a scene whose
/// estimate (core/model/run_estimate.hpp) exceeds one, naming the key that drives it.
struct RunLimits {
  double max_states = 1e6;        ///< sampled states (kinematic) or time steps (shell)
  double max_memory_mb = 8192.0;  ///< estimated working memory [MiB]
  double max_output_mb = 4096.0;  ///< estimated results file (+ checkpoint) [MiB]
};

struct OutputOptions {
  std::string file;  ///< HDF5 results path ("" -> results/<name>.h5)
  std::string plot;  ///< PNG path ("" -> beside the results file, .png)
};

struct Scene {
  std::string source;  ///< file the scene came from (for messages)
  std::string name;
  std::string description;
  Fidelity fidelity = Fidelity::kinematic;
  std::vector<Tube> tubes;  ///< outermost first; each fits inside the one before it
  ActuationSweep actuation;
  KinematicOptions kinematic;
  ShellOptions shell;
  ContactOptions contact;
  RunLimits limits;
  OutputOptions output;
  std::string resolved_text;  ///< the scene as TOML after --set overrides, stored with the results
};

inline const char* to_string(Fidelity f) {
  switch (f) {
    case Fidelity::kinematic:
      return "kinematic";
    case Fidelity::rod:
      return "rod";
    case Fidelity::shell:
      return "shell";
  }
  return "?";
}

}  // namespace ctrfe
