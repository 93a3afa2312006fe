// SPDX-License-Identifier: MIT
// Tube assembly by alignment-relaxation (apps/drivers/robot_assembly.hpp) on the paper's robots at
// the coarse preset (MITC6, 8 around, 5 mm along): the straightened, held state. (The release to
// the bent equilibrium is not tested yet: on robot C Newton cycles at the tips' contact midway,
// docs/robots.md.)
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "apps/drivers/robot_assembly.hpp"
#include "io/scene_loader.hpp"

namespace ctrfe::drivers {
namespace {

using Vec3 = Eigen::Vector3d;

Scene robot(const std::string& name, const char* preset) {
  return load_scene(
      std::string(CTRFE_SOURCE_DIR) + "/scenes/" + name + ".toml",
      {{"scene.fidelity", "\"shell\""}, {"shell.mesh", std::string("\"") + preset + "\""}});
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

}  // namespace
}  // namespace ctrfe::drivers
