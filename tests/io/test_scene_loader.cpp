// SPDX-License-Identifier: MIT
/// @file test_scene_loader.cpp
/// Scene loader: the paper's robots load with the published geometry; every kind of bad input is
/// rejected naming the file, the exact key and the allowed range; `--set` overrides act on the
/// table before validation, and the resolved text reproduces the scene.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "io/scene_loader.hpp"

namespace ctrfe {
namespace {

const std::string source_dir = CTRFE_SOURCE_DIR;

std::string scene_path(const std::string& name) { return source_dir + "/scenes/" + name + ".toml"; }

/// A valid two-tube scene, robot C's geometry with a distinct outer radius (100 mm) so that each
/// edit below hits one place. Each rejection test breaks one thing in it.
const std::string two_tubes = R"(
[scene]
name = "two_tubes"
fidelity = "kinematic"

[materials.nitinol]
youngs_modulus = 48870.0
poisson_ratio = 0.3
density = 6.45e-9

[[tubes]]
name = "outer"
outer_diameter = 2.66
wall = 0.22
material = "nitinol"
segments = [ { kind = "curved", length = 150.0, radius = 100.0 } ]

[[tubes]]
name = "inner"
outer_diameter = 2.19
wall = 0.44
material = "nitinol"
base_position = -18.0
segments = [ { kind = "straight", length = 18.0 },
             { kind = "curved", length = 150.0, radius = 93.0 } ]

[actuation]
tube = "inner"
step_deg = 1.0

[kinematic]
backbone_points = 121
)";

/// One tube, every optional table left out: what the defaults give.
const std::string minimal = R"(
[scene]
name = "minimal"

[[tubes]]
name = "only"
outer_diameter = 2
wall = 0.5
material = "nitinol"
segments = [ { kind = "straight", length = 150 } ]
)";

/// `text` with its single occurrence of `from` replaced by `to`; a test whose edit misses fails.
std::string edit(const std::string& text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  if (at == std::string::npos || text.find(from, at + 1) != std::string::npos) {
    ADD_FAILURE() << "edit: \"" << from << "\" does not occur exactly once";
    return text;
  }
  std::string out = text;
  out.replace(at, from.size(), to);
  return out;
}

/// Passes when `load` throws a SceneError naming `file` and `key` exactly, with `phrase` in what().
::testing::AssertionResult rejected_by(const std::function<Scene()>& load, const std::string& file,
                                       const std::string& key, const std::string& phrase) {
  try {
    load();
  } catch (const SceneError& e) {
    const std::string what = e.what();
    if (e.file() != file) {
      return ::testing::AssertionFailure() << "file \"" << e.file() << "\" in: " << what;
    }
    if (e.key() != key) {
      return ::testing::AssertionFailure()
             << "key \"" << e.key() << "\", expected \"" << key << "\", in: " << what;
    }
    if (what.find(phrase) == std::string::npos) {
      return ::testing::AssertionFailure() << "no \"" << phrase << "\" in: " << what;
    }
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure() << "accepted; expected an error at \"" << key << "\"";
}

::testing::AssertionResult rejected(const std::string& text, const std::string& key,
                                    const std::string& phrase,
                                    const std::vector<Override>& overrides = {}) {
  return rejected_by([&] { return parse_scene(text, "test.toml", overrides); }, "test.toml", key,
                     phrase);
}

/// Overrides of two_tubes that are wrong as paths are reported against "--set", not the file.
::testing::AssertionResult override_rejected(const std::string& text, const std::string& key,
                                             const std::string& phrase) {
  return rejected_by([&] { return parse_scene(two_tubes, "test.toml", {parse_override(text)}); },
                     "--set", key, phrase);
}

// ---- The paper's robots ----------------------------------------------------------------------

struct PaperRobot {
  std::string name;
  double rho_outer;
  double rho_inner;
};

class SceneLoaderRobot : public ::testing::TestWithParam<PaperRobot> {};

TEST_P(SceneLoaderRobot, LoadsThePublishedGeometry) {
  const PaperRobot& robot = GetParam();
  const Scene scene = load_scene(scene_path(robot.name));
  EXPECT_EQ(scene.source, scene_path(robot.name));
  EXPECT_EQ(scene.name, robot.name);
  EXPECT_EQ(scene.fidelity, Fidelity::kinematic);
  ASSERT_EQ(scene.tubes.size(), 2u);

  const Tube& outer = scene.tubes[0];
  EXPECT_EQ(outer.name, "outer");
  EXPECT_DOUBLE_EQ(outer.outer_diameter, 2.66);
  EXPECT_DOUBLE_EQ(outer.wall, 0.22);
  EXPECT_DOUBLE_EQ(outer.base_position, 0.0);
  EXPECT_DOUBLE_EQ(outer.base_rotation, 0.0);
  ASSERT_EQ(outer.segments.size(), 1u);
  EXPECT_EQ(outer.segments[0].kind, SegmentKind::curved);
  EXPECT_DOUBLE_EQ(outer.segments[0].length, 150.0);
  EXPECT_DOUBLE_EQ(outer.segments[0].radius, robot.rho_outer);

  const Tube& inner = scene.tubes[1];
  EXPECT_EQ(inner.name, "inner");
  EXPECT_DOUBLE_EQ(inner.outer_diameter, 2.19);
  EXPECT_DOUBLE_EQ(inner.wall, 0.44);
  EXPECT_DOUBLE_EQ(inner.base_position, -18.0);
  ASSERT_EQ(inner.segments.size(), 2u);
  EXPECT_EQ(inner.segments[0].kind, SegmentKind::straight);
  EXPECT_DOUBLE_EQ(inner.segments[0].length, 18.0);
  EXPECT_EQ(inner.segments[1].kind, SegmentKind::curved);
  EXPECT_DOUBLE_EQ(inner.segments[1].length, 150.0);
  EXPECT_DOUBLE_EQ(inner.segments[1].radius, robot.rho_inner);

  for (const Tube& tube : scene.tubes) {
    EXPECT_EQ(tube.material.name, "nitinol");
    EXPECT_DOUBLE_EQ(tube.material.youngs_modulus, 48870.0);
    EXPECT_DOUBLE_EQ(tube.material.poisson_ratio, 0.3);
    EXPECT_DOUBLE_EQ(tube.material.density, 6.45e-9);
  }
}

TEST_P(SceneLoaderRobot, SweepsTheInnerTubeAndNamesItsOutputs) {
  const PaperRobot& robot = GetParam();
  const Scene scene = load_scene(scene_path(robot.name));
  EXPECT_EQ(scene.actuation.tube, "inner");
  EXPECT_EQ(scene.actuation.tube_index, 1u);
  EXPECT_DOUBLE_EQ(scene.actuation.from_deg, 0.0);
  EXPECT_DOUBLE_EQ(scene.actuation.to_deg, 360.0);
  EXPECT_DOUBLE_EQ(scene.actuation.step_deg, 1.0);
  EXPECT_TRUE(scene.actuation.cw);
  EXPECT_TRUE(scene.actuation.ccw);
  EXPECT_EQ(scene.kinematic.motor_relation, MotorRelation::derived);
  EXPECT_EQ(scene.output.file, "results/" + robot.name + ".h5");
  EXPECT_EQ(scene.output.plot, "results/" + robot.name + ".png");
}

INSTANTIATE_TEST_SUITE_P(Paper, SceneLoaderRobot,
                         ::testing::Values(PaperRobot{"robot_a", 242.0, 260.0},
                                           PaperRobot{"robot_b", 154.0, 154.0},
                                           PaperRobot{"robot_c", 93.0, 93.0}),
                         [](const auto& test) { return test.param.name; });

TEST(SceneLoaderRobots, InnerTubeStiffnessMatchesAHandComputation) {
  // I = pi/64 (2.19^4 - 1.31^4) = pi/64 (23.00257521 - 2.94499921) = 0.98457396 mm^4
  // EI = 48870 I = 48116.129 N mm^2;  GJ = E/(2 (1 + 0.3)) 2 I = 37012.407 N mm^2
  const Tube inner =
      load_scene(scene_path("robot_c")).tubes[1];  // a copy: the Scene is a temporary
  EXPECT_NEAR(inner.inner_diameter(), 1.31, 1e-12);
  EXPECT_NEAR(inner.area_moment(), 0.98457396, 1e-8);
  EXPECT_NEAR(inner.bending_stiffness(), 48116.129, 1e-3);
  EXPECT_NEAR(inner.torsional_stiffness(), 37012.407, 1e-3);
}

// ---- Defaults --------------------------------------------------------------------------------

TEST(SceneLoaderDefaults, FillEveryOptionalKey) {
  const Scene scene = parse_scene(minimal, "minimal.toml");
  EXPECT_EQ(scene.source, "minimal.toml");
  EXPECT_EQ(scene.description, "");
  EXPECT_EQ(scene.fidelity, Fidelity::kinematic);
  ASSERT_EQ(scene.tubes.size(), 1u);
  const Tube& tube = scene.tubes[0];
  EXPECT_DOUBLE_EQ(tube.base_position, 0.0);
  EXPECT_DOUBLE_EQ(tube.base_rotation, 0.0);
  EXPECT_DOUBLE_EQ(tube.segments[0].length, 150.0);  // an integer where a float is expected

  EXPECT_EQ(scene.actuation.tube, "only");  // a single tube needs no actuation.tube
  EXPECT_EQ(scene.actuation.tube_index, 0u);
  EXPECT_DOUBLE_EQ(scene.actuation.from_deg, 0.0);
  EXPECT_DOUBLE_EQ(scene.actuation.to_deg, 360.0);
  EXPECT_DOUBLE_EQ(scene.actuation.step_deg, 1.0);
  EXPECT_TRUE(scene.actuation.cw);
  EXPECT_TRUE(scene.actuation.ccw);

  // The kinematic defaults are KinematicOptions' member initialisers.
  const KinematicOptions defaults;
  EXPECT_EQ(scene.kinematic.motor_relation, MotorRelation::derived);
  EXPECT_EQ(scene.kinematic.max_phase_step, defaults.max_phase_step);
  EXPECT_EQ(scene.kinematic.newton_tolerance, 1e-12);
  EXPECT_EQ(scene.kinematic.max_newton_iterations, 30);
  EXPECT_EQ(scene.kinematic.backbone_points, 121);

  EXPECT_EQ(scene.output.file, "results/minimal.h5");
  EXPECT_EQ(scene.output.plot, "results/minimal.png");
}

TEST(SceneLoaderDefaults, BuiltInNitinolWithoutMaterials) {
  const Material m = parse_scene(minimal, "minimal.toml").tubes[0].material;
  EXPECT_EQ(m.name, "nitinol");
  EXPECT_EQ(m.youngs_modulus, nitinol().youngs_modulus);
  EXPECT_EQ(m.poisson_ratio, nitinol().poisson_ratio);
  EXPECT_EQ(m.density, nitinol().density);
}

TEST(SceneLoaderDefaults, ExplicitNitinolOverridesTheBuiltIn) {
  const std::string text = edit(two_tubes, "youngs_modulus = 48870.0", "youngs_modulus = 50000.0");
  EXPECT_EQ(parse_scene(text, "test.toml").tubes[0].material.youngs_modulus, 50000.0);
}

TEST(SceneLoaderDefaults, PlotFollowsTheResultsFile) {
  const std::string text = minimal + "\n[output]\nfile = \"out/run.h5\"\n";
  const OutputOptions output = parse_scene(text, "test.toml").output;
  EXPECT_EQ(output.file, "out/run.h5");
  EXPECT_EQ(output.plot, "out/run.png");
}

TEST(SceneLoaderDefaults, BaseRotationIsStoredInRadians) {
  const std::string text =
      edit(minimal, "name = \"only\"", "name = \"only\"\nbase_rotation_deg = 90");
  EXPECT_DOUBLE_EQ(parse_scene(text, "test.toml").tubes[0].base_rotation, std::numbers::pi / 2.0);
}

TEST(SceneLoaderDefaults, AcceptsEveryFidelityAndOneDirection) {
  for (const auto& [word, fidelity] :
       {std::pair{"rod", Fidelity::rod}, std::pair{"shell", Fidelity::shell}}) {
    // Two tubes in shells need a mesh that resolves their clearance (test_shell_mesh_plan.cpp).
    const std::string text =
        edit(two_tubes, "fidelity = \"kinematic\"", std::string("fidelity = \"") + word + "\"") +
        "\n[shell]\nmesh = \"coarse\"\n";
    EXPECT_EQ(parse_scene(text, "test.toml").fidelity, fidelity) << word;
  }
  const std::string ccw_only =
      edit(two_tubes, "step_deg = 1.0", "step_deg = 1.0\ndirections = [\"ccw\"]");
  const ActuationSweep sweep = parse_scene(ccw_only, "test.toml").actuation;
  EXPECT_FALSE(sweep.cw);
  EXPECT_TRUE(sweep.ccw);
}

// ---- Rejections ------------------------------------------------------------------------------

TEST(SceneLoaderRejects, UnknownKeys) {
  EXPECT_TRUE(rejected("colour = \"red\"\n" + two_tubes, "colour", "unknown key"));
  EXPECT_TRUE(rejected(edit(two_tubes, "name = \"inner\"", "name = \"inner\"\ncolour = \"red\""),
                       "tubes[1].colour", "unknown key; allowed here: \"name\""));
  EXPECT_TRUE(rejected(edit(two_tubes, "radius = 100.0 }", "radius = 100.0, twist = 1 }"),
                       "tubes[0].segments[0].twist", "unknown key"));
  EXPECT_TRUE(rejected(edit(two_tubes, "backbone_points = 121", "backbone_point = 121"),
                       "kinematic.backbone_point", "\"backbone_points\""));
}

TEST(SceneLoaderRejects, MissingRequiredKeys) {
  EXPECT_TRUE(rejected(edit(two_tubes, "outer_diameter = 2.66\n", ""), "tubes[0].outer_diameter",
                       "missing required key; expected a number in [0.01, 100]"));
  EXPECT_TRUE(
      rejected(edit(two_tubes, "wall = 0.22\n", ""), "tubes[0].wall",
               "missing required key; expected a number >= outer_diameter/200 = 0.0133 and < "
               "outer_diameter/2"));
  EXPECT_TRUE(rejected(edit(two_tubes, "name = \"two_tubes\"\n", ""), "scene.name",
                       "missing required key"));
  EXPECT_TRUE(rejected(edit(two_tubes, ", radius = 93.0", ""), "tubes[1].segments[1].radius",
                       "missing required key; expected a number in (0, 10000000]"));
  EXPECT_TRUE(rejected(edit(two_tubes, "tube = \"inner\"\n", ""), "actuation.tube",
                       "expected one of \"outer\", \"inner\""));
  EXPECT_TRUE(
      rejected(minimal.substr(0, minimal.find("[[tubes]]")), "tubes", "needs at least one tube"));
}

TEST(SceneLoaderRejects, WrongTypes) {
  EXPECT_TRUE(rejected(edit(two_tubes, "outer_diameter = 2.66", "outer_diameter = \"2.66\""),
                       "tubes[0].outer_diameter", "expected a number, got string"));
  EXPECT_TRUE(rejected(edit(two_tubes, "backbone_points = 121", "backbone_points = 121.0"),
                       "kinematic.backbone_points", "expected an integer, got float"));
  EXPECT_TRUE(rejected(edit(two_tubes, "name = \"two_tubes\"", "name = 7"), "scene.name",
                       "expected a string, got integer"));
  EXPECT_TRUE(rejected(edit(two_tubes, "[actuation]", "[actuation]\ndirections = \"cw\""),
                       "actuation.directions", "expected an array, got string"));
  EXPECT_TRUE(rejected("scene = 1\n" + two_tubes.substr(two_tubes.find("[[tubes]]")), "scene",
                       "expected a table, got integer"));
}

TEST(SceneLoaderRejects, NegativeWall) {
  EXPECT_TRUE(rejected(
      edit(two_tubes, "wall = 0.22", "wall = -0.1"), "tubes[0].wall",
      "must be >= outer_diameter/200 = 0.0133 and < outer_diameter/2 = 1.33 mm (got -0.1)"));
}

TEST(SceneLoaderRejects, WallOfHalfTheDiameter) {
  EXPECT_TRUE(rejected(edit(two_tubes, "wall = 0.44", "wall = 1.095"), "tubes[1].wall",
                       "< outer_diameter/2 = 1.095 mm (got 1.095)"));
}

TEST(SceneLoaderRejects, InnerTubeThatDoesNotFit) {
  EXPECT_TRUE(rejected(
      edit(two_tubes, "outer_diameter = 2.19", "outer_diameter = 2.7"), "tubes[1].outer_diameter",
      "tube \"inner\" (OD 2.7 mm) does not fit inside tube \"outer\" (ID 2.22 mm); "
      "tubes are listed outermost first"));
  // Equal to the ID leaves no clearance: also refused.
  EXPECT_TRUE(rejected(edit(two_tubes, "outer_diameter = 2.19", "outer_diameter = 2.22"),
                       "tubes[1].outer_diameter", "does not fit inside"));
}

TEST(SceneLoaderRejects, DuplicateTubeName) {
  EXPECT_TRUE(rejected(edit(two_tubes, "name = \"inner\"", "name = \"outer\""), "tubes[1].name",
                       "duplicate tube name \"outer\""));
}

TEST(SceneLoaderRejects, UnknownMaterial) {
  EXPECT_TRUE(rejected(
      edit(two_tubes, "wall = 0.22\nmaterial = \"nitinol\"", "wall = 0.22\nmaterial = \"steel\""),
      "tubes[0].material", "unknown material \"steel\"; defined: \"nitinol\""));
}

TEST(SceneLoaderRejects, RadiusOnAStraightSegment) {
  EXPECT_TRUE(rejected(edit(two_tubes, "length = 18.0 }", "length = 18.0, radius = 50.0 }"),
                       "tubes[1].segments[0].radius", "not allowed on a straight segment"));
}

TEST(SceneLoaderRejects, StepNotPositive) {
  EXPECT_TRUE(rejected(edit(two_tubes, "step_deg = 1.0", "step_deg = 0"), "actuation.step_deg",
                       "must be > 0 (got 0)"));
  EXPECT_TRUE(rejected(edit(two_tubes, "step_deg = 1.0", "step_deg = -1.0"), "actuation.step_deg",
                       "must be > 0 (got -1)"));
  EXPECT_TRUE(rejected(edit(two_tubes, "step_deg = 1.0", "step_deg = 400.0"), "actuation.step_deg",
                       "<= to_deg - from_deg = 360"));
}

TEST(SceneLoaderRejects, ToNotAboveFrom) {
  EXPECT_TRUE(
      rejected(edit(two_tubes, "step_deg = 1.0", "step_deg = 1.0\nfrom_deg = 90\nto_deg = 90"),
               "actuation.to_deg", "must be > from_deg = 90 (got 90)"));
  EXPECT_TRUE(rejected(edit(two_tubes, "step_deg = 1.0", "step_deg = 1.0\nto_deg = 3601"),
                       "actuation.to_deg", "must be in [-3600, 3600] (got 3601)"));
  EXPECT_TRUE(
      rejected(edit(two_tubes, "step_deg = 1.0", "step_deg = 1.0\nfrom_deg = -10\nto_deg = 3591"),
               "actuation.to_deg", "must be <= 3600 (got 3601)"));
}

TEST(SceneLoaderRejects, BadMotorRelation) {
  EXPECT_TRUE(rejected(edit(two_tubes, "[kinematic]", "[kinematic]\nmotor_relation = \"exact\""),
                       "kinematic.motor_relation",
                       "must be one of \"derived\", \"paper\" (got \"exact\")"));
}

TEST(SceneLoaderRejects, OutOfRangeNumbers) {
  EXPECT_TRUE(rejected(edit(two_tubes, "poisson_ratio = 0.3", "poisson_ratio = 0.5"),
                       "materials.nitinol.poisson_ratio", "must be in (-1, 0.5) (got 0.5)"));
  EXPECT_TRUE(rejected(edit(two_tubes, "backbone_points = 121", "backbone_points = 1"),
                       "kinematic.backbone_points", "must be an integer in [2, 100000] (got 1)"));
  EXPECT_TRUE(rejected(edit(two_tubes, "[kinematic]", "[kinematic]\nnewton_tolerance = 1e-16"),
                       "kinematic.newton_tolerance", "must be in [1e-15, 0.001]"));
  EXPECT_TRUE(rejected(edit(two_tubes, "[kinematic]", "[kinematic]\nmax_phase_step = nan"),
                       "kinematic.max_phase_step", "must be in [0.001, 0.5]"));
  EXPECT_TRUE(rejected(edit(two_tubes, "base_position = -18.0", "base_position = -168.0"),
                       "tubes[1].base_position", "must be > 0 (beyond the front plate at s = 0)"));
  EXPECT_TRUE(rejected(edit(two_tubes, "base_position = -18.0", "base_position = 10001"),
                       "tubes[1].base_position", "must be in [-10000, 10000] (got 10001)"));
}

TEST(SceneLoaderRejects, BadWords) {
  EXPECT_TRUE(rejected(edit(two_tubes, "name = \"two_tubes\"", "name = \"two tubes\""),
                       "scene.name", "characters of [A-Za-z0-9_-]"));
  // Names become file names (at most 255 bytes): 100 characters at most.
  EXPECT_TRUE(
      rejected(edit(two_tubes, "name = \"two_tubes\"", "name = \"" + std::string(101, 'x') + "\""),
               "scene.name",
               "at most 100 characters of [A-Za-z0-9_-] (got \"" + std::string(40, 'x') +
                   "...\", 101 characters)"));
  EXPECT_TRUE(
      rejected(edit(two_tubes, "name = \"inner\"", "name = \"" + std::string(200, 'y') + "\""),
               "tubes[1].name", "at most 100 characters"));
  EXPECT_TRUE(rejected(edit(two_tubes, "fidelity = \"kinematic\"", "fidelity = \"fem\""),
                       "scene.fidelity", "\"kinematic\", \"rod\", \"shell\""));
  EXPECT_TRUE(rejected(edit(two_tubes, "tube = \"inner\"", "tube = \"middle\""), "actuation.tube",
                       "unknown tube \"middle\"; tubes: \"outer\", \"inner\""));
  EXPECT_TRUE(rejected(edit(two_tubes, "[actuation]", "[actuation]\ndirections = [\"cw\", \"cw\"]"),
                       "actuation.directions[1]", "duplicate direction \"cw\""));
  EXPECT_TRUE(rejected(edit(two_tubes, "[actuation]", "[actuation]\ndirections = []"),
                       "actuation.directions", "at least one of \"cw\", \"ccw\""));
  EXPECT_TRUE(rejected(edit(two_tubes, "kind = \"straight\"", "kind = \"helix\""),
                       "tubes[1].segments[0].kind", "must be one of \"straight\", \"curved\""));
}

TEST(SceneLoaderRejects, EmptyMaterialsAndSegments) {
  EXPECT_TRUE(rejected(minimal + "[materials]\n", "materials", "at least one material"));
  EXPECT_TRUE(rejected(edit(minimal, "[ { kind = \"straight\", length = 150 } ]", "[]"),
                       "tubes[0].segments", "at least one segment"));
}

TEST(SceneLoaderRejects, TomlSyntaxError) {
  // The broken line is line 3 of the text.
  const std::string text = "[scene]\nname = \"x\"\ndescription = = \"y\"\n";
  EXPECT_TRUE(rejected(text, "", "test.toml: 3:"));
  EXPECT_TRUE(rejected(text, "", "TOML syntax error"));
}

TEST(SceneLoaderRejects, MissingFile) {
  const std::string path = source_dir + "/scenes/no_such_scene.toml";
  EXPECT_TRUE(rejected_by([&] { return load_scene(path); }, path, "", "cannot read scene file"));
  EXPECT_TRUE(rejected_by([&] { return load_scene(source_dir + "/scenes"); },
                          source_dir + "/scenes", "", "cannot read scene file"));
}

/// Inputs that once got through, or would: each file says on a line `# expect-key: KEY` which
/// key its error must name (empty for a syntax error).
TEST(SceneLoaderBadScenes, EveryFileIsRejectedAtItsKey) {
  const std::filesystem::path folder = source_dir + "/tests/io/bad_scenes";
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    if (entry.path().extension() == ".toml") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 6u) << folder;
  for (const auto& file : files) {
    std::ifstream in(file);
    std::string line, key;
    bool found = false;
    const std::string tag = "# expect-key:";
    while (!found && std::getline(in, line)) {
      if (line.rfind(tag, 0) != 0) continue;
      found = true;
      key = line.substr(tag.size());
      key.erase(0, key.find_first_not_of(' '));
    }
    ASSERT_TRUE(found) << file << " has no \"" << tag << "\" line";
    EXPECT_TRUE(rejected_by([&] { return load_scene(file.string()); }, file.string(), key, ""))
        << file;
  }
}

// ---- Overrides -------------------------------------------------------------------------------

TEST(SceneLoaderOverrides, ParseOverrideSplitsAtTheFirstEquals) {
  const Override o = parse_override("scene.description=a=b");
  EXPECT_EQ(o.key, "scene.description");
  EXPECT_EQ(o.value, "a=b");
  for (const std::string text : {"scene.name", "=3", " =3"}) {
    try {
      parse_override(text);
      ADD_FAILURE() << "accepted \"" << text << "\"";
    } catch (const SceneError& e) {
      EXPECT_EQ(e.file(), "--set");
      EXPECT_EQ(e.key(), text);
      EXPECT_NE(std::string(e.what()).find("expected key=value"), std::string::npos);
    }
  }
}

TEST(SceneLoaderOverrides, ByTubeName) {
  const Scene scene = parse_scene(two_tubes, "test.toml", {parse_override("tubes.inner.wall=0.3")});
  EXPECT_DOUBLE_EQ(scene.tubes[1].wall, 0.3);
  EXPECT_DOUBLE_EQ(scene.tubes[0].wall, 0.22);
}

TEST(SceneLoaderOverrides, ByIndex) {
  const Scene scene = parse_scene(two_tubes, "test.toml",
                                  {parse_override("tubes[0].segments[0].radius=120"),
                                   parse_override("tubes.inner.segments[1].radius=80.5")});
  EXPECT_DOUBLE_EQ(scene.tubes[0].segments[0].radius, 120.0);
  EXPECT_DOUBLE_EQ(scene.tubes[1].segments[1].radius, 80.5);
}

TEST(SceneLoaderOverrides, CreatesAMissingTable) {
  const Scene scene =
      parse_scene(minimal, "test.toml", {parse_override("kinematic.motor_relation=paper")});
  EXPECT_EQ(scene.kinematic.motor_relation, MotorRelation::paper);
}

TEST(SceneLoaderOverrides, ValuesAreTomlOrBareStrings) {
  const Scene scene = parse_scene(
      two_tubes, "test.toml",
      {parse_override("scene.description=hello world"), parse_override("scene.fidelity=\"rod\""),
       parse_override("actuation.directions=[\"ccw\"]"), parse_override("actuation.step_deg=0.5")});
  EXPECT_EQ(scene.description, "hello world");
  EXPECT_EQ(scene.fidelity, Fidelity::rod);
  EXPECT_FALSE(scene.actuation.cw);
  EXPECT_TRUE(scene.actuation.ccw);
  EXPECT_DOUBLE_EQ(scene.actuation.step_deg, 0.5);
}

TEST(SceneLoaderOverrides, ApplyInOrder) {
  const Scene scene =
      parse_scene(two_tubes, "test.toml",
                  {parse_override("actuation.step_deg=2"), parse_override("actuation.step_deg=3")});
  EXPECT_DOUBLE_EQ(scene.actuation.step_deg, 3.0);
}

TEST(SceneLoaderOverrides, OverriddenValuesAreValidated) {
  EXPECT_TRUE(rejected(two_tubes, "tubes[1].wall", "must be >= outer_diameter/200",
                       {parse_override("tubes.inner.wall=-1")}));
  EXPECT_TRUE(rejected(two_tubes, "tubes[1].colour", "unknown key",
                       {parse_override("tubes.inner.colour=red")}));
  EXPECT_TRUE(rejected(two_tubes, "tubes[1].wall", "expected a number, got string",
                       {parse_override("tubes.inner.wall=thin")}));
}

TEST(SceneLoaderOverrides, BadKeyPaths) {
  for (const std::string key : {"tubes..wall", "tubes[x].wall", "tubes[1", "tubes[1]x.wall",
                                ".scene.name", "scene.name."}) {
    EXPECT_TRUE(override_rejected(key + "=1", key, "malformed key path")) << key;
  }
  EXPECT_TRUE(override_rejected("tubes.middle.wall=1", "tubes.middle.wall",
                                "no entry of `tubes` has name = \"middle\""));
  EXPECT_TRUE(override_rejected("scene.name.x=1", "scene.name.x", "`scene.name` is a string"));
  EXPECT_TRUE(override_rejected("scene[0].name=x", "scene[0].name", "`scene` is a table"));
}

TEST(SceneLoaderOverrides, IndexOutOfRange) {
  EXPECT_TRUE(override_rejected("tubes[2].wall=0.1", "tubes[2].wall",
                                "index 2 is out of range: `tubes` has 2 entries"));
  EXPECT_TRUE(override_rejected("tubes.inner.segments[2].length=5",
                                "tubes.inner.segments[2].length",
                                "`tubes.inner.segments` has 2 entries"));
  EXPECT_TRUE(
      override_rejected("output.layers[0].x=1", "output.layers[0].x", "`output.layers` is absent"));
}

TEST(SceneLoaderOverrides, LoadSceneAppliesThem) {
  const Scene scene = load_scene(scene_path("robot_c"), {parse_override("tubes[1].wall=0.4")});
  EXPECT_DOUBLE_EQ(scene.tubes[1].wall, 0.4);
  EXPECT_EQ(scene.source, scene_path("robot_c"));
}

void expect_same_scene(const Scene& a, const Scene& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.description, b.description);
  EXPECT_EQ(a.fidelity, b.fidelity);
  ASSERT_EQ(a.tubes.size(), b.tubes.size());
  for (std::size_t i = 0; i < a.tubes.size(); ++i) {
    SCOPED_TRACE("tube " + std::to_string(i));
    const Tube &ta = a.tubes[i], &tb = b.tubes[i];
    EXPECT_EQ(ta.name, tb.name);
    EXPECT_EQ(ta.outer_diameter, tb.outer_diameter);
    EXPECT_EQ(ta.wall, tb.wall);
    EXPECT_EQ(ta.material.name, tb.material.name);
    EXPECT_EQ(ta.material.youngs_modulus, tb.material.youngs_modulus);
    EXPECT_EQ(ta.material.poisson_ratio, tb.material.poisson_ratio);
    EXPECT_EQ(ta.material.density, tb.material.density);
    EXPECT_EQ(ta.base_position, tb.base_position);
    EXPECT_EQ(ta.base_rotation, tb.base_rotation);
    ASSERT_EQ(ta.segments.size(), tb.segments.size());
    for (std::size_t k = 0; k < ta.segments.size(); ++k) {
      EXPECT_EQ(ta.segments[k].kind, tb.segments[k].kind);
      EXPECT_EQ(ta.segments[k].length, tb.segments[k].length);
      EXPECT_EQ(ta.segments[k].radius, tb.segments[k].radius);
    }
  }
  EXPECT_EQ(a.actuation.tube, b.actuation.tube);
  EXPECT_EQ(a.actuation.tube_index, b.actuation.tube_index);
  EXPECT_EQ(a.actuation.from_deg, b.actuation.from_deg);
  EXPECT_EQ(a.actuation.to_deg, b.actuation.to_deg);
  EXPECT_EQ(a.actuation.step_deg, b.actuation.step_deg);
  EXPECT_EQ(a.actuation.cw, b.actuation.cw);
  EXPECT_EQ(a.actuation.ccw, b.actuation.ccw);
  EXPECT_EQ(a.kinematic.motor_relation, b.kinematic.motor_relation);
  EXPECT_EQ(a.kinematic.max_phase_step, b.kinematic.max_phase_step);
  EXPECT_EQ(a.kinematic.newton_tolerance, b.kinematic.newton_tolerance);
  EXPECT_EQ(a.kinematic.max_newton_iterations, b.kinematic.max_newton_iterations);
  EXPECT_EQ(a.kinematic.backbone_points, b.kinematic.backbone_points);
  EXPECT_EQ(a.output.file, b.output.file);
  EXPECT_EQ(a.output.plot, b.output.plot);
}

TEST(SceneLoaderOverrides, ResolvedTextReproducesTheScene) {
  const Scene scene =
      load_scene(scene_path("robot_c"), {parse_override("tubes.inner.segments[1].radius=101.3"),
                                         parse_override("kinematic.newton_tolerance=1e-11"),
                                         parse_override("scene.description=resolved")});
  ASSERT_EQ(scene.tubes[1].segments[1].radius, 101.3);
  const Scene again = parse_scene(scene.resolved_text, "resolved.toml");
  EXPECT_EQ(again.source, "resolved.toml");
  EXPECT_EQ(again.resolved_text, scene.resolved_text);
  expect_same_scene(again, scene);
}

}  // namespace
}  // namespace ctrfe
