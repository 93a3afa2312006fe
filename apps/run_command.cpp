// SPDX-License-Identifier: MIT
/// @file run_command.cpp
/// `ctrfe run` and `ctrfe validate`: load the scene, run the fidelity it asks for, write the
/// results (atomically), render the plot, report.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <numbers>
#include <optional>
#include <sstream>

#include "apps/commands.hpp"
#include "apps/drivers/kinematic_run.hpp"
#include "apps/drivers/robot_run.hpp"
#include "apps/drivers/shell_run.hpp"
#include "apps/eta_clock.hpp"
#include "apps/exit_status.hpp"
#include "apps/interrupt.hpp"
#include "apps/json_text.hpp"
#include "apps/robot_checkpoint.hpp"
#include "apps/shell_checkpoint.hpp"
#include "core/exec/execution_space.hpp"
#include "core/exec/profiling.hpp"
#include "core/kinematic/branch_tracer.hpp"
#include "core/kinematic/two_tube_scalar.hpp"
#include "core/model/run_estimate.hpp"
#include "io/input_file.hpp"
#include "io/results_writer.hpp"
#include "io/safe_output.hpp"
#include "io/verification_scene.hpp"
#include "io/xdmf_writer.hpp"

namespace ctrfe::app {

namespace {

std::string optional_number(const std::optional<double>& v) { return v ? json_number(*v) : "null"; }

/// The run's summary as one JSON object (one line).
std::string json_summary(const RunResult& r, const std::string& results, const std::string& plot) {
  std::size_t states = 0;
  for (const auto& s : r.sweeps) states += s.alpha_m_deg.size();
  std::ostringstream j;
  j << "{\"fidelity\":" << json_quoted(r.fidelity) << ",\"scene\":" << json_quoted(r.scene_name)
    << ",\"snap_cw_deg\":" << optional_number(r.first_snap_deg("cw"))
    << ",\"snap_ccw_deg\":" << optional_number(r.first_snap_deg("ccw"))
    << ",\"max_hysteresis_deg\":" << json_number(max_hysteresis_deg(r)) << ",\"states\":" << states
    << ",\"wall_s\":" << json_number(r.wall_s) << ",\"threads\":" << r.threads
    << ",\"results\":" << json_quoted(results)
    << ",\"plot\":" << (plot.empty() ? "null" : json_quoted(plot)) << "}";
  return j.str();
}

void collect_profile(RunResult& r) {
  for (const auto& k : exec::profiling::kernel_records())
    r.profile.push_back({k.name, "kernel", k.seconds, k.calls});
  for (const auto& p : exec::profiling::phase_records())
    r.profile.push_back({p.name, "phase", p.seconds, p.calls});
}

void print_profile(const RunResult& r) {
  std::printf("\nprofile (%d thread%s, backend %s)\n", r.threads, r.threads == 1 ? "" : "s",
              exec::backend_name().c_str());
  std::printf("  %-6s %-32s %12s %8s\n", "kind", "label", "seconds", "calls");
  for (const auto& e : r.profile)
    std::printf("  %-6s %-32s %12.6f %8ld\n", e.kind.c_str(), e.label.c_str(), e.seconds, e.calls);
}

void print_sweeps(const RunResult& r) {
  for (const auto& s : r.sweeps) {
    std::printf("%-4s %zu states, %ld Newton iterations, %zu snap%s", s.direction.c_str(),
                s.alpha_m_deg.size(), s.newton_iterations, s.snaps.size(),
                s.snaps.size() == 1 ? "" : "s");
    for (const auto& snap : s.snaps)
      std::printf("  [alpha_m %.3f deg: alpha_L %.2f -> %.2f deg]", snap.alpha_m_deg,
                  snap.alpha_L_before_deg, snap.alpha_L_after_deg);
    std::printf("\n");
  }
  std::printf("max hysteresis %.3f deg, wall %.3f s\n", max_hysteresis_deg(r), r.wall_s);
}

/// Progress of a shell run on stderr, at most once a second and at the last step: step, time,
/// input, Newton and Krylov iterations of the step, cuts, elapsed time and the ETA from the rate
/// so far.
class ShellProgressPrinter {
 public:
  void operator()(const drivers::ShellProgress& p) {
    const double eta = eta_(p.time, p.end_time, p.elapsed_s);
    const bool last = p.time >= p.end_time - 1e-12;
    // A step that was cut is always shown, with why: the run is slowing down.
    if (p.step > 0 && !last && p.cuts == 0 && p.elapsed_s - last_print_ < 1.0) return;
    last_print_ = p.elapsed_s;
    std::fprintf(stderr,
                 "[shell] step %ld/%ld  t %.4f/%.4f s  alpha_m %.2f deg  alpha_L %.2f deg  "
                 "Newton %d  Krylov %ld  cuts %d  elapsed %.1f s  ETA %.1f s\n",
                 p.step, p.nominal_steps, p.time, p.end_time, p.alpha_m_deg, p.alpha_L_deg,
                 p.newton_iterations, p.krylov_iterations, p.cuts, p.elapsed_s, eta);
    if (p.cuts > 0 && !p.cut_reason.empty())
      std::fprintf(stderr, "[shell]   last cut: %s\n", p.cut_reason.c_str());
  }

 private:
  EtaClock eta_;
  double last_print_ = -1.0;
};

/// The largest |lag| of a dynamic run's time series, or NaN without one.
double max_lag_deg(const RunResult& r) {
  for (const SeriesColumn& c : r.time_series)
    if (c.name == "lag_deg") {
      double m = 0.0;
      for (double v : c.values) m = std::max(m, std::abs(v));
      return m;
    }
  return std::nan("");
}

/// A two-tube scene at the shell fidelity: the robot run (assembly, then actuation with contact).
bool is_robot(const Scene& scene) {
  return scene.fidelity == Fidelity::shell && scene.tubes.size() == 2;
}

/// Every file a run writes, checked before it starts and claimed for its whole length.
struct RunOutputs {
  std::string results, xdmf, png, checkpoint;  ///< png, checkpoint: "" when not written
  std::string surfaces;                        ///< the surfaces' XDMF (robots), or ""
  std::vector<std::unique_ptr<OutputLock>> locks;
};

RunOutputs plan_outputs(const RunOptions& o, const Scene& scene) {
  RunOutputs out;
  const bool own_path = !o.out.empty();
  const PathOrigin origin = own_path ? PathOrigin::command_line : PathOrigin::scene;
  const std::string key = own_path ? "--out" : "output.file";
  out.results = own_path ? o.out : scene.output.file;
  out.xdmf = std::filesystem::path(out.results).replace_extension(".xdmf").string();
  if (o.plot)
    out.png = own_path ? std::filesystem::path(o.out).replace_extension(".png").string()
                       : scene.output.plot;
  if (scene.fidelity == Fidelity::shell) out.checkpoint = checkpoint_path(out.results);
  if (is_robot(scene))
    out.surfaces = std::filesystem::path(out.results).replace_extension(".surfaces.xdmf").string();

  check_output_path(out.results, key, origin);
  check_output_path(out.xdmf, key + " (its XDMF file)", origin);
  if (!out.checkpoint.empty()) check_output_path(out.checkpoint, key + " (its checkpoint)", origin);
  if (!out.surfaces.empty())
    check_output_path(out.surfaces, key + " (its surfaces' XDMF file)", origin);
  if (!out.png.empty())
    check_output_path(out.png, own_path ? "--out (its plot)" : "output.plot", origin);
  // No output may be the scene file or another output (a results file written over its plot).
  const auto same = [](const std::string& a, const std::string& b) {
    std::error_code ec;
    return std::filesystem::weakly_canonical(a, ec) == std::filesystem::weakly_canonical(b, ec);
  };
  const std::vector<std::string> all{out.results, out.xdmf, out.png, out.checkpoint, out.surfaces};
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (all[i].empty()) continue;
    if (same(all[i], o.scene_path))
      throw OutputPathError(all[i], key, "is the scene file itself; results go elsewhere");
    for (std::size_t j = i + 1; j < all.size(); ++j)
      if (!all[j].empty() && same(all[i], all[j]))
        throw OutputPathError(all[j], key, "is also where " + all[i] + " goes");
  }
  for (const std::string& path : all)
    if (!path.empty()) out.locks.push_back(claim_output(path));
  return out;
}

/// The first option given that only a shell run uses (its checkpoint), or nullptr.
const char* shell_only_option(const RunOptions& o) {
  return o.resume                       ? "--resume"
         : o.stop_after_steps >= 0      ? "--stop-after"
         : o.checkpoint_every_requested ? "--checkpoint-every"
                                        : nullptr;
}

void refuse_shell_only_options(const RunOptions& o, const Scene& scene) {
  if (scene.fidelity == Fidelity::shell) return;
  if (const char* option = shell_only_option(o))
    throw UsageError(option, std::string("applies to shell runs only; ") + o.scene_path +
                                 " runs at fidelity " + to_string(scene.fidelity) +
                                 " (a kinematic run is short and keeps no checkpoint)");
}

/// The checkpoint --resume goes on from, read, and checked to be this scene's.
template <class Checkpoint>
Checkpoint checkpoint_to_resume(const RunOptions& o, const Scene& scene,
                                const std::string& checkpoint,
                                Checkpoint (*load)(const std::string&)) {
  if (!std::filesystem::exists(checkpoint))
    throw UsageError("--resume", "no checkpoint " + checkpoint + " for " + o.scene_path +
                                     " (a shell run writes one every --checkpoint-every "
                                     "seconds and where it stops early)");
  Checkpoint from;
  try {
    from = load(checkpoint);
  } catch (const InputFileError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputFileError(checkpoint, std::string("--resume: ") + e.what());
  }
  if (from.scene_text != scene.resolved_text)
    throw UsageError("--resume", checkpoint +
                                     " is a checkpoint of another scene (or other "
                                     "--set overrides) than " +
                                     o.scene_path);
  return from;
}

/// Writes a checkpoint after the check that its partial results are finite.
template <class Checkpoint>
void save_checked(const std::string& path, const Checkpoint& c, double time,
                  void (*save)(const std::string&, const Checkpoint&)) {
  if (const auto where = first_non_finite(c.partial))
    throw ModelFailure("the run produced a non-finite value at " + *where + " (t " +
                       std::to_string(time) + " s); no checkpoint written");
  save(path, c);
  std::fprintf(stderr, "[shell] checkpoint at t %.4f s: %s\n", time, path.c_str());
}

/// What a run that stopped early (--stop-after, or a signal) says: where, and its checkpoint.
void report_stopped(const RunOptions& o, const Scene& scene, const RunResult& partial,
                    const std::string& checkpoint) {
  const std::string where =
      "stopped after step " +
      std::to_string(
          partial.time_series.empty() ? 0 : long(partial.time_series.front().values.size()) - 1) +
      "; checkpoint " + checkpoint + " (its partial results are readable); go on with --resume";
  throw_if_interrupted(where.c_str());
  std::printf("%s\n", where.c_str());
  if (o.json)
    std::printf(
        "{\"fidelity\":\"shell\",\"scene\":%s,\"stopped\":true,\"steps\":%ld,"
        "\"checkpoint\":%s}\n",
        json_quoted(scene.name).c_str(), o.stop_after_steps, json_quoted(checkpoint).c_str());
}

/// A failed shell run's message: no results, and the last checkpoint if there is one.
ModelFailure failed_run(const std::string& why, const std::string& checkpoint) {
  std::string message = why + "; no results written";
  if (!checkpoint.empty() && std::filesystem::exists(checkpoint))
    message += "; the last checkpoint is " + checkpoint;
  return ModelFailure(message);
}

/// The shell run with its progress, checkpoints and resume; nothing when it stopped early as
/// --stop-after asked (its checkpoint written).
std::optional<RunResult> run_shell_fidelity(const RunOptions& o, const Scene& scene,
                                            const RunOutputs& out) {
  const std::string& checkpoint = out.checkpoint;
  drivers::ShellRunControl control;
  control.progress = ShellProgressPrinter{};
  // A checkpoint at every --checkpoint-every seconds (0: none), and always where the run stops
  // early (--stop-after, or a signal), so that --resume can go on from there.
  control.checkpoint_every_s = o.checkpoint_every_s > 0.0 ? o.checkpoint_every_s : 1e300;
  control.checkpoint = [&checkpoint](const drivers::ShellCheckpoint& c) {
    save_checked(checkpoint, c, c.time, &save_shell_checkpoint);
  };
  control.cancelled = [] { return interrupt_signal() != 0; };
  drivers::ShellCheckpoint from;
  if (o.resume) {
    from = checkpoint_to_resume(o, scene, checkpoint, &load_shell_checkpoint);
    std::fprintf(stderr, "[shell] resuming from %s at t %.4f s (step %ld)\n", checkpoint.c_str(),
                 from.time, from.steps);
    control.resume = &from;
  }
  bool stopped = false;
  control.stop_after_steps = o.stop_after_steps;
  control.stopped = &stopped;
  RunResult result;
  try {
    result = drivers::run_shell(scene, control);
  } catch (const drivers::ShellRunError& e) {
    throw failed_run(e.what(), checkpoint);
  }
  if (stopped) {
    report_stopped(o, scene, result, checkpoint);
    return std::nullopt;
  }
  return result;
}

/// The robot's shell run with its progress (the phases, then the time steps), checkpoints and
/// resume as run_shell_fidelity's; nothing when it stopped early as --stop-after asked.
std::optional<RunResult> run_robot_fidelity(const RunOptions& o, const Scene& scene,
                                            const RunOutputs& out) {
  const std::string& checkpoint = out.checkpoint;
  drivers::RobotRunControl control;
  control.phase = [](const std::string& what) {
    std::fprintf(stderr, "[shell] %s\n", what.c_str());
  };
  control.progress = ShellProgressPrinter{};
  control.cancelled = [] { return interrupt_signal() != 0; };
  control.checkpoint_every_s = o.checkpoint_every_s > 0.0 ? o.checkpoint_every_s : 1e300;
  control.checkpoint = [&checkpoint](const drivers::RobotCheckpoint& c) {
    save_checked(checkpoint, c, c.actuation.time, &save_robot_checkpoint);
  };
  drivers::RobotCheckpoint from;
  if (o.resume) {
    from = checkpoint_to_resume(o, scene, checkpoint, &load_robot_checkpoint);
    std::fprintf(stderr, "[shell] resuming from %s at t %.4f s (step %ld)\n", checkpoint.c_str(),
                 from.actuation.time, from.actuation.history.back().step);
    control.resume = &from;
  }
  bool stopped = false;
  control.stop_after_steps = o.stop_after_steps;
  control.stopped = &stopped;
  RunResult result;
  try {
    result = drivers::run_robot(scene, control);
  } catch (const drivers::RobotRunCancelled& e) {
    throw_if_interrupted((std::string(e.what()) + "; nothing written").c_str());
    throw ModelFailure(std::string(e.what()) + "; nothing written");
  } catch (const drivers::ShellRunError& e) {
    throw failed_run(e.what(), checkpoint);
  }
  if (stopped) {
    report_stopped(o, scene, result, checkpoint);
    return std::nullopt;
  }
  // The kinematic curve of the same scene, to draw the loop over (milliseconds).
  Scene kinematic = scene;
  kinematic.fidelity = Fidelity::kinematic;
  const RunResult k = drivers::run_kinematic(kinematic, [] { return interrupt_signal() != 0; });
  if (!first_non_finite(k)) {
    result.reference_fidelity = "kinematic";
    result.reference_sweeps = k.sweeps;
  }
  return result;
}

}  // namespace

int run_command(const RunOptions& o) {
  if (is_verification_scene(o.scene_path)) {
    // A verification scene runs its case and reports its rows, as `ctrfe verify` does; it writes
    // no files, so the options about them would be silently ignored.
    const char* option = !o.out.empty()        ? "--out"
                         : !o.fidelity.empty() ? "--fidelity"
                                               : shell_only_option(o);
    if (option)
      throw UsageError(option, o.scene_path +
                                   " is a verification scene: it reports its checks and writes "
                                   "no results (ctrfe verify)");
    VerifyOptions v;
    v.overrides = o.overrides;
    v.threads = o.threads;
    v.json = o.json;
    return run_verification_scenes({o.scene_path}, v);
  }
  exec::profiling::reset();
  exec::profiling::set_enabled(o.profile);  // off, a dispatch pays one relaxed load
  std::vector<Override> overrides = o.overrides;
  if (!o.fidelity.empty()) overrides.push_back({"scene.fidelity", json_quoted(o.fidelity)});
  Scene scene;
  {
    exec::profiling::ScopedRegion phase("load");
    scene = load_scene(o.scene_path, overrides);
  }
  if (scene.fidelity == Fidelity::rod)
    throw SceneError(o.scene_path, "scene.fidelity",
                     "\"rod\" is not available in this version of ctrfe; available: "
                     "\"kinematic\", \"shell\"");
  if (scene.fidelity == Fidelity::shell && scene.tubes.size() > 2)
    throw SceneError(o.scene_path, "tubes",
                     "fidelity \"shell\" runs one tube or a two-tube robot in this version; the "
                     "scene has " +
                         std::to_string(scene.tubes.size()) + " tubes");
  refuse_shell_only_options(o, scene);
  const RunOutputs out = plan_outputs(o, scene);
  install_interrupt_handlers();
  exec::initialize(o.threads);

  std::printf("ctrfe %s: %s (%s), %d thread%s\n", CTRFE_VERSION, scene.name.c_str(),
              to_string(scene.fidelity), exec::concurrency(), exec::concurrency() == 1 ? "" : "s");
  const RunEstimate estimate = estimate_run(scene);
  std::printf(
      "estimate: %.0f %s%s, ~%.0f MiB of memory, ~%.1f MiB of results (limits: [limits] "
      "in docs/scenes.md)\n",
      estimate.states, scene.fidelity == Fidelity::shell ? "time steps" : "states",
      scene.fidelity == Fidelity::shell
          ? (" on " + std::to_string(long(estimate.nodes)) + " nodes").c_str()
          : "",
      std::ceil(estimate.memory_bytes / 1048576.0), estimate.output_bytes / 1048576.0);
  std::fflush(stdout);  // before the run's progress on stderr
  RunResult result;
  {
    exec::profiling::ScopedRegion phase("solve");
    if (scene.fidelity == Fidelity::shell) {
      std::optional<RunResult> finished =
          is_robot(scene) ? run_robot_fidelity(o, scene, out) : run_shell_fidelity(o, scene, out);
      if (!finished) return exit_success;  // --stop-after: the checkpoint is written
      result = std::move(*finished);
    } else {
      try {
        result = drivers::run_kinematic(scene, [] { return interrupt_signal() != 0; });
      } catch (const kinematic::SweepCancelled&) {
        throw_if_interrupted("the kinematic run stopped between two states; nothing written");
        throw;
      }
    }
  }
  if (const auto where = first_non_finite(result))
    throw ModelFailure("the run produced a non-finite value at " + *where +
                       "; no results written (a sign of a scene the model cannot resolve)");
  if (o.profile) collect_profile(result);
  write_results(out.results, result);
  if (!out.checkpoint.empty()) {
    // The complete results replace the checkpoint.
    std::error_code ignored;
    std::filesystem::remove(out.checkpoint, ignored);
  }
  write_backbones_xdmf(out.xdmf, out.results, result);
  if (!out.surfaces.empty()) write_surfaces_xdmf(out.surfaces, out.results, result);
  print_sweeps(result);
  if (!result.time_series.empty() && !std::isnan(max_lag_deg(result)))
    std::printf("time series: %zu states, largest lag of the distal section %.3e deg\n",
                result.time_series.front().values.size(), max_lag_deg(result));
  std::printf("results: %s\nParaView backbones: %s\n", out.results.c_str(), out.xdmf.c_str());
  if (!out.surfaces.empty())
    std::printf("ParaView surfaces: %s (Warp By Vector: displacement)\n", out.surfaces.c_str());
  if (!out.png.empty()) {
    render_plot(out.results, out.png);
    std::printf("plot: %s\n", out.png.c_str());
  }
  if (o.profile) print_profile(result);
  throw_if_interrupted(("the run completed; results " + out.results).c_str());
  if (o.json) std::printf("%s\n", json_summary(result, out.results, out.png).c_str());
  return exit_success;
}

int validate_command(const std::string& scene_path, const std::vector<Override>& overrides) {
  const Scene scene = load_scene(scene_path, overrides);
  std::printf("%s: valid scene \"%s\" (fidelity %s)\n", scene_path.c_str(), scene.name.c_str(),
              to_string(scene.fidelity));
  std::printf("  %-10s %7s %7s %7s %12s %12s %9s %9s\n", "tube", "OD", "ID", "wall", "EI [Nmm2]",
              "GJ [Nmm2]", "base", "tip");
  for (const auto& t : scene.tubes)
    std::printf("  %-10s %7.3f %7.3f %7.3f %12.1f %12.1f %9.2f %9.2f\n", t.name.c_str(),
                t.outer_diameter, t.inner_diameter(), t.wall, t.bending_stiffness(),
                t.torsional_stiffness(), t.base_position, t.tip_position());
  const auto& a = scene.actuation;
  std::printf("  actuation: tube \"%s\", %.2f -> %.2f deg, step %.3f deg, %s%s\n", a.tube.c_str(),
              a.from_deg, a.to_deg, a.step_deg, a.cw ? "cw " : "", a.ccw ? "ccw" : "");
  // For the paper's two-tube layout, the stability numbers of docs/kinematic.md.
  try {
    const auto m = kinematic::TwoTubeScalar::from_scene(scene);
    const auto folds = m.folds(0.0, 2.0 * std::numbers::pi);
    std::printf("  two-tube overlap L = %.2f mm, transmission lambda = %.3f mm: %s\n",
                m.overlap_length(), m.transmission_factor(),
                folds.empty() ? "monotone twist curve (no snap)" : "bistable: the robot snaps");
  } catch (const std::invalid_argument&) {
    // Not the paper's layout: nothing more to say.
  }
  return 0;
}

}  // namespace ctrfe::app
