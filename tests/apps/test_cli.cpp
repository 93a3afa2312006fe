// SPDX-License-Identifier: MIT
// The `ctrfe` executable as a user drives it: exit codes, the --json line, the files it writes, and
// that bad input names the file and key and leaves no output behind.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "io/results_writer.hpp"
#include "tests/apps/cli_support.hpp"

namespace {

using namespace cli_test;

TEST_F(Cli, RunWritesResultsPlotAndJson) {
  const fs::path h5 = dir_ / "c.h5";
  const Outcome o = run_ctrfe("run " + scene("robot_c") + " --out " + h5.string() +
                              " --set kinematic.motor_relation=paper --json --threads 2");
  ASSERT_EQ(o.status, 0) << o.out;
  const std::string json = last_line(o.out);
  ASSERT_EQ(json.front(), '{') << json;
  for (const char* key :
       {"\"fidelity\":\"kinematic\"", "\"snap_cw_deg\":194.2", "\"snap_ccw_deg\":165.7",
        "\"max_hysteresis_deg\":", "\"states\":726", "\"wall_s\":", "\"threads\":2"})
    EXPECT_NE(json.find(key), std::string::npos) << key << " in " << json;
  ASSERT_TRUE(fs::exists(h5));
  std::ifstream png(dir_ / "c.png", std::ios::binary);
  ASSERT_TRUE(png.good());
  char sig[8] = {};
  png.read(sig, 8);
  EXPECT_EQ(std::string(sig + 1, 3), "PNG");
  // ParaView's view of the backbones points into the results file by its relative name.
  std::ifstream xdmf(dir_ / "c.xdmf");
  const std::string xml((std::istreambuf_iterator<char>(xdmf)), std::istreambuf_iterator<char>());
  EXPECT_NE(xml.find(">c.h5:/backbones/0/points<"), std::string::npos) << xml.substr(0, 400);
  // The results hold the resolved scene (with the override) and both sweeps.
  const ctrfe::RunResult r = ctrfe::read_results(h5.string());
  EXPECT_NE(r.scene_text.find("paper"), std::string::npos);
  ASSERT_NE(r.sweep("cw"), nullptr);
  EXPECT_EQ(r.sweep("cw")->snaps.size(), 1u);
  EXPECT_EQ(r.threads, 2);
}

TEST_F(Cli, NoSnapGivesJsonNull) {
  const Outcome o = run_ctrfe("run " + scene("robot_a") + " --out " + (dir_ / "a.h5").string() +
                              " --no-plot --json");
  ASSERT_EQ(o.status, 0) << o.out;
  EXPECT_NE(last_line(o.out).find("\"snap_cw_deg\":null"), std::string::npos) << o.out;
  EXPECT_FALSE(fs::exists(dir_ / "a.png"));
}

TEST_F(Cli, ProfilePrintsLabelsAndPhases) {
  const Outcome o = run_ctrfe("run " + scene("robot_b") + " --out " + (dir_ / "b.h5").string() +
                              " --no-plot --profile");
  ASSERT_EQ(o.status, 0) << o.out;
  EXPECT_NE(o.out.find("kinematic::sweep"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("solve/kinematic"), std::string::npos) << o.out;
  const ctrfe::RunResult r = ctrfe::read_results((dir_ / "b.h5").string());
  EXPECT_FALSE(r.profile.empty());
}

TEST_F(Cli, BadSceneNamesFileAndKeyAndWritesNothing) {
  const fs::path h5 = dir_ / "bad.h5";
  const std::string bad =
      std::string(CTRFE_SOURCE_DIR) + "/tests/io/bad_scenes/wall_too_thick.toml";
  const Outcome o = run_ctrfe("run " + bad + " --out " + h5.string());
  EXPECT_EQ(o.status, 2) << o.out;
  EXPECT_NE(o.out.find("wall_too_thick.toml"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("wall"), std::string::npos) << o.out;
  EXPECT_TRUE(fs::is_empty(dir_)) << "no output, not even a partial file";
}

TEST_F(Cli, BadOverrideIsRejected) {
  const Outcome o = run_ctrfe("run " + scene("robot_c") + " --out " + (dir_ / "x.h5").string() +
                              " --set actuation.step_deg=-1");
  EXPECT_EQ(o.status, 2) << o.out;
  EXPECT_NE(o.out.find("actuation.step_deg"), std::string::npos) << o.out;
  EXPECT_TRUE(fs::is_empty(dir_));
}

TEST_F(Cli, UnavailableFidelityIsABadInput) {
  const Outcome o =
      run_ctrfe("run " + scene("robot_c") + " --fidelity rod --out " + (dir_ / "s.h5").string());
  EXPECT_EQ(o.status, 2) << o.out;
  EXPECT_NE(o.out.find("scene.fidelity"), std::string::npos) << o.out;
  EXPECT_TRUE(fs::is_empty(dir_));
}

// A robot at the shell fidelity from its scene file: robot C cut to a 40 mm overlap, assembled,
// turned CW to 6 deg and back in 2 deg steps at 36 deg/s without damping. The results hold both
// sweeps and the time series, and they obey what the physics says with no reference code: the
// motor's work at the turn's end is the energy stored (strain, barrier, kinetic) and dissipated
// (none here), to 1 % (the test of the driver, tests/drivers/test_robot_actuation.cpp, finds
// 0.05 %); without damping the loop has no width (the tubes at 36 deg/s are quasi-static:
// 1e-3 deg, far above the 1e-4 deg the statics' residual leaves).
TEST_F(Cli, RobotShellRunAssemblesTurnsAndWritesTheEnergyBalance) {
  const fs::path h5 = dir_ / "r.h5";
  const Outcome o =
      run_ctrfe("run " + scene("robot_c") + " --fidelity shell --out " + h5.string() +
                " --set tubes[0].segments[0].length=40.0 --set tubes[1].segments[1].length=40.0"
                " --set actuation.to_deg=6.0 --set actuation.step_deg=2.0 --json");
  ASSERT_EQ(o.status, 0) << o.out;
  EXPECT_TRUE(fs::exists(dir_ / "r.png")) << o.out;  // the loop over the kinematic curve
  EXPECT_NE(o.out.find("[shell] release"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("[shell] step"), std::string::npos) << o.out;
  EXPECT_NE(last_line(o.out).find("\"fidelity\":\"shell\""), std::string::npos) << o.out;
  const ctrfe::RunResult r = ctrfe::read_results(h5.string());
  ASSERT_EQ(r.sweeps.size(), 2u);
  // The kinematic model of the same scene rides along, to be drawn under the loop.
  EXPECT_EQ(r.reference_fidelity, "kinematic");
  ASSERT_EQ(r.reference_sweeps.size(), 2u);
  EXPECT_DOUBLE_EQ(r.reference_sweeps[0].alpha_m_deg.back(), 6.0);
  EXPECT_DOUBLE_EQ(r.sweeps[0].alpha_m_deg.back(), 6.0);
  EXPECT_DOUBLE_EQ(r.sweeps[1].alpha_m_deg.back(), 0.0);
  EXPECT_LT(std::abs(r.sweeps[1].alpha_L_deg.back()), 1e-3);
  EXPECT_LT(ctrfe::max_hysteresis_deg(r), 1e-3);
  std::map<std::string, std::vector<double>> series;
  for (const auto& c : r.time_series) series[c.name] = c.values;
  const std::size_t n = series["time"].size();
  ASSERT_GE(n, 7u);  // the initial state and at least the 6 nominal steps
  for (const char* name : {"dt", "alpha_m_deg", "alpha_L_deg", "kinetic_energy", "strain_energy",
                           "contact_energy", "damping_work", "input_work", "motor_torque",
                           "contact_points", "max_contact_force", "newton_iterations", "cuts"})
    ASSERT_EQ(series[name].size(), n) << name;
  std::size_t top = 0;  // the CW sweep's end
  for (std::size_t i = 0; i < n; ++i)
    if (series["alpha_m_deg"][i] > series["alpha_m_deg"][top]) top = i;
  const double w = series["input_work"][top];
  const double stored = series["strain_energy"][top] - series["strain_energy"][0] +
                        series["contact_energy"][top] - series["contact_energy"][0] +
                        series["kinetic_energy"][top] + series["damping_work"][top];
  EXPECT_GT(w, 0.0);
  EXPECT_NEAR(stored, w, 1e-2 * w);
  EXPECT_EQ(series["damping_work"].back(), 0.0);

  // The surfaces' animation, read back by an independent reader (Debian's python3-meshio, which
  // apps/setup.sh installs): the mesh of both tubes and one step per stored snapshot, every
  // number as the results file holds it.
  const fs::path xdmf = dir_ / "r.surfaces.xdmf";
  ASSERT_TRUE(fs::exists(xdmf)) << o.out;
  ASSERT_FALSE(r.surfaces.snapshots.empty());
  const fs::path script = dir_ / "read.py";
  std::ofstream(script) << "import sys, meshio\n"
                           "with meshio.xdmf.TimeSeriesReader(sys.argv[1]) as rd:\n"
                           "    p, c = rd.read_points_cells()\n"
                           "    t, d, _ = rd.read_data(rd.num_steps - 1)\n"
                           "    u = d['displacement']\n"
                           "    print(len(p), c[0].type, len(c[0].data), rd.num_steps, repr(t),\n"
                           "          repr(float(u[:, 0].sum())), repr(float(abs(u).max())))\n";
  FILE* pipe =
      popen(("/usr/bin/python3 " + script.string() + " " + xdmf.string() + " 2>&1").c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string got;
  std::array<char, 4096> buf{};
  while (fgets(buf.data(), static_cast<int>(buf.size()), pipe)) got += buf.data();
  ASSERT_EQ(pclose(pipe), 0) << got;
  std::istringstream in(got);
  std::size_t points = 0, cells = 0, steps = 0;
  std::string type;
  double time = 0.0, sum_ux = 0.0, max_u = 0.0;
  in >> points >> type >> cells >> steps >> time >> sum_ux >> max_u;
  ASSERT_FALSE(in.fail()) << got;
  EXPECT_EQ(points, r.surfaces.points.size());
  EXPECT_EQ(type, "triangle6");
  EXPECT_EQ(cells, r.surfaces.cells.size() / 6);
  EXPECT_EQ(steps, r.surfaces.snapshots.size());
  const ctrfe::SurfaceSeries::Snapshot& last = r.surfaces.snapshots.back();
  EXPECT_DOUBLE_EQ(time, last.time);
  double sum = 0.0, largest = 0.0;
  for (const auto& u : last.displacement) {
    sum += u[0];
    for (double c : u) largest = std::max(largest, std::abs(c));
  }
  EXPECT_NEAR(sum_ux, sum, 1e-12 * (1.0 + std::abs(sum)) * double(points));
  EXPECT_DOUBLE_EQ(max_u, largest);
  EXPECT_GT(largest, 0.0);  // the turn moved the tubes
}

// The shell fidelity on a coarse copy of scenes/tube_turn.toml (8 around, 5 mm elements), its base
// turned 30 deg and back at 36 deg/s in 1 deg steps. A free tube turned at a constant rate needs
// no torque: after the start's jerk (the base goes from rest to full rate in one step, exciting
// the torsion mode, which the Bathe method's numerical damping removes) the distal section turns
// with the base, so the lag falls to zero whatever the mesh; 1e-3 deg in the last steps of each
// leg leaves room for the decaying transient (measured ~5e-7 deg on the 16 x 120 mesh) and is far
// below what an unconverged or wrongly predicted step gives (a step cut or a wrong carried
// rotation shows as a whole step, 1 deg). The results hold the time series, one row per state.
TEST_F(Cli, ShellRunTurnsAFreeTubeWithItsBaseAndWritesTheTimeSeries) {
  const fs::path h5 = dir_ / "t.h5";
  const Outcome o =
      run_ctrfe("run " + scene("tube_turn") + " --out " + h5.string() +
                " --set actuation.to_deg=30 --set 'actuation.directions=[\"cw\",\"ccw\"]'"
                " --set shell.n_circ=8 --set shell.element_length=5 --json");
  ASSERT_EQ(o.status, 0) << o.out;
  EXPECT_NE(o.out.find("[shell] step 60/60"), std::string::npos) << o.out;  // progress, last step
  EXPECT_NE(last_line(o.out).find("\"fidelity\":\"shell\""), std::string::npos) << o.out;
  const ctrfe::RunResult r = ctrfe::read_results(h5.string());
  EXPECT_EQ(r.fidelity, "shell");
  ASSERT_EQ(r.sweeps.size(), 2u);
  std::map<std::string, std::vector<double>> series;
  for (const auto& c : r.time_series) series[c.name] = c.values;
  for (const char* name : {"time", "dt", "alpha_m_deg", "alpha_L_deg", "lag_deg", "kinetic_energy",
                           "strain_energy", "newton_iterations", "krylov_iterations", "cuts"}) {
    ASSERT_EQ(series[name].size(), 61u) << name;  // the initial state and 60 steps
  }
  EXPECT_NEAR(series["time"].back(), 60.0 / 36.0, 1e-12);
  for (std::size_t i : {27u, 28u, 29u, 30u, 57u, 58u, 59u, 60u})
    EXPECT_LT(std::abs(series["lag_deg"][i]), 1e-3) << "state " << i;
  for (double c : series["cuts"]) EXPECT_EQ(c, 0.0);
  EXPECT_GT(series["krylov_iterations"][10], 0.0);  // cg_two_level, the scene's default
  EXPECT_NEAR(r.sweep("ccw")->alpha_L_deg.back(), 0.0, 1e-3);
  EXPECT_FALSE(r.backbones.empty());
  // The scheme and its parameters are scene keys: the rho_inf-Bathe method with rho_inf = 0.5 and
  // Rayleigh damping follow the base as well, on a different (less damped) transient.
  const fs::path h5b = dir_ / "t_rho.h5";
  const Outcome b = run_ctrfe("run " + scene("tube_turn") + " --out " + h5b.string() +
                              " --set actuation.to_deg=30 --set shell.n_circ=8 --set "
                              "shell.element_length=5 --set shell.scheme=rho-bathe --set "
                              "shell.rho_infinity=0.5 --set shell.rayleigh_beta=1e-6 --no-plot");
  ASSERT_EQ(b.status, 0) << b.out;
  const ctrfe::RunResult rb = ctrfe::read_results(h5b.string());
  std::map<std::string, std::vector<double>> sb;
  for (const auto& c : rb.time_series) sb[c.name] = c.values;
  ASSERT_EQ(sb["lag_deg"].size(), 31u);
  EXPECT_LT(std::abs(sb["lag_deg"].back()), 1e-3);
  EXPECT_NE(sb["lag_deg"][1], series["lag_deg"][1]);  // another scheme: another first step
}

/// `run --out out --stop-after stop` (its checkpoint's partial results readable), then
/// `before_resume`, then the same with --resume, whose results come back in `resumed`.
void stop_and_resume(const std::string& run, const fs::path& out, int stop,
                     ctrfe::RunResult& resumed, const std::function<void()>& before_resume = {}) {
  fs::path checkpoint = out;
  checkpoint.replace_extension(".checkpoint.h5");
  const Outcome first =
      run_ctrfe(run + " --out " + out.string() + " --stop-after " + std::to_string(stop));
  ASSERT_EQ(first.status, 0) << first.out;
  EXPECT_FALSE(fs::exists(out));
  ASSERT_TRUE(fs::exists(checkpoint)) << first.out;
  const ctrfe::RunResult partial = ctrfe::read_results(checkpoint.string());
  ASSERT_FALSE(partial.time_series.empty());
  EXPECT_EQ(partial.time_series.front().values.size(), std::size_t(stop) + 1);
  if (before_resume) before_resume();
  const Outcome second = run_ctrfe(run + " --out " + out.string() + " --resume");
  ASSERT_EQ(second.status, 0) << second.out;
  EXPECT_NE(second.out.find("resuming from"), std::string::npos) << second.out;
  EXPECT_FALSE(fs::exists(checkpoint));
  resumed = ctrfe::read_results(out.string());
}

/// A resumed run's results against the uninterrupted one's, to the bit: every time series
/// column, each sweep's alpha(L) and tip, the centrelines.
void expect_same_run(const ctrfe::RunResult& resumed, const ctrfe::RunResult& reference, int stop) {
  ASSERT_EQ(resumed.time_series.size(), reference.time_series.size());
  for (std::size_t c = 0; c < reference.time_series.size(); ++c) {
    EXPECT_EQ(resumed.time_series[c].name, reference.time_series[c].name);
    EXPECT_EQ(resumed.time_series[c].values, reference.time_series[c].values)
        << reference.time_series[c].name << ", stopped after " << stop;
  }
  ASSERT_EQ(resumed.sweeps.size(), reference.sweeps.size());
  for (std::size_t k = 0; k < reference.sweeps.size(); ++k) {
    EXPECT_EQ(resumed.sweeps[k].alpha_L_deg, reference.sweeps[k].alpha_L_deg);
    EXPECT_EQ(resumed.sweeps[k].tip_position, reference.sweeps[k].tip_position);
  }
  EXPECT_EQ(resumed.backbones.size(), reference.backbones.size());
}

// A shell run stopped with a checkpoint (--stop-after) and resumed (--resume) repeats the
// uninterrupted run to the bit: the schemes are one-step methods and the checkpoint holds the
// configuration and the rates at the step (no step was cut: the step size is nominal). Stopped
// in the CW sweep and in the CCW one (across the reversal). The checkpoint's partial results are a
// readable results file; the finished run removes it. A resume without a checkpoint, or with other
// overrides than the checkpoint's run, is a bad input.
TEST_F(Cli, ShellRunStoppedAndResumedRepeatsTheUninterruptedRun) {
  const std::string s =
      " --set actuation.to_deg=20 --set 'actuation.directions=[\"cw\",\"ccw\"]'"
      " --set shell.n_circ=8 --set shell.element_length=5 --no-plot";
  const fs::path full = dir_ / "full.h5";
  ASSERT_EQ(run_ctrfe("run " + scene("tube_turn") + s + " --out " + full.string()).status, 0);
  const ctrfe::RunResult reference = ctrfe::read_results(full.string());
  ASSERT_EQ(reference.sweeps.size(), 2u);
  for (int stop : {12, 25}) {
    const fs::path out = dir_ / ("part" + std::to_string(stop) + ".h5");
    ctrfe::RunResult resumed;
    stop_and_resume("run " + scene("tube_turn") + s, out, stop, resumed, [&] {
      // Another run's overrides cannot resume it.
      const Outcome other = run_ctrfe("run " + scene("tube_turn") + s +
                                      " --set shell.n_circ=9 --out " + out.string() + " --resume");
      EXPECT_EQ(other.status, 2) << other.out;
      EXPECT_NE(other.out.find("another scene"), std::string::npos) << other.out;
    });
    expect_same_run(resumed, reference, stop);
  }
  const Outcome none = run_ctrfe("run " + scene("tube_turn") + s + " --out " +
                                 (dir_ / "none.h5").string() + " --resume");
  EXPECT_EQ(none.status, 2) << none.out;
  EXPECT_NE(none.out.find("no checkpoint"), std::string::npos) << none.out;
}

// A robot's shell run stopped with a checkpoint and resumed repeats the uninterrupted run to the
// bit, as the one-tube run does (above): the checkpoint holds both shells' configurations, the
// rates, the contact's multipliers (the pair's and the primal-dual iteration's) and the steps'
// angles, torque and input work, and the resumed run assembles the robot again (deterministic).
// Robot C cut to 40 mm, 6 deg and back in 2 deg steps; stopped in the CW sweep and in the CCW one.
TEST_F(Cli, RobotRunStoppedAndResumedRepeatsTheUninterruptedRun) {
  const std::string s =
      " --fidelity shell --no-plot --set tubes[0].segments[0].length=40.0"
      " --set tubes[1].segments[1].length=40.0 --set actuation.to_deg=6.0"
      " --set actuation.step_deg=2.0";
  const fs::path full = dir_ / "full.h5";
  const Outcome whole = run_ctrfe("run " + scene("robot_c") + s + " --out " + full.string());
  ASSERT_EQ(whole.status, 0) << whole.out;
  const ctrfe::RunResult reference = ctrfe::read_results(full.string());
  ASSERT_EQ(reference.sweeps.size(), 2u);
  for (int stop : {2, 4}) {
    ctrfe::RunResult resumed;
    stop_and_resume("run " + scene("robot_c") + s, dir_ / ("part" + std::to_string(stop) + ".h5"),
                    stop, resumed);
    expect_same_run(resumed, reference, stop);
    EXPECT_EQ(resumed.surfaces.snapshots.size(), reference.surfaces.snapshots.size());
    EXPECT_EQ(resumed.reference_fidelity, "kinematic");
  }
}

TEST_F(Cli, ValidateAndPlot) {
  Outcome o = run_ctrfe("validate " + scene("robot_c"));
  EXPECT_EQ(o.status, 0) << o.out;
  EXPECT_NE(o.out.find("bistable"), std::string::npos) << o.out;
  o = run_ctrfe("validate " + scene("robot_b"));
  EXPECT_NE(o.out.find("no snap"), std::string::npos) << o.out;
  o = run_ctrfe("validate " + (dir_ / "missing.toml").string());
  EXPECT_EQ(o.status, 2) << o.out;

  const fs::path h5 = dir_ / "p.h5";
  ASSERT_EQ(run_ctrfe("run " + scene("robot_b") + " --no-plot --out " + h5.string()).status, 0);
  o = run_ctrfe("plot " + h5.string() + " -o " + (dir_ / "fig.png").string());
  EXPECT_EQ(o.status, 0) << o.out;
  EXPECT_TRUE(fs::exists(dir_ / "fig.png"));
}

TEST_F(Cli, UnknownOptionIsABadInput) {
  EXPECT_EQ(run_ctrfe("run " + scene("robot_c") + " --frobnicate").status, 2);
  EXPECT_EQ(run_ctrfe("").status, 2);
}

TEST_F(Cli, VerifyPrintsTheTableAndJsonRows) {
  Outcome o = run_ctrfe("verify --filter strip_small_tip_load");
  EXPECT_EQ(o.status, 0) << o.out;
  EXPECT_NE(o.out.find("PASS"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("2 of 2 checks passed"), std::string::npos) << o.out;
  // --json: one object per row on stdout (progress goes to stderr, dropped here).
  o = run_ctrfe("verify --filter strip_small_tip_load --json", true);
  EXPECT_EQ(o.status, 0) << o.out;
  std::istringstream lines(o.out);
  int rows = 0;
  for (std::string line; std::getline(lines, line); ++rows) {
    EXPECT_EQ(line.front(), '{') << line;
    for (const char* key :
         {"\"case\":", "\"element\":", "\"mesh\":", "\"quantity\":", "\"computed\":",
          "\"reference\":", "\"rel_error\":", "\"tolerance\":", "\"source\":", "\"pass\":true"})
      EXPECT_NE(line.find(key), std::string::npos) << key << " in " << line;
  }
  EXPECT_EQ(rows, 2);
  o = run_ctrfe("verify --list");
  EXPECT_EQ(o.status, 0);
  EXPECT_NE(o.out.find("scordelis_lo"), std::string::npos) << o.out;
}

TEST_F(Cli, RunOnAVerificationSceneReportsItsRows) {
  const std::string s =
      std::string(CTRFE_SOURCE_DIR) + "/scenes/verification/strip_small_tip_load.toml";
  Outcome o = run_ctrfe("run " + s + " --json", true);
  EXPECT_EQ(o.status, 0) << o.out;
  EXPECT_NE(last_line(o.out).find("\"case\":\"strip_small_tip_load\""), std::string::npos) << o.out;
  // A failing check is exit status 1: a tolerance no discretisation meets.
  o = run_ctrfe("run " + s + " --set 'verification.tolerances=[1e-9, 1e-9]'");
  EXPECT_EQ(o.status, 1) << o.out;
  EXPECT_NE(o.out.find("FAIL"), std::string::npos) << o.out;
}

TEST_F(Cli, VerifyBadInputIsExitTwo) {
  EXPECT_EQ(run_ctrfe("verify --filter no_such_scene").status, 2);
  const fs::path bad = dir_ / "bad.toml";
  std::ofstream(bad) << "[verification]\ncase = \"roof\"\nmeshes = [4]\ntolerances = [0.1]\n";
  const Outcome o = run_ctrfe("verify --dir " + dir_.string());
  EXPECT_EQ(o.status, 2) << o.out;
  EXPECT_NE(o.out.find("bad.toml: verification.case"), std::string::npos) << o.out;
}

}  // namespace
