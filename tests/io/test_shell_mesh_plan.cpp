// SPDX-License-Identifier: MIT
// The shell fidelity's mesh presets and their plan (core/model/shell_mesh_plan.hpp): the counts
// against the meshes the mesher builds from the same specs (an independent count), the presets'
// defaults and their overrides through the scene loader, and the clearance rule on the paper's
// robots (0.015 mm between the tubes; the bore's sag of a 16-around MITC4 mesh is
// 1.11 (1 - cos(pi / 16)) = 0.0213 mm, closed form).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "core/mesh/tube_mesh.hpp"
#include "core/model/shell_mesh_plan.hpp"
#include "io/scene_error.hpp"
#include "io/scene_loader.hpp"

namespace ctrfe {
namespace {

std::string robot(const std::string& name) {
  return std::string(CTRFE_SOURCE_DIR) + "/scenes/" + name + ".toml";
}

Scene shell_scene(const std::string& name, std::vector<Override> more = {}) {
  more.insert(more.begin(), Override{"scene.fidelity", "\"shell\""});
  return load_scene(robot(name), more);
}

TEST(ShellMeshPlan, CountsAreThoseOfTheMeshesBuilt) {
  for (const char* preset : {"coarse", "medium", "paper"}) {
    const Scene scene = shell_scene("robot_c", {{"shell.mesh", std::string("\"") + preset + "\""}});
    const ShellMeshPlan plan = plan_shell_mesh(scene);
    ASSERT_EQ(plan.tubes.size(), 2u);
    long nodes = 0;
    for (std::size_t t = 0; t < 2; ++t) {
      const mesh::ShellMesh m = mesh::build_tube_mesh(tube_mesh_spec(scene.tubes[t], scene.shell));
      EXPECT_EQ(plan.tubes[t].nodes, long(m.nodes())) << preset;
      EXPECT_EQ(plan.tubes[t].elements, long(m.elements())) << preset;
      nodes += long(m.nodes());
    }
    EXPECT_EQ(plan.dofs, 5 * nodes);
  }
  // The paper preset's counts as the header states them (robot C).
  const ShellMeshPlan paper =
      plan_shell_mesh(shell_scene("robot_c", {{"shell.mesh", "\"paper\""}}));
  EXPECT_EQ(paper.tubes[0].elements, 2040);
  EXPECT_EQ(paper.tubes[1].elements, 2312);
  EXPECT_EQ(paper.dofs, 43860);
}

TEST(ShellMeshPlan, PresetsSetTheMeshKeysAndTheSceneOverridesThem) {
  const Scene coarse = shell_scene("robot_c", {{"shell.mesh", "\"coarse\""}});
  EXPECT_EQ(coarse.shell.element, "mitc6");
  EXPECT_EQ(coarse.shell.n_circ, 8);
  EXPECT_EQ(coarse.shell.element_length, 5.0);
  const Scene finer = shell_scene("robot_c", {{"shell.mesh", "\"paper\""}, {"shell.n_circ", "20"}});
  EXPECT_EQ(finer.shell.element, "mitc6");
  EXPECT_EQ(finer.shell.n_circ, 20);
  EXPECT_EQ(finer.shell.element_length, 2.5);
}

TEST(ShellMeshPlan, TheRobotsClearanceAndTheBoresSag) {
  const ShellMeshPlan plan =
      plan_shell_mesh(shell_scene("robot_c", {{"shell.mesh", "\"coarse\""}}));
  ASSERT_EQ(plan.interfaces.size(), 1u);
  EXPECT_NEAR(plan.interfaces[0].clearance, 0.015, 1e-12);
  EXPECT_LE(plan.interfaces[0].bore_sag, kSagPerClearance * 0.015);
  // The smallest resolving meshes: MITC4's chord closes form; MITC6 from the sampled quadratic.
  const double rho = 1.11, c = 0.015;
  const int n4 = resolving_n_circ("mitc4", rho, c);
  EXPECT_LE(rho * (1 - std::cos(std::numbers::pi / n4)), kSagPerClearance * c);
  EXPECT_GT(rho * (1 - std::cos(std::numbers::pi / (n4 - 1))), kSagPerClearance * c);
  EXPECT_EQ(n4, 61);
  EXPECT_EQ(resolving_n_circ("mitc6", rho, c), 7);
}

TEST(ShellMeshPlan, AMeshThatCannotSeeTheClearanceIsRefusedWithTheWayOut) {
  for (const char* name : {"robot_a", "robot_b", "robot_c"}) {
    try {
      (void)shell_scene(
          name,
          {{"shell.mesh", "\"custom\""}, {"shell.element", "\"mitc4\""}, {"shell.n_circ", "16"}});
      ADD_FAILURE() << name << ": accepted";
    } catch (const SceneError& e) {
      const std::string what = e.what();
      EXPECT_EQ(e.key(), "shell.n_circ") << what;
      EXPECT_NE(what.find("0.0213"), std::string::npos) << what;
      EXPECT_NE(what.find("0.015 mm clearance"), std::string::npos) << what;
      EXPECT_NE(what.find("n_circ >= 61 with mitc4"), std::string::npos) << what;
      EXPECT_NE(what.find("n_circ >= 7 with element = \"mitc6\""), std::string::npos) << what;
    }
    // The robots' own scenes choose a preset that resolves it.
    EXPECT_NO_THROW((void)shell_scene(name)) << name;
  }
}

}  // namespace
}  // namespace ctrfe
