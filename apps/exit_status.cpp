// SPDX-License-Identifier: MIT
#include "apps/exit_status.hpp"

#include <exception>

#include "apps/json_text.hpp"
#include "io/input_file.hpp"
#include "io/safe_output.hpp"
#include "io/scene_error.hpp"

namespace ctrfe::app {

ErrorReport report_current_exception() {
  ErrorReport r;
  try {
    throw;
  } catch (const SceneError& e) {
    r = {exit_bad_input, "scene", e.what(), e.file(), e.key()};
  } catch (const UsageError& e) {
    r = {exit_bad_input, "usage", e.what(), "", e.key()};
  } catch (const OutputPathError& e) {
    r = {exit_bad_input, "path", e.what(), e.path(), e.key()};
  } catch (const InputFileError& e) {
    r = {exit_bad_input, "input", e.what(), e.path(), ""};
  } catch (const OutputWriteError& e) {
    r = {exit_io_failure, "io", e.what(), e.path(), ""};
  } catch (const Interrupted& e) {
    r = {exit_interrupted + e.signal(), "interrupted", e.what(), "", ""};
  } catch (const std::bad_alloc&) {
    r = {exit_model_failure, "model", "out of memory (std::bad_alloc)", "", ""};
  } catch (const std::exception& e) {
    r = {exit_model_failure, "model", e.what(), "", ""};
  } catch (...) {
    r = {exit_model_failure, "model", "unknown error", "", ""};
  }
  return r;
}

std::string json_error(const ErrorReport& r) {
  const auto text_or_null = [](const std::string& s) {
    return s.empty() ? "null" : json_quoted(s);
  };
  return "{\"error\":" + json_quoted(r.message) + ",\"kind\":" + json_quoted(r.kind) +
         ",\"exit\":" + std::to_string(r.status) + ",\"file\":" + text_or_null(r.file) +
         ",\"key\":" + text_or_null(r.key) + "}";
}

}  // namespace ctrfe::app
