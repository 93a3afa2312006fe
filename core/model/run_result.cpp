// SPDX-License-Identifier: MIT
/// @file run_result.cpp
/// The hysteresis summary of a run: how far apart the CW and CCW branches lie at the same input.

#include "core/model/run_result.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace ctrfe {
namespace {

/// Two inputs closer than this are the same input. The sweeps sample a common grid, but the CCW
/// sweep reaches a grid value by a different arithmetic path than the CW one (360 - k vs 0 + k),
/// so exact equality would miss matches; 1e-9 deg is far below any grid spacing.
constexpr double k_same_input_deg = 1e-9;

/// (alpha_m, alpha_L) of one state.
using Sample = std::pair<double, double>;

/// The states of a sweep at which alpha_L is a function of alpha_m, sorted by alpha_m. A snap is
/// stored as two states at the same input (before and after the jump); there the sweep has two
/// outputs and no single one to compare, so every input that occurs more than once is dropped.
/// Non-finite samples are dropped too: a NaN would break the ordering and the maximum.
std::vector<Sample> single_valued_samples(const SweepResult& sweep) {
  if (sweep.alpha_m_deg.size() != sweep.alpha_L_deg.size())
    throw std::invalid_argument("max_hysteresis_deg: sweep '" + sweep.direction + "' has " +
                                std::to_string(sweep.alpha_m_deg.size()) + " alpha_m_deg but " +
                                std::to_string(sweep.alpha_L_deg.size()) + " alpha_L_deg values");
  std::vector<Sample> samples;
  samples.reserve(sweep.alpha_m_deg.size());
  for (std::size_t i = 0; i < sweep.alpha_m_deg.size(); ++i)
    if (std::isfinite(sweep.alpha_m_deg[i]) && std::isfinite(sweep.alpha_L_deg[i]))
      samples.emplace_back(sweep.alpha_m_deg[i], sweep.alpha_L_deg[i]);
  std::sort(samples.begin(), samples.end());

  // Sorted, repeated inputs are neighbours: keep a sample only if neither neighbour repeats it.
  std::vector<Sample> single;
  single.reserve(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const bool same_as_previous =
        i > 0 && samples[i].first - samples[i - 1].first <= k_same_input_deg;
    const bool same_as_next =
        i + 1 < samples.size() && samples[i + 1].first - samples[i].first <= k_same_input_deg;
    if (!same_as_previous && !same_as_next) single.push_back(samples[i]);
  }
  return single;
}

}  // namespace

double max_hysteresis_deg(const RunResult& result) {
  const SweepResult* cw = result.sweep("cw");
  const SweepResult* ccw = result.sweep("ccw");
  if (!cw || !ccw) return 0.0;
  const std::vector<Sample> a = single_valued_samples(*cw);
  const std::vector<Sample> b = single_valued_samples(*ccw);

  // Both lists are sorted by input: walk them together and compare where the inputs match.
  double largest = 0.0;
  std::size_t i = 0;
  std::size_t j = 0;
  while (i < a.size() && j < b.size()) {
    const double gap = a[i].first - b[j].first;
    if (std::abs(gap) <= k_same_input_deg) {
      largest = std::max(largest, std::abs(a[i].second - b[j].second));
      ++i;
      ++j;
    } else if (gap < 0.0) {
      ++i;
    } else {
      ++j;
    }
  }
  return largest;
}

namespace {

std::string at(const std::string& where, std::size_t i) {
  return where + "[" + std::to_string(i) + "]";
}

std::optional<std::string> scan(const std::vector<double>& values, const std::string& where) {
  for (std::size_t i = 0; i < values.size(); ++i)
    if (!std::isfinite(values[i])) return at(where, i);
  return std::nullopt;
}

template <std::size_t N>
std::optional<std::string> scan(const std::vector<std::array<double, N>>& rows,
                                const std::string& where) {
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (std::size_t j = 0; j < N; ++j)
      if (!std::isfinite(rows[i][j])) return at(at(where, i), j);
  return std::nullopt;
}

}  // namespace

SeriesColumn& series_column(RunResult& r, const std::string& name, const std::string& unit) {
  for (SeriesColumn& c : r.time_series)
    if (c.name == name) return c;
  r.time_series.push_back({name, unit, {}});
  return r.time_series.back();
}

SweepResult sweep_after(const SweepResult& previous, const std::string& direction) {
  SweepResult next;
  next.direction = direction;
  if (previous.alpha_m_deg.empty()) return next;
  next.alpha_m_deg.push_back(previous.alpha_m_deg.back());
  next.alpha_L_deg.push_back(previous.alpha_L_deg.back());
  next.tip_position.push_back(previous.tip_position.back());
  next.tip_quaternion.push_back(previous.tip_quaternion.back());
  next.tube_tip_angle_deg.push_back(previous.tube_tip_angle_deg.back());
  return next;
}

std::optional<std::string> first_non_finite(const RunResult& r) {
  for (const SweepResult& s : r.sweeps) {
    const std::string g = "/sweeps/" + s.direction + "/";
    if (auto w = scan(s.alpha_m_deg, g + "alpha_m_deg")) return w;
    if (auto w = scan(s.alpha_L_deg, g + "alpha_L_deg")) return w;
    if (auto w = scan(s.tip_position, g + "tip_position")) return w;
    if (auto w = scan(s.tip_quaternion, g + "tip_quaternion")) return w;
    for (std::size_t i = 0; i < s.tube_tip_angle_deg.size(); ++i)
      if (auto w = scan(s.tube_tip_angle_deg[i], at(g + "tube_tip_angle_deg", i))) return w;
    for (std::size_t i = 0; i < s.snaps.size(); ++i) {
      const Snap& n = s.snaps[i];
      if (!std::isfinite(n.alpha_m_deg) || !std::isfinite(n.alpha_L_before_deg) ||
          !std::isfinite(n.alpha_L_after_deg))
        return at(g + "snaps", i);
    }
  }
  for (std::size_t k = 0; k < r.backbones.size(); ++k) {
    const std::string g = "/backbones/" + std::to_string(k);
    if (!std::isfinite(r.backbones[k].alpha_m_deg)) return g + "/alpha_m_deg";
    if (auto w = scan(r.backbones[k].points, g + "/points")) return w;
  }
  for (const SeriesColumn& c : r.time_series)
    if (auto w = scan(c.values, "/time_series/" + c.name)) return w;
  if (auto w = scan(r.surfaces.points, "/surfaces/points")) return w;
  for (std::size_t k = 0; k < r.surfaces.snapshots.size(); ++k)
    if (auto w = scan(r.surfaces.snapshots[k].displacement,
                      "/surfaces/snapshots/" + std::to_string(k) + "/displacement"))
      return w;
  return std::nullopt;
}

}  // namespace ctrfe
