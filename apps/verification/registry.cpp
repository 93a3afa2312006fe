// SPDX-License-Identifier: MIT
/// @file registry.cpp
/// Every case of the verification suite, in the order of the manual. A scene's `case` key names one
/// of these ids; the entries list the elements each case can run.

#include "apps/verification/cases/contact_cases.hpp"
#include "apps/verification/cases/dynamics_cases.hpp"
#include "apps/verification/cases/shell_benchmark_cases.hpp"
#include "apps/verification/cases/shell_cases.hpp"
#include "apps/verification/verification.hpp"

namespace ctrfe::verification {

const std::vector<CaseInfo>& cases() {
  static const std::vector<CaseInfo> all = {
      // Linear shells (MacNeal & Harder 1985).
      {"scordelis_lo",
       "Scordelis-Lo roof, free-edge midpoint deflection",
       {"mitc4", "mitc6"},
       scordelis_lo},
      {"pinched_cylinder",
       "pinched cylinder with rigid diaphragms",
       {"mitc4", "mitc6"},
       pinched_cylinder},
      // Cantilever strips: linear, geometrically nonlinear, solver agreement.
      {"strip_small_tip_load",
       "cantilever strip, small tip load vs Timoshenko",
       {"mitc4"},
       strip_small_tip_load},
      {"strip_roll_up",
       "cantilever strip rolled into a circle by an end moment",
       {"mitc4"},
       strip_roll_up},
      {"strip_end_shear",
       "cantilever strip under end shear (Sze et al. 2004)",
       {"mitc4"},
       strip_end_shear},
      {"krylov_matches_direct",
       "Newton with Krylov solvers vs the direct solver",
       {"mitc4"},
       krylov_matches_direct},
      // Shell benchmarks on the meshes of benchmark_meshes.hpp (MacNeal & Harder 1985; Sze et al.
      // 2004), quad4 or tri6.
      {"pinched_hemisphere",
       "hemisphere with 18 deg hole, alternating radial loads, linear",
       {"mitc4", "mitc6"},
       pinched_hemisphere},
      {"hemisphere_nonlinear",
       "hemisphere with 18 deg hole under radial forces to P = 400",
       {"mitc4", "mitc6"},
       hemisphere_nonlinear},
      {"pull_out_cylinder",
       "open-ended cylinder pulled by two radial forces to P = 40,000",
       {"mitc4", "mitc6"},
       pull_out_cylinder},
      // Robot C's outer tube against beam theory (tube_beam.hpp).
      {"tube_torsion",
       "straight clamped tube in torsion vs T L / GJ",
       {"mitc4", "mitc6"},
       tube_torsion},
      {"tube_bending",
       "straight clamped tube under a tip force vs Timoshenko",
       {"mitc4", "mitc6"},
       tube_bending},
      {"curved_tube_straightened",
       "pre-curved tube straightened by its end ring vs EI / R (von Karman ovalisation)",
       {"mitc4", "mitc6"},
       curved_tube_straightened},
      // Tube-tube contact (contact/, docs/contact.md): nested tubes vs beam theory, FCL vs brute
      // force.
      {"tube_pair_curvature",
       "straight and pre-curved tube nested: stiffness-weighted curvature, no penetration",
       {"mitc4"},
       tube_pair_curvature},
      {"contact_broad_phase",
       "FCL broad phase candidate pairs vs brute force on robot C's meshes",
       {"mitc4", "mitc6"},
       contact_broad_phase},
      {"contact_dynamics",
       "contact in the dynamics: eq. (14) damping and friction, momentum in a collision, mu N",
       {"mitc4"},
       contact_dynamics},
      // Implicit time integration (core/dynamics): point-mass systems, the rows' element column
      // names the integrator.
      {"sdof_oscillator",
       "single-DOF oscillator per scheme: period elongation, amplitude decay, rho_inf",
       {"point_mass"},
       sdof_oscillator},
      {"sdof_trapezoidal_energy",
       "trapezoidal rule conserves the energy of a linear oscillator",
       {"point_mass"},
       sdof_trapezoidal_energy},
      {"stiff_pendulum",
       "pendulum on a stiff rod: trapezoidal unstable, Bathe stable (Bathe & Baig 2005)",
       {"point_mass"},
       stiff_pendulum},
      {"pendulum_temporal_order",
       "temporal order on a nonlinear double pendulum vs RK4",
       {"point_mass"},
       pendulum_temporal_order},
      // Shell dynamics: a MITC4 cantilever strip's vibration vs Euler-Bernoulli.
      {"strip_vibration",
       "MITC4 cantilever strip: first frequency and free-vibration period vs Euler-Bernoulli",
       {"mitc4"},
       strip_vibration},
  };
  return all;
}

}  // namespace ctrfe::verification
