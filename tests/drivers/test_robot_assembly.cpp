// SPDX-License-Identifier: MIT
// Tube assembly by alignment-relaxation (apps/drivers/robot_assembly.hpp) on the paper's robots:
// the straightened state against beam theory's bending energy, and the release: tubes of equal
// curvature (robots B and C) end stress-free in their own shapes; robot A's unequal tubes take the
// stiffness-weighted curvature of beam theory.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "apps/drivers/robot_assembly.hpp"
#include "io/scene_loader.hpp"

namespace ctrfe::drivers {
namespace {

using Vec3 = Eigen::Vector3d;

Scene robot(const std::string& name, const char* preset, std::vector<Override> more = {}) {
  more.insert(more.begin(),
              {{"scene.fidelity", "\"shell\""}, {"shell.mesh", std::string("\"") + preset + "\""}});
  return load_scene(std::string(CTRFE_SOURCE_DIR) + "/scenes/" + name + ".toml", more);
}

/// (1/2) E / (1 - nu^2) I kappa^2 L over both tubes' curved segments.
double beams_straightening_energy(const Scene& scene) {
  double e = 0.0;
  for (const Tube& t : scene.tubes)
    for (const Segment& seg : t.segments)
      if (seg.kind == SegmentKind::curved) {
        const double nu = t.material.poisson_ratio;
        e += 0.5 * t.material.youngs_modulus / (1 - nu * nu) * t.area_moment() * seg.length /
             (seg.radius * seg.radius);
      }
  return e;
}

// Straightened, every ring lies on the common axis at z = base_position + s (rigid ring motions,
// to round-off), and the strain energy converges to that of the straightened beams: the rings
// keep their shape, so the hoop strain is zero and the axial strain kappa y, which in plane
// stress stores (1/2) E / (1 - nu^2) I kappa^2 per unit length, I the annulus'. The closed form
// leaves out terms of order (kappa r)^2 (at most 3 (1.33 / 93)^2 = 6e-4 relative); the paper
// preset's section (17 around: faces within 4e-5 of the radius) adds < 1e-4. Asserted: the
// error falls from coarse to medium to paper, and at paper it is within 0.5 % (those two
// bounds, and the along-tube discretisation at 2.5 mm). The coarse and medium errors are data
// (docs/robots.md: 3.2-3.4 % and 0.60-0.65 %, the 5 mm elements' stiffening).
TEST(RobotAssembly, StraightenedTubesLieOnTheAxisAndConvergeToTheBeamsBendingEnergy) {
  for (const char* name : {"robot_a", "robot_b", "robot_c"}) {
    double previous = 1e300;
    for (const char* preset : {"coarse", "medium", "paper"}) {
      const Scene scene = robot(name, preset);
      const AssembledRobot r = straighten_robot(scene);
      const double expected = beams_straightening_energy(scene);
      const double error = std::abs(r.straight_energy / expected - 1.0);
      std::printf("%s %s: straightened energy %.6g N mm, the beams' %.6g (error %.2e)\n", name,
                  preset, r.straight_energy, expected, error);
      EXPECT_LT(error, previous) << name << " " << preset;
      previous = error;
      if (std::string(preset) == "paper") {
        EXPECT_LE(error, 5e-3) << name;
      }
      const struct {
        const kernels::ShellSystem* shell;
        const mesh::ShellMesh* mesh;
        double base;
      } tubes[2] = {{r.outer.get(), &r.outer_mesh, scene.tubes[0].base_position},
                    {r.inner.get(), &r.inner_mesh, scene.tubes[1].base_position}};
      for (const auto& t : tubes) {
        const double rho = std::hypot(t.mesh->x(0, 0), t.mesh->x(0, 1));  // the base ring's
        for (std::size_t n = 0; n < t.mesh->nodes(); ++n) {
          const Vec3 p = t.shell->position(n);
          EXPECT_NEAR(p.z(), t.base + t.mesh->arc_length(n), 1e-9) << name << " node " << n;
          EXPECT_NEAR(std::hypot(p.x(), p.y()), rho, 1e-9) << name << " node " << n;
        }
      }
      EXPECT_NEAR(r.straightening_strain,
                  0.5 * scene.tubes[0].outer_diameter / scene.tubes[0].segments[0].radius, 1e-15);
    }
  }
}

// Robots B and C (equal curvatures), their curved parts cut to 40 mm (the tips still level, as in
// the scenes) at the coarse preset: released, each tube is back in its own stress-free shape,
// concentric with the other, so the strain energy is that of the barrier's forces across the
// clearance only. Bound: the release's residual (1e-5 of the holding forces f) leaves an energy
// error of order (1e-5)^2 f K^-1 f ~ 1e-10 of the straightened energy, and the barrier's forces
// (eps_N / g ~ 1e-3 N a node) bend nothing measurable: asserted 1e-6 of it (a curvature left
// 1 % off its own would store 1e-4). Every node lies within the clearance (0.015 mm) of its
// stress-free place (the inner tube floats in the bore by at most that much).
TEST(RobotAssembly, EqualCurvaturesReleaseToTheTubesOwnStressFreeShapes) {
  for (const char* name : {"robot_b", "robot_c"}) {
    const Scene scene =
        robot(name, "coarse",
              {{"tubes[0].segments[0].length", "40.0"}, {"tubes[1].segments[1].length", "40.0"}});
    AssembledRobot r = straighten_robot(scene);
    ASSERT_NO_THROW(release_robot(r)) << name;
    std::printf(
        "%s (40 mm): straightened %.6g N mm, released %.3g N mm, %d steps, %ld Newton, %d cuts\n",
        name, r.straight_energy, r.assembled_energy, r.release.load_steps, r.release.iterations,
        r.release.cuts);
    EXPECT_LE(r.assembled_energy, 1e-6 * r.straight_energy) << name;
    double worst = 0.0;
    for (const auto& [shell, mesh] :
         {std::pair{r.outer.get(), &r.outer_mesh}, std::pair{r.inner.get(), &r.inner_mesh}})
      for (std::size_t n = 0; n < mesh->nodes(); ++n) {
        const Vec3 X(mesh->x(n, 0), mesh->x(n, 1), mesh->x(n, 2));
        worst = std::max(worst, (shell->position(n) - X).norm());
      }
    std::printf("  largest distance from the stress-free shape: %.3g mm\n", worst);
    EXPECT_LE(worst, 0.015) << name;
  }
}

// Robot A (outer R 242 mm, inner 260 mm) at the coarse preset: released, the overlap takes the
// stiffness-weighted curvature of beam theory, k = (EI_o k_o + EI_i k_i) / (EI_o + EI_i)
// (249.6 mm; the paper's figure is about 250 mm): with no load beyond the overlap, each section's
// total bending moment is zero. Measured: the circle through each tube's ring centres over
// s in [20, 130] mm of the outer tube (clear of the clamp and the tip by 20 mm). Bound: the
// clearance lets either tube's centreline stray from the common arc by up to c = 0.015 mm, against
// the fitted span's sagitta L^2 / (8 R) = 6.1 mm: 0.25 % of R; the coarse elements stiffen the two
// tubes unequally by at most their 3.4 %, which shifts the weights by < 0.06 %: 0.31 % in all.
TEST(RobotAssembly, UnequalCurvaturesTakeTheStiffnessWeightedCurvature) {
  const Scene scene = robot("robot_a", "coarse");
  AssembledRobot r = straighten_robot(scene);
  ASSERT_NO_THROW(release_robot(r));
  const Tube &to = scene.tubes[0], &ti = scene.tubes[1];
  const double EIo = to.area_moment(), EIi = ti.area_moment();  // equal E, nu
  const double ko = 1.0 / to.segments[0].radius, ki = 1.0 / ti.segments[1].radius;
  const double expected = (EIo + EIi) / (EIo * ko + EIi * ki);
  const double Ro = fitted_arc_radius(*r.outer, r.outer_mesh, 20.0, 130.0);
  const double Ri = fitted_arc_radius(*r.inner, r.inner_mesh, 18.0 + 20.0, 18.0 + 130.0);
  std::printf(
      "robot A: assembled radius outer %.3f mm, inner %.3f mm, beam theory %.3f mm "
      "(%+.3f %%, %+.3f %%); %d steps, %ld Newton, %d cuts, energy %.4g N mm\n",
      Ro, Ri, expected, 100 * (Ro / expected - 1), 100 * (Ri / expected - 1), r.release.load_steps,
      r.release.iterations, r.release.cuts, r.assembled_energy);
  EXPECT_NEAR(Ro / expected, 1.0, 3.1e-3);
  EXPECT_NEAR(Ri / expected, 1.0, 3.1e-3);
}

}  // namespace
}  // namespace ctrfe::drivers
