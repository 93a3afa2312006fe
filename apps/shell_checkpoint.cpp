// SPDX-License-Identifier: MIT
#include "apps/shell_checkpoint.hpp"

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "io/results_writer.hpp"

namespace ctrfe::app {

std::string checkpoint_path(const std::string& results) {
  std::filesystem::path p(results);
  p.replace_extension(".checkpoint.h5");
  return p.string();
}

void save_shell_checkpoint(const std::string& path, const drivers::ShellCheckpoint& c) {
  ResumeData d;
  d.scene_text = c.scene_text;
  d.arrays = {{"time", {c.time}},
              {"leg", {double(c.leg)}},
              {"steps", {double(c.steps)}},
              {"unwrapped", {c.unwrapped}},
              {"last_backbone", {c.last_backbone}},
              {"x", c.state.x},
              {"director", c.state.v},
              {"v1", c.state.v1},
              {"v2", c.state.v2},
              {"velocity", c.velocity},
              {"acceleration", c.acceleration}};
  write_checkpoint(path, c.partial, d);
}

drivers::ShellCheckpoint load_shell_checkpoint(const std::string& path) {
  auto [partial, d] = read_checkpoint(path);
  const auto scalar = [&](const char* name) {
    const std::vector<double>& a = d.at(name);
    if (a.size() != 1)
      throw std::runtime_error("read_checkpoint: '" + path + "': /checkpoint/arrays/" + name +
                               " has " + std::to_string(a.size()) + " values, expected 1");
    return a.front();
  };
  drivers::ShellCheckpoint c;
  c.scene_text = d.scene_text;
  c.time = scalar("time");
  c.leg = std::size_t(std::llround(scalar("leg")));
  c.steps = long(std::llround(scalar("steps")));
  c.unwrapped = scalar("unwrapped");
  c.last_backbone = scalar("last_backbone");
  c.state.x = d.at("x");
  c.state.v = d.at("director");
  c.state.v1 = d.at("v1");
  c.state.v2 = d.at("v2");
  c.velocity = d.at("velocity");
  c.acceleration = d.at("acceleration");
  c.partial = std::move(partial);
  return c;
}

}  // namespace ctrfe::app
