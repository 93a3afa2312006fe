// SPDX-License-Identifier: MIT
/// @file robot_assembly.cpp
/// Whole-run timing of a robot's assembly (apps/drivers/robot_assembly.hpp): straightening, then
/// the release of the holding forces by the tube-pair statics, for a robot scene at the shell
/// fidelity with --set overrides (e.g. shell.mesh, tube lengths).
///
///   build/perf/robot_assembly SCENE [--set key=value]... [--threads N] [--load-steps K]
///                             [--tolerance T] [--max-cuts C] [--geometric-stiffness] [--eps-n E]
///                             [--symmetric] [--turn DEG
///                             [--turn-step DEG] [--profile]]
///                             [--dynamic [--damping C] [--friction MU] [--max-tip-turn DEG]
///                             [--easy-iterations N] [--keep-fraction F] [--line-search]
///                             [--barrier] [--dual-band K] [--no-extrapolation]
///                             [--normal-rate]]
///
/// --dynamic actuates the assembled robot in time (apps/drivers/robot_actuation.hpp) on the
/// scene's [actuation] sweep (set its range with --set actuation.to_deg=...) at
/// shell.rate_deg_per_s, one step per actuation.step_deg, the contact damping C [N s/mm^3] both
/// normal and tangential.
///
/// Prints the mesh, the straightened energy, then one JSON line: completed, wall seconds of the
/// straightening and of the release, load steps, cuts, Newton iterations, the energies, and on
/// failure the statics' diagnosis on stderr.

#include "apps/drivers/robot_assembly.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "apps/drivers/robot_actuation.hpp"
#include "apps/drivers/robot_turn.hpp"
#include "core/exec/execution_space.hpp"
#include "core/model/shell_mesh_plan.hpp"
#include "io/scene_loader.hpp"

int main(int argc, char** argv) {
  using namespace ctrfe;
  using clock = std::chrono::steady_clock;
  if (argc < 2) {
    std::fprintf(
        stderr,
        "usage: robot_assembly SCENE [--set key=value]... [--threads N] "
        "[--load-steps K] [--tolerance T] [--max-cuts C] [--geometric-stiffness] [--eps-n E] "
        "[--symmetric] [--fringe-band MM] [--closest-point] [--turn "
        "DEG [--turn-step DEG] [--profile]] [--dynamic [--damping C] [--friction MU] "
        "[--max-tip-turn DEG] [--easy-iterations N] [--keep-fraction F] [--line-search] "
        "[--barrier] [--dual-band K] [--no-extrapolation] [--normal-rate]]\n");
    return 2;
  }
  std::vector<Override> overrides{{"scene.fidelity", "\"shell\""}};
  int threads = 0;
  drivers::RobotAssemblyOptions options;
  drivers::StaticTurnOptions turn;
  turn.to_deg = 0.0;
  bool profile = false, dynamic = false;
  drivers::RobotActuationOptions actuation;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--set" && i + 1 < argc) {
      overrides.push_back(parse_override(argv[++i]));
    } else if (a == "--threads" && i + 1 < argc) {
      threads = std::atoi(argv[++i]);
    } else if (a == "--load-steps" && i + 1 < argc) {
      options.release.load_steps = std::atoi(argv[++i]);
    } else if (a == "--turn" && i + 1 < argc) {
      turn.to_deg = std::atof(argv[++i]);
    } else if (a == "--turn-step" && i + 1 < argc) {
      turn.step_deg = std::atof(argv[++i]);
    } else if (a == "--max-cuts" && i + 1 < argc) {
      options.release.max_cuts = std::atoi(argv[++i]);
    } else if (a == "--tolerance" && i + 1 < argc) {
      options.release.tolerance = std::atof(argv[++i]);
    } else if (a == "--eps-n" && i + 1 < argc) {
      options.contact.eps_N = std::atof(argv[++i]);
    } else if (a == "--easy-iterations" && i + 1 < argc) {
      actuation.stepping.easy_iterations = std::atoi(argv[++i]);
    } else if (a == "--fringe-band" && i + 1 < argc) {
      options.contact.projection.free_edge_band = std::atof(argv[++i]);
    } else if (a == "--keep-fraction" && i + 1 < argc) {
      actuation.dissipation.keep_fraction = std::atof(argv[++i]);
    } else if (a == "--closest-point") {
      options.contact.projection.normal_field = false;
    } else if (a == "--normal-rate") {
      actuation.dissipation.normal_rate_stiffness = true;
    } else if (a == "--barrier") {
      actuation.dissipation.iteration = contact::ContactIteration::barrier;
    } else if (a == "--no-extrapolation") {
      actuation.dissipation.extrapolate_multipliers = false;
    } else if (a == "--dual-band" && i + 1 < argc) {
      actuation.dissipation.dual_band = std::atof(argv[++i]);
    } else if (a == "--line-search") {
      actuation.newton.line_search = true;
    } else if (a == "--symmetric") {
      options.contact.symmetric = true;
    } else if (a == "--dynamic") {
      dynamic = true;
    } else if (a == "--damping" && i + 1 < argc) {
      actuation.dissipation.damping_normal = actuation.dissipation.damping_tangential =
          std::atof(argv[++i]);
    } else if (a == "--friction" && i + 1 < argc) {
      actuation.dissipation.friction = std::atof(argv[++i]);
    } else if (a == "--max-tip-turn" && i + 1 < argc) {
      actuation.max_tip_turn_deg = std::atof(argv[++i]);
    } else if (a == "--profile") {
      profile = true;
    } else if (a == "--geometric-stiffness") {
      options.contact.geometric_stiffness = true;
    } else {
      std::fprintf(stderr, "robot_assembly: unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  options.release.on_step = [](const contact::TubePairStaticStep& s) {
    std::fprintf(stderr, "  mu %.5f %s: %d Newton, residual %.2e, %d active, %d cuts, %.1f s\n",
                 s.load_factor, s.accepted ? "accepted" : "cut", s.iterations, s.residual, s.active,
                 s.cuts, s.seconds);
  };
  try {
    exec::initialize(threads);
    const Scene scene = load_scene(argv[1], overrides);
    const ShellMeshPlan plan = plan_shell_mesh(scene);
    std::printf("%s: %s, %d around, %g mm along: %ld elements, %ld DOF\n", scene.name.c_str(),
                scene.shell.element.c_str(), scene.shell.n_circ, scene.shell.element_length,
                plan.elements, plan.dofs);
    const auto t0 = clock::now();
    drivers::AssembledRobot r = drivers::straighten_robot(scene, options);
    const auto t1 = clock::now();
    std::printf("straightened: energy %.6g N mm, largest strain %.3g %%\n", r.straight_energy,
                100 * r.straightening_strain);
    std::fflush(stdout);
    bool completed = true;
    try {
      drivers::release_robot(r, options);
    } catch (const std::exception& e) {
      completed = false;
      std::fprintf(stderr, "%s\n", e.what());
    }
    const auto t2 = clock::now();
    if (completed && turn.to_deg > 0.0) {
      // The inner base turned statically: alpha_m, alpha(L) per step (to the branch's end).
      turn.on_step = [](const drivers::StaticTurnStep& s) {
        std::fprintf(stderr,
                     "  alpha_m %7.2f deg: alpha(L) %8.3f deg, %s, %ld Newton, %d cuts, %.1f s\n",
                     s.alpha_m_deg, s.alpha_L_deg, s.converged ? "converged" : "NOT converged",
                     s.newton, s.cuts, s.seconds);
      };
      turn.statics.on_step = {};
      const std::vector<drivers::TwistStation> before = drivers::twist_profile(r);
      turn_statically(r, turn);
      if (profile) {
        // What the turn changed along the robot: the transmission's twist, then alpha(s).
        const std::vector<drivers::TwistStation> after = drivers::twist_profile(r);
        const auto deg = [](double a) { return a * 180 / 3.141592653589793; };
        for (std::size_t k = 0; k < after.size(); ++k)
          std::printf(
              "  s %8.3f mm: inner twist %9.4f, outer twist %9.4f, alpha(s) %9.4f deg\n",
              after[k].s, deg(after[k].inner_twist - before[k].inner_twist),
              deg(after[k].outer_twist - before[k].outer_twist),
              deg(std::remainder(after[k].relative - before[k].relative, 2 * 3.141592653589793)));
      }
    }
    if (completed && dynamic) {
      actuation.legs = drivers::actuation_schedule(scene.actuation, scene.shell.rate_deg_per_s);
      actuation.dt = scene.actuation.step_deg / scene.shell.rate_deg_per_s;
      const double end = actuation.legs.back().t1;
      actuation.on_step = [end](const drivers::ActuationStep& s) {
        const double eta = s.time > 0 ? s.seconds * (end - s.time) / s.time : 0.0;
        std::fprintf(
            stderr,
            "  step %5ld t %.5f s dt %.2e %s alpha_m %7.2f alpha(L) %8.3f deg, %2d Newton, "
            "%d cuts, %4d contacts (%d unprojected), max %.3g N, U %.4g K %.3g D %.3g W %.4g mJ, "
            "%.0f s, ETA "
            "%.0f s\n",
            s.step, s.time, s.dt, s.direction.c_str(), s.alpha_m_deg, s.alpha_L_deg, s.newton,
            s.cuts, s.contacts, s.unprojected, s.max_lambda, s.strain_energy + s.contact_energy,
            s.kinetic_energy, s.damping_work, s.input_work, s.seconds, eta);
        if (s.cuts > 0) std::fprintf(stderr, "    last cut: %s\n", s.cut_reason.c_str());
      };
      const drivers::ActuationReport a = drivers::actuate_robot(r, actuation);
      if (!a.completed) std::fprintf(stderr, "%s\n", a.message.c_str());
      for (const drivers::TipSnap& sn : a.snaps)
        std::printf("snap %s at alpha_m %.2f deg: alpha(L) %.2f -> %.2f deg\n",
                    sn.direction.c_str(), sn.alpha_m_deg, sn.alpha_L_before_deg,
                    sn.alpha_L_after_deg);
      std::printf(
          "{\"actuation_completed\": %s, \"steps\": %ld, \"cuts\": %ld, \"newton\": %ld, "
          "\"seconds\": %.1f}\n",
          a.completed ? "true" : "false", a.totals.steps, a.totals.cuts, a.totals.newton_iterations,
          a.steps.empty() ? 0.0 : a.steps.back().seconds);
      completed = a.completed;
    }
    if (!completed) {
      // Where the contact force sits: the ten largest multipliers, by arc length and angle.
      std::vector<contact::ContactPoint> cp = r.pair->contacts();
      std::sort(cp.begin(), cp.end(),
                [](const auto& a, const auto& b) { return a.lambda > b.lambda; });
      for (std::size_t k = 0; k < std::min<std::size_t>(10, cp.size()); ++k) {
        const contact::ContactPoint& c = cp[k];
        const mesh::ShellMesh& m = c.role == 0 ? r.inner_mesh : r.outer_mesh;
        const auto n = static_cast<std::size_t>(c.node);
        std::fprintf(stderr,
                     "  lambda %.4g N at %s node %d, s = %.2f mm, angle %.1f deg, gap %.3g mm\n",
                     c.lambda, c.role == 0 ? "inner" : "outer", c.node, m.arc_length(n),
                     std::atan2(m.x(n, 1), m.x(n, 0)) * 180 / 3.141592653589793, c.gap);
      }
    }
    const double s_straight = std::chrono::duration<double>(t1 - t0).count();
    const double s_release = std::chrono::duration<double>(t2 - t1).count();
    std::fprintf(stderr, "  last step's residuals:");
    for (double h : r.release.last_residuals) std::fprintf(stderr, " %.3g", h);
    std::fprintf(stderr, "\n");
    std::printf(
        "{\"scene\": \"%s\", \"completed\": %s, \"dofs\": %ld, \"straighten_s\": %.3f, "
        "\"release_s\": %.3f, \"load_steps\": %d, \"cuts\": %d, \"newton\": %ld, "
        "\"straight_energy\": %.6g, \"assembled_energy\": %.6g}\n",
        scene.name.c_str(), completed ? "true" : "false", plan.dofs, s_straight, s_release,
        r.release.load_steps, r.release.cuts, r.release.iterations, r.straight_energy,
        r.assembled_energy);
    return completed ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "robot_assembly: %s\n", e.what());
    return 2;
  }
}
