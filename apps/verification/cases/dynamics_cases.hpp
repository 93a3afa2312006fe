// SPDX-License-Identifier: MIT
#pragma once
/// @file dynamics_cases.hpp
/// Verification cases of the implicit time integrators (core/dynamics, docs/dynamics.md): the
/// single-DOF oscillator's period elongation, amplitude decay and spectral radius per scheme, the
/// trapezoidal rule's energy, the stiff pendulum, temporal orders on a double pendulum
/// (cases/dynamics.cpp); and a MITC4 cantilever strip's vibration (cases/shell_dynamics.cpp). Each
/// is documented at its definition. The rows name the integrator in their element column.

#include <vector>

#include "apps/verification/verification.hpp"

namespace ctrfe::verification {

// cases/dynamics.cpp
std::vector<Row> sdof_oscillator(const CaseInput& in);
std::vector<Row> sdof_trapezoidal_energy(const CaseInput& in);
std::vector<Row> stiff_pendulum(const CaseInput& in);
std::vector<Row> pendulum_temporal_order(const CaseInput& in);

// cases/shell_dynamics.cpp
std::vector<Row> strip_vibration(const CaseInput& in);

}  // namespace ctrfe::verification
