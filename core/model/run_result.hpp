// SPDX-License-Identifier: MIT
#pragma once
/// @file run_result.hpp
/// What a run produces, independent of fidelity: per sweep direction the sampled states (motor
/// angle, relative distal twist, tip pose), the snaps, solver counters; plus timings and the
/// profile. io/results_writer stores it in HDF5 (docs/results.md).

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace ctrfe {

/// A snap: the input at which the branch being followed ends (kinematic: a fold) and the state
/// jumps.
struct Snap {
  double alpha_m_deg = 0.0;
  double alpha_L_before_deg = 0.0;
  double alpha_L_after_deg = 0.0;
};

struct SweepResult {
  std::string direction;            ///< "cw" or "ccw"
  std::vector<double> alpha_m_deg;  ///< (state) motor input
  std::vector<double> alpha_L_deg;  ///< (state) relative twist at the distal end, unwrapped
  std::vector<std::array<double, 3>> tip_position;      ///< (state, xyz) [mm]
  std::vector<std::array<double, 4>> tip_quaternion;    ///< (state, wxyz) tip frame
  std::vector<std::vector<double>> tube_tip_angle_deg;  ///< (state, tube) twist at each tube's tip
  std::vector<Snap> snaps;
  long newton_iterations = 0;
  long continuation_steps = 0;
};

struct ProfileEntry {
  std::string label;  ///< dispatch label or phase name
  std::string kind;   ///< "kernel" or "phase"
  double seconds = 0.0;
  long calls = 0;
};

/// A backbone curve (centreline) at one input, for plots and ParaView.
struct Backbone {
  double alpha_m_deg = 0.0;
  std::string direction;
  std::vector<std::array<double, 3>> points;  ///< (point, xyz) [mm], s from 0 to the distal tip
};

/// The tubes' surfaces in time (a robot's shell run): one mesh of both tubes' mid-surfaces at
/// their assembled state (the outer tube's nodes first), and the displacement of every node from
/// it at each snapshot. /surfaces in the results file; an XDMF file beside it makes it a ParaView
/// animation (io/xdmf_writer.hpp: Warp By Vector with "displacement").
struct SurfaceSeries {
  std::vector<std::array<double, 3>> points;  ///< (point, xyz) [mm]
  std::string cell_type;                      ///< "triangle6" | "quad" (meshio's names)
  int nodes_per_cell = 0;                     ///< 6 | 4
  std::vector<int> cells;                     ///< (cell * nodes_per_cell + local) point index
  int outer_points = 0;                       ///< the first outer_points are the outer tube's
  struct Snapshot {
    double time = 0.0;  ///< [s]
    double alpha_m_deg = 0.0;
    std::string direction;
    std::vector<std::array<double, 3>> displacement;  ///< (point, xyz) [mm]
  };
  std::vector<Snapshot> snapshots;
};

/// One column of a dynamic run's time series (one value per accepted time step, step 0 the
/// initial state): /time_series/<name> in the results file, its unit as an attribute.
struct SeriesColumn {
  std::string name;
  std::string unit;  ///< "s", "deg", "mJ" (N mm), "1" for counts
  std::vector<double> values;
};

struct RunResult {
  std::string fidelity;
  std::string scene_name;
  std::string scene_text;  ///< resolved TOML
  std::string version;
  int threads = 1;
  double wall_s = 0.0;
  std::vector<SweepResult> sweeps;
  std::vector<Backbone> backbones;
  std::vector<ProfileEntry> profile;
  /// Dynamic runs (fidelity shell): time, step size, input, energies, iteration counts, ... per
  /// step, all columns of equal length. Empty for quasi-static runs.
  std::vector<SeriesColumn> time_series;
  SurfaceSeries surfaces;  ///< empty (no points) but for a robot's shell run
  /// A cheaper model's sweeps of the same scene, drawn under this run's (a robot's shell run
  /// carries its kinematic curve): /reference in the results file, its fidelity an attribute.
  std::string reference_fidelity;  ///< "" when there is no reference
  std::vector<SweepResult> reference_sweeps;

  const SweepResult* sweep(const std::string& direction) const {
    for (const auto& s : sweeps)
      if (s.direction == direction) return &s;
    return nullptr;
  }
  /// First snap of a direction, if any.
  std::optional<double> first_snap_deg(const std::string& direction) const {
    const SweepResult* s = sweep(direction);
    if (!s || s->snaps.empty()) return std::nullopt;
    return s->snaps.front().alpha_m_deg;
  }
};

/// The time-series column `name` of `result`, created (empty, with `unit`) at the end if new.
SeriesColumn& series_column(RunResult& result, const std::string& name, const std::string& unit);

/// The sweep that follows `previous` after a reversal: `direction`, opened by previous's last
/// state (the kinematic sweeps share their ends, and a dynamic run's reversal state belongs to
/// both legs).
SweepResult sweep_after(const SweepResult& previous, const std::string& direction);

/// Largest |alpha_L(CW) - alpha_L(CCW)| over the inputs alpha_m sampled in both sweeps, compared
/// point by point (no interpolation): the sweeps sample a common grid, and two inputs within 1e-9
/// deg are the same input. An input that occurs more than once in a sweep (a snap: the states
/// before and after the jump) is not compared, nor is a non-finite sample. 0 when either sweep is
/// missing or they share no input. Throws std::invalid_argument if a sweep's alpha_m and alpha_L
/// lengths differ.
double max_hysteresis_deg(const RunResult& result);

/// Where the first non-finite (NaN or infinite) number of a result sits, in the results file's
/// own terms ("/sweeps/cw/tip_position[12][0]", "/time_series/lag_deg[3]"), or nothing when
/// every stored number is finite. A run that produced one is a failure: it is never written or
/// reported as a success.
std::optional<std::string> first_non_finite(const RunResult& result);

}  // namespace ctrfe
