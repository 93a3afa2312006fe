// SPDX-License-Identifier: MIT
/// @file verify_command.cpp
/// `ctrfe verify`: run the verification scenes and print the verification table (or one JSON
/// object per row). Exit status 0 when every check passes, 1 when one fails, 2 on bad input.

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "apps/commands.hpp"
#include "apps/exit_status.hpp"
#include "apps/verification/suite.hpp"
#include "core/exec/execution_space.hpp"
#include "io/scene_error.hpp"

namespace ctrfe::app {

namespace {

using verification::CaseInput;

/// The scenes directory: the one asked for, else ./scenes/verification, else the source tree's.
std::string verification_directory(const std::string& asked) {
  if (!asked.empty()) return asked;
  if (std::filesystem::is_directory("scenes/verification")) return "scenes/verification";
  return std::string(CTRFE_SOURCE_DIR) + "/scenes/verification";
}

bool matches(const CaseInput& scene, const std::string& filter) {
  return filter.empty() || scene.label.find(filter) != std::string::npos ||
         scene.case_id.find(filter) != std::string::npos;
}
}  // namespace

int run_verification_scenes(const std::vector<std::string>& files, const VerifyOptions& o) {
  // Load every scene first: a bad scene is reported before anything runs.
  std::vector<verification::CaseInput> scenes;
  for (const auto& f : files) {
    verification::CaseInput scene = load_verification_scene(f, o.overrides);
    if (matches(scene, o.filter)) scenes.push_back(std::move(scene));
  }
  if (scenes.empty())
    throw UsageError("--filter", "no verification scene matches \"" + o.filter + "\"");
  exec::initialize(o.threads);
  std::vector<verification::Row> rows;
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    const auto start = std::chrono::steady_clock::now();
    std::fprintf(stderr, "verify [%zu/%zu] %s (%s, %s) ...", i + 1, scenes.size(),
                 scenes[i].label.c_str(), scenes[i].case_id.c_str(), scenes[i].element.c_str());
    std::fflush(stderr);
    const std::vector<verification::Row> case_rows = verification::run_scene(scenes[i]);
    std::size_t failed = 0;
    for (const auto& r : case_rows) failed += r.pass ? 0 : 1;
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::fprintf(stderr, " %.2f s, %zu checks, %s\n", seconds, case_rows.size(),
                 failed == 0 ? "pass" : "FAIL");
    if (o.json)
      for (const auto& r : case_rows) std::printf("%s\n", verification::to_json(r).c_str());
    rows.insert(rows.end(), case_rows.begin(), case_rows.end());
  }
  if (!o.json) std::printf("%s", verification::format_table(rows).c_str());
  for (const auto& r : rows)
    if (!r.pass) return 1;
  return 0;
}

int verify_command(const VerifyOptions& o) {
  if (o.list) {
    for (const auto& c : verification::cases()) {
      std::string elements;
      for (const auto& e : c.elements) elements += (elements.empty() ? "" : ",") + e;
      std::printf("%-24s %-10s %s\n", c.id.c_str(), elements.c_str(), c.description.c_str());
    }
    return 0;
  }
  const std::string directory = verification_directory(o.directory);
  return run_verification_scenes(verification::scene_files(directory), o);
}

}  // namespace ctrfe::app
