// SPDX-License-Identifier: MIT
#pragma once
/// @file run_estimate.hpp
/// What a run will cost before it starts: how many states (kinematic) or time steps (shell) it
/// computes, the memory it needs and the size of its results file. The scene loader refuses a
/// scene whose estimate exceeds its [limits] (docs/scenes.md), so that a step of 1e-9 deg or an
/// element of 1e-6 mm is a clear refusal instead of an hour of work ending in std::bad_alloc.
///
/// The figures are upper-bound estimates of order of magnitude, not measurements: 32 MiB for the
/// process; per state the kinematic sweeps keep the tip angles, the tip pose and the solver's
/// point (about 400 bytes); per shell node 16 KB + 0.5 KB per node around the tube (fitted above
/// the peak memory measured on the tube turn, MITC4 and MITC6, 1,936 to 30,848 nodes) plus, with
/// the direct solver, a banded factor two rings wide.

#include <cstdint>
#include <string>

#include "core/model/scene.hpp"

namespace ctrfe {

struct RunEstimate {
  double states = 0;        ///< sampled states (kinematic) or nominal time steps (shell)
  double nodes = 0;         ///< shell mesh nodes (0 for kinematic runs)
  double memory_bytes = 0;  ///< working memory of the run
  double output_bytes = 0;  ///< results file (and, for a shell run, its checkpoint)
};

/// The estimate for `scene` at its fidelity. Doubles, not integers: an absurd scene must give a
/// large number, not an overflow.
RunEstimate estimate_run(const Scene& scene);

}  // namespace ctrfe
