// SPDX-License-Identifier: MIT
#pragma once
/// @file json_text.hpp
/// The two JSON spellings the command line's one-line reports need: a number (null when not
/// finite: JSON has no NaN) and a quoted string.

#include <cmath>
#include <cstdio>
#include <string>

namespace ctrfe::app {

inline std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

inline std::string json_quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char escaped[8];
      std::snprintf(escaped, sizeof escaped, "\\u%04x", static_cast<unsigned>(c));
      out += escaped;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

}  // namespace ctrfe::app
