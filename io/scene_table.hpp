// SPDX-License-Identifier: MIT
#pragma once
/// @file scene_table.hpp
/// The first two stages every scene file goes through, whatever it describes (a robot, a
/// verification case): read the file, parse the TOML and apply the `--set` overrides to the table.
/// Errors are SceneErrors naming the file (or "--set"), the key and the line.

#include <toml++/toml.h>

#include <cstddef>
#include <string>
#include <vector>

#include "io/scene_loader.hpp"

namespace ctrfe {

/// Scene files are a few kilobytes; anything past this is not one (docs/scenes.md).
inline constexpr std::size_t k_max_scene_bytes = std::size_t(1) << 20;

/// The file's text; SceneError "cannot read scene file: <why>" when it is not a regular file of at
/// most k_max_scene_bytes that can be read (a FIFO or device is refused without waiting on it).
std::string read_scene_file(const std::string& path);

/// The parsed TOML with the overrides applied in order; `source` names it in messages.
toml::table parse_scene_table(const std::string& text, const std::string& source,
                              const std::vector<Override>& overrides);

}  // namespace ctrfe
