// SPDX-License-Identifier: MIT
/// @file robot_assembly.cpp
/// Whole-run timing of a robot's assembly (apps/drivers/robot_assembly.hpp): straightening, then
/// the release of the holding forces by the tube-pair statics, for a robot scene at the shell
/// fidelity with --set overrides (e.g. shell.mesh, tube lengths).
///
///   build/perf/robot_assembly SCENE [--set key=value]... [--threads N] [--load-steps K]
///                             [--tolerance T] [--geometric-stiffness]
///
/// Prints the mesh, the straightened energy, then one JSON line: completed, wall seconds of the
/// straightening and of the release, load steps, cuts, Newton iterations, the energies, and on
/// failure the statics' diagnosis on stderr.

#include "apps/drivers/robot_assembly.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "core/exec/execution_space.hpp"
#include "core/model/shell_mesh_plan.hpp"
#include "io/scene_loader.hpp"

int main(int argc, char** argv) {
  using namespace ctrfe;
  using clock = std::chrono::steady_clock;
  if (argc < 2) {
    std::fprintf(stderr,
                 "usage: robot_assembly SCENE [--set key=value]... [--threads N] "
                 "[--load-steps K] [--tolerance T] [--geometric-stiffness]\n");
    return 2;
  }
  std::vector<Override> overrides{{"scene.fidelity", "\"shell\""}};
  int threads = 0;
  drivers::RobotAssemblyOptions options;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--set" && i + 1 < argc) {
      overrides.push_back(parse_override(argv[++i]));
    } else if (a == "--threads" && i + 1 < argc) {
      threads = std::atoi(argv[++i]);
    } else if (a == "--load-steps" && i + 1 < argc) {
      options.release.load_steps = std::atoi(argv[++i]);
    } else if (a == "--tolerance" && i + 1 < argc) {
      options.release.tolerance = std::atof(argv[++i]);
    } else if (a == "--geometric-stiffness") {
      options.contact.geometric_stiffness = true;
    } else {
      std::fprintf(stderr, "robot_assembly: unknown argument %s\n", a.c_str());
      return 2;
    }
  }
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
    const double s_straight = std::chrono::duration<double>(t1 - t0).count();
    const double s_release = std::chrono::duration<double>(t2 - t1).count();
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
