// SPDX-License-Identifier: MIT
// What a careless or hostile scene, path or signal can make `ctrfe` do: output paths that are
// devices, FIFOs or planted links, scene paths that climb out of the working directory, absurd
// values, unbounded work, interrupts, two runs on one output, and the exit-code and --json error
// convention (apps/exit_status.hpp). FIFOs, devices and links are made by the tests in their own
// folder (never /dev/null), and no test relies on a permission error (CI runs as root).

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "apps/eta_clock.hpp"
#include "core/model/run_result.hpp"
#include "io/results_writer.hpp"
#include "io/safe_output.hpp"
#include "tests/apps/cli_support.hpp"

namespace {

using namespace cli_test;
using namespace std::chrono_literals;

/// The folder's entries, sorted: what a refused or interrupted run left there.
std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

/// The small copy of the shell example the CLI tests run (8 around, 5 mm elements).
const std::string k_small_shell = " --set shell.n_circ=8 --set shell.element_length=5";

TEST_F(Cli, OutputOnAFifoOrADeviceIsRefusedBeforeTheRunAndLeftAlone) {
  const fs::path fifo = dir_ / "dev.h5";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0644), 0);
  const Outcome o = run_ctrfe("run " + scene("robot_c") + " --out " + fifo.string());
  EXPECT_EQ(o.status, 2) << o.out;
  EXPECT_TRUE(contains(o.out, fifo.string() + ": is a FIFO")) << o.out;
  EXPECT_TRUE(fs::is_fifo(fs::symlink_status(fifo)));
  EXPECT_EQ(entries(dir_), std::vector<std::string>{"dev.h5"}) << "no .xdmf, .png or lock";
  // A character device, where this machine lets the test make one (root, an unrestricted
  // container): the same refusal, the node intact.
  const fs::path null = dir_ / "null.h5";
  if (mknod(null.c_str(), S_IFCHR | 0666, makedev(1, 3)) == 0) {
    const Outcome d = run_ctrfe("run " + scene("robot_c") + " --out " + null.string());
    EXPECT_EQ(d.status, 2) << d.out;
    EXPECT_TRUE(contains(d.out, "is a character device")) << d.out;
    EXPECT_TRUE(fs::is_character_file(fs::symlink_status(null)));
  }
  // The plot's path too: a folder where the PNG would go.
  fs::create_directory(dir_ / "p.png");
  const Outcome p = run_ctrfe("run " + scene("robot_c") + " --out " + (dir_ / "p.h5").string());
  EXPECT_EQ(p.status, 2) << p.out;
  EXPECT_TRUE(contains(p.out, "--out (its plot)")) << p.out;
  EXPECT_FALSE(fs::exists(dir_ / "p.h5"));
}

TEST_F(Cli, PlantedPartialLinksAreNotFollowed) {
  const fs::path victim = dir_ / "victim.txt";
  std::ofstream(victim) << "keep me";
  for (const char* name : {"sym.h5.partial", "sym.xdmf.partial", "sym.png.partial"})
    fs::create_symlink(victim, dir_ / name);
  const Outcome o = run_ctrfe("run " + scene("robot_c") + " --out " + (dir_ / "sym.h5").string());
  ASSERT_EQ(o.status, 0) << o.out;
  EXPECT_EQ(read_file(victim), "keep me");
  for (const char* name : {"sym.h5", "sym.xdmf", "sym.png"})
    EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(dir_ / name))) << name;
  // Claimed by this run, they were stale: removed (the links, not what they point at), and said.
  EXPECT_TRUE(contains(o.out, "removed " + (dir_ / "sym.h5.partial").string())) << o.out;
  EXPECT_EQ(entries(dir_),
            (std::vector<std::string>{"sym.h5", "sym.png", "sym.xdmf", "victim.txt"}));
}

TEST_F(Cli, ScenePathsStayInsideTheWorkingDirectory) {
  for (const std::string path : {"../../etc/x.h5", "/etc/x.h5", "results/../../x.h5"}) {
    for (const std::string command : {"run", "validate"}) {
      const Outcome o =
          run_ctrfe(command + " " + scene("robot_c") + " --set 'output.file=\"" + path + "\"'");
      EXPECT_EQ(o.status, 2) << command << " " << path << ": " << o.out;
      EXPECT_TRUE(contains(o.out, "output.file")) << o.out;
    }
  }
  const Outcome plot =
      run_ctrfe("validate " + scene("robot_c") + " --set 'output.plot=\"/tmp/x.png\"'");
  EXPECT_EQ(plot.status, 2) << plot.out;
  EXPECT_TRUE(contains(plot.out, "output.plot")) << plot.out;
  // A folder on the way that is a link leads out of it as well: robot_c.toml writes
  // results/robot_c.h5, here a link to another folder.
  fs::create_directory(dir_ / "elsewhere");
  fs::create_directory(dir_ / "work");
  fs::create_symlink(dir_ / "elsewhere", dir_ / "work" / "results");
  const std::string in_work = "cd " + (dir_ / "work").string() + " && " + CTRFE_EXE + " run " +
                              scene("robot_c") + " --no-plot 2>&1";
  FILE* pipe = popen(in_work.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string out;
  char buf[4096];
  while (fgets(buf, sizeof buf, pipe)) out += buf;
  const int rc = pclose(pipe);
  EXPECT_EQ(WEXITSTATUS(rc), 2) << out;
  EXPECT_TRUE(contains(out, "is a symbolic link")) << out;
  EXPECT_TRUE(fs::is_empty(dir_ / "elsewhere"));
}

TEST_F(Cli, AbsurdValuesAreRefusedByValidateAndRunNamingTheKey) {
  const std::vector<std::pair<std::string, std::string>> cases{
      {"tubes[0].segments[0].length=1e308", "tubes[0].segments[0].length"},
      {"tubes[0].outer_diameter=1e308", "tubes[0].outer_diameter"},
      {"materials.nitinol.youngs_modulus=1e308", "materials.nitinol.youngs_modulus"},
      {"tubes[1].base_rotation_deg=1e308", "tubes[1].base_rotation_deg"},
      {"tubes[1].segments[1].radius=1e-300", "tubes[1].segments[1].radius"},
      {"tubes[1].segments[1].radius=10", "tubes[1].segments[1].length"},  // > one full turn
      {"tubes[0].wall=1e-6", "tubes[0].wall"},
      {"actuation.step_deg=1e-9", "actuation.step_deg"},
      {"kinematic.max_phase_step=1e-300", "kinematic.max_phase_step"},
  };
  for (const auto& [set, key] : cases) {
    for (const std::string command : {"validate", "run"}) {
      const auto start = std::chrono::steady_clock::now();
      const std::string out = command == "run" ? " --out " + (dir_ / "x.h5").string() : "";
      const Outcome o = run_ctrfe(command + " " + scene("robot_c") + " --set " + set + out);
      EXPECT_EQ(o.status, 2) << set << ": " << o.out;
      EXPECT_TRUE(contains(o.out, key)) << set << ": " << o.out;
      EXPECT_LT(std::chrono::steady_clock::now() - start, 20s) << set << ": refused at once";
    }
  }
  EXPECT_TRUE(fs::is_empty(dir_));
  // The work limits say what to change, and a limit can be raised.
  const Outcome step = run_ctrfe("validate " + scene("robot_c") + " --set actuation.step_deg=1e-9");
  EXPECT_TRUE(contains(step.out, "limits.max_states")) << step.out;
  const Outcome mesh =
      run_ctrfe("validate " + scene("tube_turn") + " --set shell.element_length=1e-4");
  EXPECT_EQ(mesh.status, 2) << mesh.out;
  EXPECT_TRUE(contains(mesh.out, "limits.max_memory_mb")) << mesh.out;
  const Outcome raised =
      run_ctrfe("validate " + scene("robot_c") +
                " --set actuation.step_deg=0.0001 --set limits.max_states=8000000");
  EXPECT_EQ(raised.status, 0) << raised.out;
}

/// The number after `label` in `text` (the estimate line ctrfe prints), or -1.
double number_after(const std::string& text, const std::string& label) {
  const auto at = text.find(label);
  return at == std::string::npos ? -1.0 : std::atof(text.c_str() + at + label.size());
}

// The estimate a run prints (and the limits are checked against) counts what the run then does:
// the shell mesh's nodes are the mesher's (8 around times the rings of the stored centreline),
// and the states or time steps are an upper bound of those computed.
TEST_F(Cli, TheEstimateCountsTheMeshAndBoundsTheStates) {
  const fs::path h5 = dir_ / "t.h5";
  const Outcome shell = run_ctrfe("run " + scene("tube_turn") + " --out " + h5.string() +
                                      " --set actuation.to_deg=30" + k_small_shell + " --no-plot",
                                  true);
  ASSERT_EQ(shell.status, 0) << shell.out;
  const ctrfe::RunResult r = ctrfe::read_results(h5.string());
  ASSERT_FALSE(r.backbones.empty());
  EXPECT_EQ(number_after(shell.out, "time steps on "), 8.0 * double(r.backbones[0].points.size()))
      << shell.out;
  const double steps = double(r.time_series.front().values.size() - 1);
  EXPECT_GE(number_after(shell.out, "estimate: "), steps) << shell.out;
  const Outcome kinematic =
      run_ctrfe("run " + scene("robot_c") + " --out " + (dir_ / "c.h5").string() + " --no-plot");
  ASSERT_EQ(kinematic.status, 0) << kinematic.out;
  std::size_t states = 0;
  for (const auto& sweep : ctrfe::read_results((dir_ / "c.h5").string()).sweeps)
    states += sweep.alpha_m_deg.size();
  EXPECT_GE(number_after(kinematic.out, "estimate: "), double(states)) << kinematic.out;
}

TEST_F(Cli, SceneFromAFifoOrADeviceIsRefusedWithoutWaiting) {
  const fs::path fifo = dir_ / "scene.toml";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0644), 0);
  for (const std::string& path : {fifo.string(), std::string("/dev/zero")}) {
    const Child c = spawn_ctrfe({"run", path, "--out", (dir_ / "x.h5").string()}, dir_ / "log");
    EXPECT_EQ(wait_for(c, 20s), 2) << path << ": " << read_file(dir_ / "log");
    EXPECT_TRUE(contains(read_file(dir_ / "log"), "not a regular file")) << read_file(dir_ / "log");
    fs::remove(dir_ / "log");
  }
  EXPECT_EQ(entries(dir_), std::vector<std::string>{"scene.toml"});
}

// SIGTERM during a shell run: the run writes its checkpoint at the next step, removes its lock,
// leaves no temporary file and exits 143; --resume then finishes it. Meanwhile a second run given
// the same output is refused (exit 3) instead of writing into it.
TEST_F(Cli, ShellRunInterruptedLeavesACheckpointAndRefusesASecondWriter) {
  const fs::path out = dir_ / "turn.h5";
  const std::string sets = "--set actuation.to_deg=120" + k_small_shell;
  std::vector<std::string> args{"run", scene("tube_turn"), "--out", out.string(), "--no-plot"};
  for (const std::string s : {"actuation.to_deg=120", "shell.n_circ=8", "shell.element_length=5"}) {
    args.push_back("--set");
    args.push_back(s);
  }
  // A link planted where an older ctrfe wrote the checkpoint's temporary file is not followed.
  const fs::path victim = dir_ / "victim.txt";
  std::ofstream(victim) << "keep me";
  fs::create_symlink(victim, dir_ / "turn.checkpoint.h5.partial");
  const Child first = spawn_ctrfe(args, dir_ / "first.log");
  ASSERT_TRUE(wait_for_text(first, "[shell] step", 60s)) << read_file(dir_ / "first.log");
  const Outcome second = run_ctrfe("run " + scene("tube_turn") + " --out " + out.string() + " " +
                                   sets + " --no-plot --json");
  EXPECT_EQ(second.status, 3) << second.out;
  EXPECT_TRUE(contains(second.out, "another ctrfe run")) << second.out;
  EXPECT_TRUE(contains(last_line(second.out), "\"kind\":\"io\"")) << second.out;
  kill(first.pid, SIGTERM);
  const int status = wait_for(first, 120s);
  const std::string log = read_file(dir_ / "first.log");
  ASSERT_EQ(status, 143) << log;
  EXPECT_TRUE(contains(log, "interrupted by SIGTERM")) << log;
  EXPECT_TRUE(contains(log, "checkpoint")) << log;
  EXPECT_EQ(entries(dir_),
            (std::vector<std::string>{"first.log", "turn.checkpoint.h5", "victim.txt"}));
  EXPECT_EQ(read_file(victim), "keep me");
  const Outcome resumed = run_ctrfe("run " + scene("tube_turn") + " --out " + out.string() + " " +
                                    sets + " --no-plot --resume");
  ASSERT_EQ(resumed.status, 0) << resumed.out;
  EXPECT_EQ(entries(dir_),
            (std::vector<std::string>{"first.log", "turn.h5", "turn.xdmf", "victim.txt"}));
  EXPECT_EQ(ctrfe::first_non_finite(ctrfe::read_results(out.string())), std::nullopt);
}

// SIGINT during a robot's actuation: as a one-tube run, the checkpoint at the next step, exit
// 130, then --resume finishes it (robot C cut to 40 mm, 12 deg in 2 deg steps).
TEST_F(Cli, RobotRunInterruptedLeavesACheckpointAndResumes) {
  const fs::path out = dir_ / "robot.h5";
  std::vector<std::string> args{"run",   scene("robot_c"), "--fidelity", "shell",
                                "--out", out.string(),     "--no-plot"};
  std::string sets;
  for (const std::string s :
       {"tubes[0].segments[0].length=40.0", "tubes[1].segments[1].length=40.0",
        "actuation.to_deg=12.0", "actuation.step_deg=2.0"}) {
    args.push_back("--set");
    args.push_back(s);
    sets += " --set " + s;
  }
  const Child c = spawn_ctrfe(args, dir_ / "log");
  ASSERT_TRUE(wait_for_text(c, "[shell] step 2/", 120s)) << read_file(dir_ / "log");
  kill(c.pid, SIGINT);
  const int status = wait_for(c, 120s);
  const std::string log = read_file(dir_ / "log");
  ASSERT_EQ(status, 130) << log;
  EXPECT_TRUE(contains(log, "interrupted by SIGINT")) << log;
  EXPECT_EQ(entries(dir_), (std::vector<std::string>{"log", "robot.checkpoint.h5"}));
  const Outcome resumed = run_ctrfe("run " + scene("robot_c") + " --fidelity shell --out " +
                                    out.string() + sets + " --no-plot --resume");
  ASSERT_EQ(resumed.status, 0) << resumed.out;
  EXPECT_TRUE(contains(resumed.out, "resuming from")) << resumed.out;
  EXPECT_EQ(entries(dir_),
            (std::vector<std::string>{"log", "robot.h5", "robot.surfaces.xdmf", "robot.xdmf"}));
  const ctrfe::RunResult r = ctrfe::read_results(out.string());
  EXPECT_EQ(ctrfe::first_non_finite(r), std::nullopt);
  ASSERT_EQ(r.sweeps.size(), 2u);
  EXPECT_DOUBLE_EQ(r.sweeps[0].alpha_m_deg.back(), 12.0);
}

TEST_F(Cli, KinematicRunInterruptedWritesNothing) {
  // A long kinematic run: 0.05 deg steps and the finest phase step (about ten seconds).
  const Child c =
      spawn_ctrfe({"run", scene("robot_c"), "--out", (dir_ / "c.h5").string(), "--set",
                   "actuation.step_deg=0.05", "--set", "kinematic.max_phase_step=0.001", "--json"},
                  dir_ / "log");
  ASSERT_TRUE(wait_for_text(c, "ctrfe ", 30s)) << read_file(dir_ / "log");
  std::this_thread::sleep_for(300ms);
  kill(c.pid, SIGINT);
  const int status = wait_for(c, 60s);
  const std::string log = read_file(dir_ / "log");
  ASSERT_EQ(status, 130) << log;
  EXPECT_TRUE(contains(log, "interrupted by SIGINT")) << log;
  EXPECT_TRUE(contains(last_line(log), "\"kind\":\"interrupted\"")) << log;
  EXPECT_EQ(entries(dir_), std::vector<std::string>{"log"});
}

TEST_F(Cli, EveryFailureIsOneJsonObjectOnTheLastLine) {
  // Bad input: 2, with the file and key.
  Outcome o = run_ctrfe("run " + scene("robot_c") + " --set actuation.step_deg=0 --json", true);
  EXPECT_EQ(o.status, 2);
  std::string j = last_line(o.out);
  EXPECT_EQ(j.front(), '{') << o.out;
  EXPECT_TRUE(contains(j, "\"kind\":\"scene\"")) << j;
  EXPECT_TRUE(contains(j, "\"exit\":2")) << j;
  EXPECT_TRUE(contains(j, "\"key\":\"actuation.step_deg\"")) << j;
  EXPECT_TRUE(contains(j, "\"file\":\"" + scene("robot_c") + "\"")) << j;
  // A command-line error: 2.
  o = run_ctrfe("run " + scene("robot_c") + " --threads nine --json", true);
  EXPECT_EQ(o.status, 2);
  EXPECT_TRUE(contains(last_line(o.out), "\"kind\":\"usage\"")) << o.out;
  // A solver failure: 1 (one Newton iteration, no cuts, a tolerance no iterate meets).
  o = run_ctrfe("run " + scene("tube_turn") + " --out " + (dir_ / "f.h5").string() + k_small_shell +
                    " --set shell.max_newton_iterations=1 --set shell.max_cuts=0"
                    " --set shell.newton_tolerance=1e-14 --set shell.increment_tolerance=1e-14"
                    " --no-plot --json",
                true);
  EXPECT_EQ(o.status, 1) << o.out;
  EXPECT_TRUE(contains(last_line(o.out), "\"kind\":\"model\"")) << o.out;
  EXPECT_FALSE(fs::exists(dir_ / "f.h5"));
  // An I/O failure: 3 (the output claimed by another process).
  {
    const ctrfe::OutputLock claim((dir_ / "busy.h5").string());
    o = run_ctrfe("run " + scene("robot_c") + " --out " + (dir_ / "busy.h5").string() + " --json",
                  true);
    EXPECT_EQ(o.status, 3) << o.out;
    EXPECT_TRUE(contains(last_line(o.out), "\"kind\":\"io\"")) << o.out;
  }
  // An unknown subcommand is named.
  o = run_ctrfe("frobnicate --json");
  EXPECT_EQ(o.status, 2);
  EXPECT_TRUE(contains(o.out, "unknown subcommand \"frobnicate\"")) << o.out;
}

TEST_F(Cli, ShellOnlyOptionsAreRefusedOnKinematicRuns) {
  for (const std::string option : {"--resume", "--stop-after 3", "--checkpoint-every 5"}) {
    const Outcome o =
        run_ctrfe("run " + scene("robot_c") + " --out " + (dir_ / "k.h5").string() + " " + option);
    EXPECT_EQ(o.status, 2) << option << ": " << o.out;
    EXPECT_TRUE(contains(o.out, option.substr(0, option.find(' ')) + ": applies to shell runs"))
        << o.out;
  }
  EXPECT_TRUE(fs::is_empty(dir_));
  // A verification scene writes no files: options about them are refused, not ignored.
  const std::string check =
      std::string(CTRFE_SOURCE_DIR) + "/scenes/verification/strip_small_tip_load.toml";
  const Outcome out = run_ctrfe("run " + check + " --out " + (dir_ / "v.h5").string());
  EXPECT_EQ(out.status, 2) << out.out;
  EXPECT_TRUE(contains(out.out, "--out: ")) << out.out;
  const Outcome verify = run_ctrfe("verify --filter no_such_case --json", true);
  EXPECT_EQ(verify.status, 2) << verify.out;
  EXPECT_TRUE(contains(last_line(verify.out), "\"key\":\"--filter\"")) << verify.out;
}

TEST_F(Cli, PlotRefusesOtherFormatVersionsAndWritesIntoAFolder) {
  const fs::path h5 = dir_ / "p.h5";
  ASSERT_EQ(run_ctrfe("run " + scene("robot_b") + " --no-plot --out " + h5.string()).status, 0);
  fs::create_directory(dir_ / "figures");
  Outcome o = run_ctrfe("plot " + h5.string() + " -o " + (dir_ / "figures").string());
  ASSERT_EQ(o.status, 0) << o.out;
  EXPECT_TRUE(fs::is_regular_file(dir_ / "figures" / "p.png"));
  EXPECT_TRUE(contains(o.out, (dir_ / "figures" / "p.png").string())) << o.out;
  // A later format_version, written by a newer ctrfe: refused as a bad input, nothing plotted.
  const fs::path later = dir_ / "later.h5";
  fs::copy_file(h5, later);
  const std::string edit = std::string(CTRFE_PYTHON) + " -c \"import h5py; f = h5py.File('" +
                           later.string() + "', 'a'); f.attrs['format_version'] = 2; f.close()\"";
  ASSERT_EQ(std::system(edit.c_str()), 0);
  o = run_ctrfe("plot " + later.string());
  EXPECT_EQ(o.status, 2) << o.out;
  EXPECT_TRUE(contains(o.out, "format_version 2 is not supported")) << o.out;
  EXPECT_FALSE(fs::exists(dir_ / "later.png"));
}

// A run resumed at t = 5 s of 10 that has reached 6 s after 1 s of wall time goes at 1 simulated
// second per wall second: 4 s to go (the rate over the whole simulated time, 6 s in 1 s, would
// say 0.67 s).
TEST(EtaClock, CountsOnlyTheTimeThisProcessSimulated) {
  ctrfe::app::EtaClock eta;
  EXPECT_EQ(eta(5.0, 10.0, 0.2), 0.0);  // the first report: no rate yet
  EXPECT_DOUBLE_EQ(eta(6.0, 10.0, 1.2), 4.0);
  EXPECT_DOUBLE_EQ(eta(8.0, 10.0, 3.2), 2.0);
  ctrfe::app::EtaClock fresh;  // a run from the start: the same rule
  EXPECT_EQ(fresh(0.0, 10.0, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(fresh(2.0, 10.0, 4.0), 16.0);
}

TEST_F(Cli, HelpAndWarnings) {
  const Outcome help = run_ctrfe("--help");
  EXPECT_EQ(help.status, 0);
  EXPECT_TRUE(contains(help.out, "Exit status: 0 success; 1 a model or solver failure"))
      << help.out;
  EXPECT_FALSE(contains(help.out, "rod, shell models")) << help.out;
  const Outcome run_help = run_ctrfe("run --help");
  EXPECT_FALSE(contains(run_help.out, "{false}")) << run_help.out;
  const Outcome many = run_ctrfe("run " + scene("robot_b") + " --no-plot --threads 1000 --out " +
                                 (dir_ / "b.h5").string());
  EXPECT_EQ(many.status, 0) << many.out;
  EXPECT_TRUE(contains(many.out, "warning: --threads 1000 on a machine with")) << many.out;
}

}  // namespace
