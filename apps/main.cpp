// SPDX-License-Identifier: MIT
/// @file main.cpp
/// `ctrfe`: run a scene, verify the engine, validate a scene, plot its results.
///
/// Sample runs (the README's main job and CI run the first):
///   ctrfe run scenes/robot_c.toml
///   ctrfe run scenes/robot_b.toml --set actuation.step_deg=0.5 --threads 2 --json --profile
///   ctrfe validate scenes/robot_a.toml
///   ctrfe plot results/robot_c.h5 -o robot_c.png
///   ctrfe verify --filter scordelis --json

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <thread>

#include "apps/commands.hpp"
#include "apps/exit_status.hpp"

namespace {

constexpr const char* k_exit_codes =
    "Exit status: 0 success; 1 a model or solver failure (or a failed verification check); 2 bad "
    "input (scene file, --set, options, input files, refused output paths); 3 an I/O failure "
    "while writing; 130 / 143 interrupted by SIGINT / SIGTERM (a shell run leaves its checkpoint). "
    "With --json the last line of standard output is one JSON object, also on failure: "
    "{\"error\": ..., \"kind\": ..., \"exit\": ..., \"file\": ..., \"key\": ...}.\n";

bool asks_for_json(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--json") == 0) return true;
  return false;
}

/// One error: its message on stderr, and with --json its JSON object as the last stdout line.
int report(const ctrfe::app::ErrorReport& r, bool json) {
  std::cerr << "error: " << r.message << "\n";
  if (json) {
    std::fflush(stderr);
    std::printf("%s\n", ctrfe::app::json_error(r).c_str());
    std::fflush(stdout);
  }
  return r.status;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace ctrfe;
  const bool json = asks_for_json(argc, argv);
  CLI::App cli{
      "ctrfe: concentric-tube continuum robot simulation (kinematic and shell models; "
      "the rod model is planned)"};
  cli.require_subcommand(1);
  cli.footer(k_exit_codes);
  cli.set_version_flag("--version", std::string(CTRFE_VERSION));

  // 1. run
  app::RunOptions run;
  std::vector<std::string> sets;
  auto* run_cmd = cli.add_subcommand("run", "Run a scene's actuation sweep and write its results");
  run_cmd->add_option("scene", run.scene_path, "Scene file (TOML)")->required();
  run_cmd
      ->add_option("--fidelity", run.fidelity,
                   "Model: kinematic, rod or shell (default: the scene's)")
      ->check(CLI::IsMember({"kinematic", "rod", "shell"}));
  run_cmd->add_option("--out", run.out,
                      "Results file (.h5), any path; the XDMF (.xdmf) and the plot (.png) go "
                      "beside it");
  run_cmd->add_option("--set", sets, "Override a scene key: --set actuation.step_deg=0.5");
  run_cmd->add_option("--threads", run.threads, "Threads: 1 = serial backend, >1 = OpenMP, 0 = all")
      ->check(CLI::Range(0, 1024));
  run_cmd->add_flag("--json", run.json, "Print a JSON summary as the last line of standard output");
  run_cmd->add_flag("--profile", run.profile,
                    "Print and store time and calls per kernel and phase");
  run_cmd->add_flag_callback(
      "--no-plot", [&run] { run.plot = false; }, "Do not render the PNG plot");
  run_cmd->add_flag("--resume", run.resume,
                    "Shell runs: go on from the checkpoint beside the results file");
  auto* checkpoint_every =
      run_cmd
          ->add_option("--checkpoint-every", run.checkpoint_every_s,
                       "Shell runs: seconds of wall time between checkpoints (0: none; default 30)")
          ->check(CLI::Range(0.0, 1e9));
  run_cmd
      ->add_option("--stop-after", run.stop_after_steps,
                   "Shell runs: stop after this many time steps, leaving a checkpoint for --resume")
      ->check(CLI::Range(1L, 1000000000L));

  // 2. verify
  app::VerifyOptions verify;
  std::vector<std::string> verify_sets;
  auto* verify_cmd = cli.add_subcommand(
      "verify", "Run the verification suite (scenes/verification) and print its table");
  verify_cmd->add_option("--filter", verify.filter,
                         "Run only scenes whose file stem or case id contains this text");
  verify_cmd->add_option("--dir", verify.directory,
                         "Directory of verification scenes (default: scenes/verification)");
  verify_cmd->add_option("--set", verify_sets, "Override a key: --set verification.meshes=[4,8]");
  verify_cmd->add_option("--threads", verify.threads, "Threads: 1 = serial, >1 = OpenMP, 0 = all")
      ->check(CLI::Range(0, 1024));
  verify_cmd->add_flag("--json", verify.json, "One JSON object per checked quantity");
  verify_cmd->add_flag("--list", verify.list, "List the suite's cases and exit");

  // 3. validate
  std::string validate_path;
  std::vector<std::string> validate_sets;
  auto* validate_cmd =
      cli.add_subcommand("validate", "Check a scene file and print what it describes");
  validate_cmd->add_option("scene", validate_path, "Scene file (TOML)")->required();
  validate_cmd->add_option("--set", validate_sets, "Override a scene key");

  // 4. plot
  std::string plot_in, plot_out;
  auto* plot_cmd = cli.add_subcommand("plot", "Plot the twist curve of a results file");
  plot_cmd->add_option("results", plot_in, "Results file (.h5)")->required();
  plot_cmd->add_option("-o,--output", plot_out,
                       "PNG to write, or a folder to write it into (default: beside the results)");

  // An unknown first word would otherwise be reported as an unexpected argument.
  if (argc > 1 && argv[1][0] != '-') {
    const std::string word = argv[1];
    std::string names;
    bool known = false;
    for (const CLI::App* sub : cli.get_subcommands([](const CLI::App*) { return true; })) {
      names += (names.empty() ? "" : ", ") + sub->get_name();
      known = known || sub->get_name() == word;
    }
    if (!known)
      return report(
          {ctrfe::app::exit_bad_input, "usage",
           "unknown subcommand \"" + word + "\"; the subcommands are " + names + " (ctrfe --help)",
           "", ""},
          json);
  }

  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = cli.exit(e);  // prints help, the version, or the parse error
    if (code == 0) return 0;
    if (json)
      std::printf("%s\n",
                  app::json_error({app::exit_bad_input, "usage", e.what(), "", ""}).c_str());
    return app::exit_bad_input;
  }

  try {
    auto to_overrides = [](const std::vector<std::string>& texts) {
      std::vector<Override> out;
      for (const auto& t : texts) out.push_back(parse_override(t));
      return out;
    };
    const auto warn_threads = [](int threads) {
      const unsigned cores = std::thread::hardware_concurrency();
      if (cores > 0 && threads > int(cores))
        std::fprintf(stderr,
                     "warning: --threads %d on a machine with %u cores: threads beyond the cores "
                     "share them and slow the run down\n",
                     threads, cores);
    };
    if (*run_cmd) {
      run.overrides = to_overrides(sets);
      run.checkpoint_every_requested = checkpoint_every->count() > 0;
      warn_threads(run.threads);
      return app::run_command(run);
    }
    if (*verify_cmd) {
      verify.overrides = to_overrides(verify_sets);
      warn_threads(verify.threads);
      return app::verify_command(verify);
    }
    if (*validate_cmd) return app::validate_command(validate_path, to_overrides(validate_sets));
    if (*plot_cmd) return app::plot_command(plot_in, plot_out);
  } catch (...) {
    return report(app::report_current_exception(), json);
  }
  return 0;
}
