// SPDX-License-Identifier: MIT
/// @file results_writer.cpp
/// The HDF5 results file (layout: docs/results.md) through the HDF5 C API. Every identifier lives
/// in a Handle that closes it, every return code is checked, and a failure names the HDF5 object
/// it happened at; the public functions add the file path.

#include "io/results_writer.hpp"

#include <hdf5.h>

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <ctime>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "io/input_file.hpp"
#include "io/safe_output.hpp"

namespace ctrfe {
namespace {

constexpr const char* k_format = "ctrfe-results";
constexpr std::int64_t k_format_version = 1;

// ---------------------------------------------------------------------------------------------
// Errors

/// A failure at an object inside the file; write_results and read_results prefix the file path.
class ObjectError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What an HDF5 call works on, for messages: link `name` under `loc` ("." for `loc` itself), or
/// an attribute of `loc`; with no `loc` (H5I_INVALID_HID), `name` is the file.
struct Target {
  hid_t loc;
  std::string name;
  bool attribute = false;
};

/// The HDF5 path of `loc` ("/sweeps/cw"), or "?" if HDF5 cannot tell.
std::string location_path(hid_t loc) {
  const ssize_t length = H5Iget_name(loc, nullptr, 0);
  if (length <= 0) return "?";
  std::string path(static_cast<std::size_t>(length) + 1, '\0');
  if (H5Iget_name(loc, path.data(), path.size()) < 0) return "?";
  path.resize(static_cast<std::size_t>(length));
  return path;
}

std::string describe(const Target& target) {
  if (target.loc < 0) return target.name;
  const std::string parent = location_path(target.loc);
  if (target.attribute) return "attribute '" + target.name + "' of " + parent;
  if (target.name == ".") return parent;
  return parent == "/" ? "/" + target.name : parent + "/" + target.name;
}

/// The most specific message on HDF5's error stack ("name already exists", ...), or "". Must run
/// before any further HDF5 call, since every API call clears the stack.
std::string hdf5_error_detail() {
  std::string detail;
  const H5E_walk2_t take_innermost = [](unsigned n, const H5E_error2_t* error,
                                        void* out) -> herr_t {
    if (n == 0 && error->desc) *static_cast<std::string*>(out) = error->desc;
    return 0;
  };
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, take_innermost, &detail);
  return detail;
}

[[noreturn]] void fail(const char* operation, const Target& target) {
  const std::string detail = hdf5_error_detail();
  std::string message = std::string(operation) + " failed for " + describe(target);
  if (!detail.empty()) message += " (" + detail + ")";
  throw ObjectError(message);
}

void check(herr_t status, const char* operation, const Target& target) {
  if (status < 0) fail(operation, target);
}

/// HDF5 prints its error stack to stderr by default; this library reports errors by exception
/// instead. Silences the printing for the lifetime of the guard and restores what was there.
class SilenceHdf5Errors {
 public:
  SilenceHdf5Errors() {
    H5Eget_auto2(H5E_DEFAULT, &saved_function_, &saved_data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~SilenceHdf5Errors() { H5Eset_auto2(H5E_DEFAULT, saved_function_, saved_data_); }
  SilenceHdf5Errors(const SilenceHdf5Errors&) = delete;
  SilenceHdf5Errors& operator=(const SilenceHdf5Errors&) = delete;

 private:
  H5E_auto2_t saved_function_ = nullptr;
  void* saved_data_ = nullptr;
};

// ---------------------------------------------------------------------------------------------
// Identifiers

/// Owns one HDF5 identifier and closes it with the matching H5?close.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  Handle(Handle&& other) noexcept
      : id_(std::exchange(other.id_, H5I_INVALID_HID)), closer_(other.closer_) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle& operator=(Handle&&) = delete;
  // A close failing here cannot be reported (this also runs while unwinding); close() reports.
  ~Handle() {
    if (id_ >= 0) closer_(id_);
  }

  hid_t get() const { return id_; }
  /// Closes now and returns HDF5's status: the file's close is where data reaches the disk.
  herr_t close() { return closer_(std::exchange(id_, H5I_INVALID_HID)); }

 private:
  hid_t id_;
  Closer closer_;
};

/// Takes `id` from an HDF5 call that returns an identifier; throws if the call failed.
Handle own(hid_t id, Handle::Closer closer, const char* operation, const Target& target) {
  if (id < 0) fail(operation, target);
  return Handle(id, closer);
}

/// Variable-length UTF-8 strings: h5py reads them as str, h5dump prints them as text.
Handle utf8_string_type(const Target& target) {
  Handle type = own(H5Tcopy(H5T_C_S1), H5Tclose, "H5Tcopy", target);
  check(H5Tset_size(type.get(), H5T_VARIABLE), "H5Tset_size", target);
  check(H5Tset_cset(type.get(), H5T_CSET_UTF8), "H5Tset_cset", target);
  return type;
}

/// A dataspace of shape `dims`; empty `dims` is a scalar.
Handle make_space(const std::vector<hsize_t>& dims, const Target& target) {
  if (dims.empty()) return own(H5Screate(H5S_SCALAR), H5Sclose, "H5Screate", target);
  return own(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose,
             "H5Screate_simple", target);
}

hsize_t element_count(const std::vector<hsize_t>& dims) {
  hsize_t count = 1;
  for (const hsize_t d : dims) count *= d;
  return count;
}

/// A group whose links remember their creation order, so a reader (ours, or h5py's iteration)
/// sees sweeps and backbones in the order they were written rather than sorted by name.
Handle create_ordered_group(hid_t loc, const std::string& name) {
  const Target target{loc, name};
  Handle properties = own(H5Pcreate(H5P_GROUP_CREATE), H5Pclose, "H5Pcreate", target);
  check(H5Pset_link_creation_order(properties.get(), H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED),
        "H5Pset_link_creation_order", target);
  return own(H5Gcreate2(loc, name.c_str(), H5P_DEFAULT, properties.get(), H5P_DEFAULT), H5Gclose,
             "H5Gcreate2", target);
}

Handle create_group(hid_t loc, const std::string& name) {
  return own(H5Gcreate2(loc, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose,
             "H5Gcreate2", Target{loc, name});
}

Handle open_group(hid_t loc, const std::string& name) {
  return own(H5Gopen2(loc, name.c_str(), H5P_DEFAULT), H5Gclose, "H5Gopen2", Target{loc, name});
}

// ---------------------------------------------------------------------------------------------
// Writing datasets and attributes

/// Creates dataset `name` of shape `dims` stored as `file_type` and writes `data` (in `mem_type`).
/// A zero-size dataset is created but not written: there is nothing to transfer.
void write_dataset(hid_t loc, const std::string& name, hid_t file_type, hid_t mem_type,
                   const std::vector<hsize_t>& dims, const void* data) {
  const Target target{loc, name};
  Handle space = make_space(dims, target);
  Handle dataset = own(
      H5Dcreate2(loc, name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
      H5Dclose, "H5Dcreate2", target);
  if (element_count(dims) == 0) return;
  check(H5Dwrite(dataset.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "H5Dwrite", target);
}

void write_doubles(hid_t loc, const std::string& name, const std::vector<double>& values,
                   const std::vector<hsize_t>& dims) {
  write_dataset(loc, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, dims, values.data());
}

void write_doubles(hid_t loc, const std::string& name, const std::vector<double>& values) {
  write_doubles(loc, name, values, {values.size()});
}

void write_int64s(hid_t loc, const std::string& name, const std::vector<std::int64_t>& values) {
  write_dataset(loc, name, H5T_STD_I64LE, H5T_NATIVE_INT64, {values.size()}, values.data());
}

/// Strings as a dataset of shape `dims` (scalar for {}). HDF5 takes C strings: a string with an
/// embedded NUL is cut there.
void write_strings(hid_t loc, const std::string& name, const std::vector<std::string>& values,
                   const std::vector<hsize_t>& dims) {
  std::vector<const char*> pointers;
  pointers.reserve(values.size());
  for (const std::string& value : values) pointers.push_back(value.c_str());
  Handle type = utf8_string_type(Target{loc, name});
  write_dataset(loc, name, type.get(), type.get(), dims, pointers.data());
}

/// Scalar attribute `name` on `loc`.
void write_attribute(hid_t loc, const std::string& name, hid_t file_type, hid_t mem_type,
                     const void* value) {
  const Target target{loc, name, true};
  Handle space = make_space({}, target);
  Handle attribute =
      own(H5Acreate2(loc, name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
          "H5Acreate2", target);
  check(H5Awrite(attribute.get(), mem_type, value), "H5Awrite", target);
}

void write_string_attribute(hid_t loc, const std::string& name, const std::string& value) {
  const char* pointer = value.c_str();
  Handle type = utf8_string_type(Target{loc, name, true});
  write_attribute(loc, name, type.get(), type.get(), &pointer);
}

void write_double_attribute(hid_t loc, const std::string& name, double value) {
  write_attribute(loc, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &value);
}

void write_int32_attribute(hid_t loc, const std::string& name, int value) {
  write_attribute(loc, name, H5T_STD_I32LE, H5T_NATIVE_INT, &value);
}

void write_int64_attribute(hid_t loc, const std::string& name, std::int64_t value) {
  write_attribute(loc, name, H5T_STD_I64LE, H5T_NATIVE_INT64, &value);
}

/// Rows of fixed width as one row-major buffer, the memory layout HDF5 writes from.
template <std::size_t N>
std::vector<double> flatten(const std::vector<std::array<double, N>>& rows) {
  std::vector<double> flat;
  flat.reserve(rows.size() * N);
  for (const auto& row : rows) flat.insert(flat.end(), row.begin(), row.end());
  return flat;
}

template <std::size_t N>
void write_table(hid_t loc, const std::string& name,
                 const std::vector<std::array<double, N>>& rows) {
  write_doubles(loc, name, flatten(rows), {rows.size(), N});
}

/// A matrix from rows of equal length (checked: HDF5 datasets are rectangular).
void write_matrix(hid_t loc, const std::string& name,
                  const std::vector<std::vector<double>>& rows) {
  const std::size_t columns = rows.empty() ? 0 : rows.front().size();
  std::vector<double> flat;
  flat.reserve(rows.size() * columns);
  for (const auto& row : rows) {
    if (row.size() != columns)
      throw ObjectError(describe(Target{loc, name}) + ": rows of different lengths (" +
                        std::to_string(columns) + " and " + std::to_string(row.size()) + ")");
    flat.insert(flat.end(), row.begin(), row.end());
  }
  write_doubles(loc, name, flat, {rows.size(), columns});
}

// ---------------------------------------------------------------------------------------------
// Writing the layout

/// Current time as ISO 8601 UTC, e.g. "2024-05-01T12:34:56Z".
std::string utc_now_iso8601() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  std::array<char, 32> text{};
  const std::size_t length = std::strftime(text.data(), text.size(), "%Y-%m-%dT%H:%M:%SZ", &utc);
  return std::string(text.data(), length);
}

void write_root_attributes(hid_t file, const RunResult& result) {
  write_string_attribute(file, "format", k_format);
  write_int32_attribute(file, "format_version", static_cast<int>(k_format_version));
  write_string_attribute(file, "ctrfe_version", result.version);
  write_string_attribute(file, "fidelity", result.fidelity);
  write_string_attribute(file, "scene_name", result.scene_name);
  write_int32_attribute(file, "threads", result.threads);
  write_double_attribute(file, "wall_s", result.wall_s);
  write_string_attribute(file, "created_utc", utc_now_iso8601());
}

/// The direction becomes a group name, so it must be a single HDF5 path component.
void check_direction_name(const std::string& direction) {
  if (direction.empty() || direction == "." || direction.find('/') != std::string::npos)
    throw ObjectError("sweep direction '" + direction + "' cannot be a group name under /sweeps");
}

/// Per-state arrays must have one row per state; the tip pose and tube angles may also be absent
/// (0 rows) for a model that does not produce them.
void check_state_rows(const SweepResult& sweep, const char* what, std::size_t rows, bool optional) {
  const std::size_t states = sweep.alpha_m_deg.size();
  if (rows == states || (optional && rows == 0)) return;
  throw ObjectError("sweep '" + sweep.direction + "': " + what + " has " + std::to_string(rows) +
                    " rows for " + std::to_string(states) + " states");
}

void check_sweep_shape(const SweepResult& sweep) {
  check_direction_name(sweep.direction);
  check_state_rows(sweep, "alpha_L_deg", sweep.alpha_L_deg.size(), false);
  check_state_rows(sweep, "tip_position", sweep.tip_position.size(), true);
  check_state_rows(sweep, "tip_quaternion", sweep.tip_quaternion.size(), true);
  check_state_rows(sweep, "tube_tip_angle_deg", sweep.tube_tip_angle_deg.size(), true);
}

void write_snaps(hid_t sweep_group, const std::vector<Snap>& snaps) {
  Handle group = create_group(sweep_group, "snaps");
  std::vector<double> alpha_m;
  std::vector<double> before;
  std::vector<double> after;
  for (const Snap& snap : snaps) {
    alpha_m.push_back(snap.alpha_m_deg);
    before.push_back(snap.alpha_L_before_deg);
    after.push_back(snap.alpha_L_after_deg);
  }
  write_doubles(group.get(), "alpha_m_deg", alpha_m);
  write_doubles(group.get(), "alpha_L_before_deg", before);
  write_doubles(group.get(), "alpha_L_after_deg", after);
}

void write_sweep(hid_t sweeps_group, const SweepResult& sweep) {
  check_sweep_shape(sweep);
  Handle group = create_group(sweeps_group, sweep.direction);
  write_doubles(group.get(), "alpha_m_deg", sweep.alpha_m_deg);
  write_doubles(group.get(), "alpha_L_deg", sweep.alpha_L_deg);
  write_table(group.get(), "tip_position", sweep.tip_position);
  write_table(group.get(), "tip_quaternion", sweep.tip_quaternion);
  write_matrix(group.get(), "tube_tip_angle_deg", sweep.tube_tip_angle_deg);
  write_snaps(group.get(), sweep.snaps);
  write_int64_attribute(group.get(), "newton_iterations", sweep.newton_iterations);
  write_int64_attribute(group.get(), "continuation_steps", sweep.continuation_steps);
}

void write_sweeps(hid_t file, const RunResult& result) {
  Handle group = create_ordered_group(file, "sweeps");
  for (const SweepResult& sweep : result.sweeps) write_sweep(group.get(), sweep);
}

void write_summary(hid_t file, const RunResult& result) {
  constexpr double no_snap = std::numeric_limits<double>::quiet_NaN();
  std::int64_t states = 0;
  for (const SweepResult& sweep : result.sweeps)
    states += static_cast<std::int64_t>(sweep.alpha_m_deg.size());
  Handle group = create_group(file, "summary");
  write_double_attribute(group.get(), "snap_cw_deg", result.first_snap_deg("cw").value_or(no_snap));
  write_double_attribute(group.get(), "snap_ccw_deg",
                         result.first_snap_deg("ccw").value_or(no_snap));
  write_double_attribute(group.get(), "max_hysteresis_deg", max_hysteresis_deg(result));
  write_int64_attribute(group.get(), "states", states);
}

void write_backbones(hid_t file, const RunResult& result) {
  Handle group = create_ordered_group(file, "backbones");
  for (std::size_t k = 0; k < result.backbones.size(); ++k) {
    const Backbone& backbone = result.backbones[k];
    Handle entry = create_group(group.get(), std::to_string(k));
    write_table(entry.get(), "points", backbone.points);
    write_double_attribute(entry.get(), "alpha_m_deg", backbone.alpha_m_deg);
    write_string_attribute(entry.get(), "direction", backbone.direction);
  }
}

void write_profile(hid_t file, const RunResult& result) {
  std::vector<std::string> labels;
  std::vector<std::string> kinds;
  std::vector<double> seconds;
  std::vector<std::int64_t> calls;
  for (const ProfileEntry& entry : result.profile) {
    labels.push_back(entry.label);
    kinds.push_back(entry.kind);
    seconds.push_back(entry.seconds);
    calls.push_back(entry.calls);
  }
  Handle group = create_group(file, "profile");
  write_strings(group.get(), "label", labels, {labels.size()});
  write_strings(group.get(), "kind", kinds, {kinds.size()});
  write_doubles(group.get(), "seconds", seconds);
  write_int64s(group.get(), "calls", calls);
}

/// One dataset per column, in creation order, each with its unit as the attribute "unit".
void write_time_series(hid_t file, const RunResult& result) {
  Handle group = create_ordered_group(file, "time_series");
  for (const SeriesColumn& column : result.time_series) {
    if (column.values.size() != result.time_series.front().values.size())
      throw ObjectError("/time_series/" + column.name + ": " +
                        std::to_string(column.values.size()) + " values, the first column has " +
                        std::to_string(result.time_series.front().values.size()));
    write_doubles(group.get(), column.name, column.values);
    Handle dataset = own(H5Dopen2(group.get(), column.name.c_str(), H5P_DEFAULT), H5Dclose,
                         "H5Dopen2", Target{group.get(), column.name});
    write_string_attribute(dataset.get(), "unit", column.unit);
  }
}

/// /surfaces (only where the run has them): the points, the cells (cells x nodes_per_cell, as
/// int64, the cell type an attribute), and one group per snapshot with its displacement.
void write_surfaces(hid_t file, const RunResult& result) {
  const SurfaceSeries& sf = result.surfaces;
  if (sf.points.empty()) return;
  if (sf.nodes_per_cell <= 0 || sf.cells.size() % std::size_t(sf.nodes_per_cell) != 0)
    throw ObjectError("/surfaces/cells: " + std::to_string(sf.cells.size()) +
                      " indices are not whole cells of " + std::to_string(sf.nodes_per_cell));
  Handle group = create_ordered_group(file, "surfaces");
  write_table(group.get(), "points", sf.points);
  const std::vector<std::int64_t> cells(sf.cells.begin(), sf.cells.end());
  const std::vector<hsize_t> dims{cells.size() / std::size_t(sf.nodes_per_cell),
                                  std::size_t(sf.nodes_per_cell)};
  write_dataset(group.get(), "cells", H5T_STD_I64LE, H5T_NATIVE_INT64, dims, cells.data());
  write_string_attribute(group.get(), "cell_type", sf.cell_type);
  write_int32_attribute(group.get(), "outer_points", sf.outer_points);
  Handle snapshots = create_ordered_group(group.get(), "snapshots");
  for (std::size_t k = 0; k < sf.snapshots.size(); ++k) {
    const SurfaceSeries::Snapshot& snap = sf.snapshots[k];
    if (snap.displacement.size() != sf.points.size())
      throw ObjectError("/surfaces/snapshots/" + std::to_string(k) + ": " +
                        std::to_string(snap.displacement.size()) + " displacements for " +
                        std::to_string(sf.points.size()) + " points");
    Handle entry = create_group(snapshots.get(), std::to_string(k));
    write_table(entry.get(), "displacement", snap.displacement);
    write_double_attribute(entry.get(), "time", snap.time);
    write_double_attribute(entry.get(), "alpha_m_deg", snap.alpha_m_deg);
    write_string_attribute(entry.get(), "direction", snap.direction);
  }
}

/// The file's bytes, built in memory (HDF5's core driver without a backing store) so that the
/// one safe writer (io/safe_output.hpp) puts them on disk. Each image gets its own name: the
/// library refuses to create a name it has open.
std::string file_image(const RunResult& result, const ResumeData* resume = nullptr) {
  static std::atomic<long> images{0};
  const std::string name = "ctrfe-image-" + std::to_string(images++);
  const Target target{H5I_INVALID_HID, "the file's image in memory"};
  Handle access = own(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "H5Pcreate", target);
  check(H5Pset_fapl_core(access.get(), 1 << 20, /*backing_store=*/0), "H5Pset_fapl_core", target);
  Handle file = own(H5Fcreate(name.c_str(), H5F_ACC_EXCL, H5P_DEFAULT, access.get()), H5Fclose,
                    "H5Fcreate", target);
  if (resume) {
    // The resume data first: a file with /checkpoint is a checkpoint whatever else it holds.
    Handle group = create_ordered_group(file.get(), "checkpoint");
    write_strings(group.get(), "scene", {resume->scene_text}, {});
    Handle arrays = create_ordered_group(group.get(), "arrays");
    for (const auto& [key, values] : resume->arrays) write_doubles(arrays.get(), key, values);
  }
  write_root_attributes(file.get(), result);
  write_strings(file.get(), "scene", {result.scene_text}, {});
  write_sweeps(file.get(), result);
  write_summary(file.get(), result);
  write_backbones(file.get(), result);
  write_profile(file.get(), result);
  write_time_series(file.get(), result);
  write_surfaces(file.get(), result);
  if (!result.reference_fidelity.empty()) {
    Handle group = create_ordered_group(file.get(), "reference");
    write_string_attribute(group.get(), "fidelity", result.reference_fidelity);
    for (const SweepResult& sweep : result.reference_sweeps) write_sweep(group.get(), sweep);
  }
  check(H5Fflush(file.get(), H5F_SCOPE_GLOBAL), "H5Fflush", target);
  const ssize_t size = H5Fget_file_image(file.get(), nullptr, 0);
  if (size < 0) fail("H5Fget_file_image", target);
  std::string bytes(static_cast<std::size_t>(size), '\0');
  if (H5Fget_file_image(file.get(), bytes.data(), bytes.size()) != size)
    fail("H5Fget_file_image", target);
  check(file.close(), "H5Fclose", target);
  return bytes;
}

// ---------------------------------------------------------------------------------------------
// Reading datasets and attributes

/// Opens dataset `name` and returns its shape in `dims`, checked to have `rank` dimensions and,
/// if `columns` is given, that many columns.
Handle open_dataset(hid_t loc, const std::string& name, std::size_t rank,
                    std::vector<hsize_t>& dims, std::optional<hsize_t> columns = std::nullopt) {
  const Target target{loc, name};
  Handle dataset = own(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), H5Dclose, "H5Dopen2", target);
  Handle space = own(H5Dget_space(dataset.get()), H5Sclose, "H5Dget_space", target);
  const int found_rank = H5Sget_simple_extent_ndims(space.get());
  if (found_rank < 0) fail("H5Sget_simple_extent_ndims", target);
  if (static_cast<std::size_t>(found_rank) != rank)
    throw ObjectError(describe(target) + ": rank " + std::to_string(found_rank) + ", expected " +
                      std::to_string(rank));
  dims.assign(rank, 0);
  if (rank > 0 && H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr) < 0)
    fail("H5Sget_simple_extent_dims", target);
  if (columns && dims.back() != *columns)
    throw ObjectError(describe(target) + ": " + std::to_string(dims.back()) +
                      " columns, expected " + std::to_string(*columns));
  return dataset;
}

/// Reads a whole numeric dataset of `rank` dimensions (and `columns` columns) as `mem_type`.
template <typename T>
std::vector<T> read_numbers(hid_t loc, const std::string& name, hid_t mem_type, std::size_t rank,
                            std::vector<hsize_t>& dims,
                            std::optional<hsize_t> columns = std::nullopt) {
  Handle dataset = open_dataset(loc, name, rank, dims, columns);
  std::vector<T> values(element_count(dims));
  if (!values.empty())
    check(H5Dread(dataset.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), "H5Dread",
          Target{loc, name});
  return values;
}

std::vector<double> read_doubles(hid_t loc, const std::string& name) {
  std::vector<hsize_t> dims;
  return read_numbers<double>(loc, name, H5T_NATIVE_DOUBLE, 1, dims);
}

std::vector<std::int64_t> read_int64s(hid_t loc, const std::string& name) {
  std::vector<hsize_t> dims;
  return read_numbers<std::int64_t>(loc, name, H5T_NATIVE_INT64, 1, dims);
}

template <std::size_t N>
std::vector<std::array<double, N>> read_table(hid_t loc, const std::string& name) {
  std::vector<hsize_t> dims;
  const std::vector<double> flat = read_numbers<double>(loc, name, H5T_NATIVE_DOUBLE, 2, dims, N);
  std::vector<std::array<double, N>> rows(dims[0]);
  for (std::size_t r = 0; r < rows.size(); ++r)
    for (std::size_t c = 0; c < N; ++c) rows[r][c] = flat[r * N + c];
  return rows;
}

std::vector<std::vector<double>> read_matrix(hid_t loc, const std::string& name) {
  std::vector<hsize_t> dims;
  const std::vector<double> flat = read_numbers<double>(loc, name, H5T_NATIVE_DOUBLE, 2, dims);
  const std::size_t columns = dims[1];
  std::vector<std::vector<double>> rows(dims[0]);
  for (std::size_t r = 0; r < rows.size(); ++r)
    rows[r].assign(flat.begin() + static_cast<std::ptrdiff_t>(r * columns),
                   flat.begin() + static_cast<std::ptrdiff_t>((r + 1) * columns));
  return rows;
}

/// The C strings HDF5 allocates when reading variable-length strings, freed on scope exit.
struct VlenStrings {
  std::vector<char*> pointers;
  explicit VlenStrings(std::size_t count) : pointers(count, nullptr) {}
  VlenStrings(const VlenStrings&) = delete;
  VlenStrings& operator=(const VlenStrings&) = delete;
  ~VlenStrings() {
    for (char* pointer : pointers)
      if (pointer) H5free_memory(pointer);
  }
  std::vector<std::string> strings() const {
    std::vector<std::string> out;
    out.reserve(pointers.size());
    for (const char* pointer : pointers) out.emplace_back(pointer ? pointer : "");
    return out;
  }
};

/// Reading into a variable-length memory type needs a variable-length file type (HDF5 does not
/// convert fixed-length strings to it), so anything else is reported as a layout error.
void check_variable_string(hid_t stored_type, const char* operation, const Target& target) {
  if (stored_type < 0) fail(operation, target);
  const Handle type(stored_type, H5Tclose);
  const bool is_string = H5Tget_class(type.get()) == H5T_STRING;
  if (!is_string || H5Tis_variable_str(type.get()) <= 0)
    throw ObjectError(describe(target) + ": not a variable-length string");
}

/// A string dataset: scalar (rank 0) or 1-D.
std::vector<std::string> read_strings(hid_t loc, const std::string& name, std::size_t rank) {
  const Target target{loc, name};
  std::vector<hsize_t> dims;
  Handle dataset = open_dataset(loc, name, rank, dims);
  check_variable_string(H5Dget_type(dataset.get()), "H5Dget_type", target);
  VlenStrings buffer(element_count(dims));
  Handle type = utf8_string_type(target);
  if (!buffer.pointers.empty())
    check(H5Dread(dataset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer.pointers.data()),
          "H5Dread", target);
  return buffer.strings();
}

Handle open_attribute(hid_t loc, const std::string& name) {
  return own(H5Aopen(loc, name.c_str(), H5P_DEFAULT), H5Aclose, "H5Aopen", Target{loc, name, true});
}

/// A scalar numeric attribute, converted by HDF5 to `mem_type` whatever width it is stored in.
template <typename T>
T read_number_attribute(hid_t loc, const std::string& name, hid_t mem_type) {
  Handle attribute = open_attribute(loc, name);
  T value{};
  check(H5Aread(attribute.get(), mem_type, &value), "H5Aread", Target{loc, name, true});
  return value;
}

double read_double_attribute(hid_t loc, const std::string& name) {
  return read_number_attribute<double>(loc, name, H5T_NATIVE_DOUBLE);
}

std::int64_t read_int64_attribute(hid_t loc, const std::string& name) {
  return read_number_attribute<std::int64_t>(loc, name, H5T_NATIVE_INT64);
}

std::string read_string_attribute(hid_t loc, const std::string& name) {
  const Target target{loc, name, true};
  Handle attribute = open_attribute(loc, name);
  check_variable_string(H5Aget_type(attribute.get()), "H5Aget_type", target);
  VlenStrings buffer(1);
  Handle type = utf8_string_type(target);
  check(H5Aread(attribute.get(), type.get(), buffer.pointers.data()), "H5Aread", target);
  return buffer.strings().front();
}

/// Names of the links in `group`, in creation order.
std::vector<std::string> link_names(hid_t group) {
  const Target target{group, "."};
  H5G_info_t info{};
  check(H5Gget_info(group, &info), "H5Gget_info", target);
  std::vector<std::string> names;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t length =
        H5Lget_name_by_idx(group, ".", H5_INDEX_CRT_ORDER, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    if (length < 0) fail("H5Lget_name_by_idx", target);
    std::string name(static_cast<std::size_t>(length) + 1, '\0');
    if (H5Lget_name_by_idx(group, ".", H5_INDEX_CRT_ORDER, H5_ITER_INC, i, name.data(), name.size(),
                           H5P_DEFAULT) < 0)
      fail("H5Lget_name_by_idx", target);
    name.resize(static_cast<std::size_t>(length));
    names.push_back(std::move(name));
  }
  return names;
}

// ---------------------------------------------------------------------------------------------
// Reading the layout

/// Refuses files that are not results files, or of a later layout this reader does not know.
void check_format(hid_t file) {
  const std::string format = read_string_attribute(file, "format");
  if (format != k_format)
    throw ObjectError("attribute 'format' of / is '" + format + "', expected '" + k_format + "'");
  const std::int64_t version = read_int64_attribute(file, "format_version");
  if (version != k_format_version)
    throw ObjectError("format_version " + std::to_string(version) + " is not supported (expected " +
                      std::to_string(k_format_version) + ")");
}

void read_root_attributes(hid_t file, RunResult& result) {
  result.version = read_string_attribute(file, "ctrfe_version");
  result.fidelity = read_string_attribute(file, "fidelity");
  result.scene_name = read_string_attribute(file, "scene_name");
  result.threads = static_cast<int>(read_int64_attribute(file, "threads"));
  result.wall_s = read_double_attribute(file, "wall_s");
}

std::vector<Snap> read_snaps(hid_t sweep_group) {
  Handle group = open_group(sweep_group, "snaps");
  const std::vector<double> alpha_m = read_doubles(group.get(), "alpha_m_deg");
  const std::vector<double> before = read_doubles(group.get(), "alpha_L_before_deg");
  const std::vector<double> after = read_doubles(group.get(), "alpha_L_after_deg");
  if (before.size() != alpha_m.size() || after.size() != alpha_m.size())
    throw ObjectError(describe(Target{group.get(), "."}) + ": snap datasets differ in length");
  std::vector<Snap> snaps(alpha_m.size());
  for (std::size_t i = 0; i < snaps.size(); ++i) snaps[i] = Snap{alpha_m[i], before[i], after[i]};
  return snaps;
}

SweepResult read_sweep(hid_t sweeps_group, const std::string& direction) {
  Handle group = open_group(sweeps_group, direction);
  SweepResult sweep;
  sweep.direction = direction;
  sweep.alpha_m_deg = read_doubles(group.get(), "alpha_m_deg");
  sweep.alpha_L_deg = read_doubles(group.get(), "alpha_L_deg");
  sweep.tip_position = read_table<3>(group.get(), "tip_position");
  sweep.tip_quaternion = read_table<4>(group.get(), "tip_quaternion");
  sweep.tube_tip_angle_deg = read_matrix(group.get(), "tube_tip_angle_deg");
  sweep.snaps = read_snaps(group.get());
  sweep.newton_iterations = read_int64_attribute(group.get(), "newton_iterations");
  sweep.continuation_steps = read_int64_attribute(group.get(), "continuation_steps");
  return sweep;
}

std::vector<SweepResult> read_sweeps(hid_t file) {
  Handle group = open_group(file, "sweeps");
  std::vector<SweepResult> sweeps;
  for (const std::string& direction : link_names(group.get()))
    sweeps.push_back(read_sweep(group.get(), direction));
  return sweeps;
}

/// Backbones by index 0..n-1, the order they were written in.
std::vector<Backbone> read_backbones(hid_t file) {
  Handle group = open_group(file, "backbones");
  H5G_info_t info{};
  check(H5Gget_info(group.get(), &info), "H5Gget_info", Target{group.get(), "."});
  std::vector<Backbone> backbones(info.nlinks);
  for (std::size_t k = 0; k < backbones.size(); ++k) {
    Handle entry = open_group(group.get(), std::to_string(k));
    backbones[k].points = read_table<3>(entry.get(), "points");
    backbones[k].alpha_m_deg = read_double_attribute(entry.get(), "alpha_m_deg");
    backbones[k].direction = read_string_attribute(entry.get(), "direction");
  }
  return backbones;
}

std::vector<ProfileEntry> read_profile(hid_t file) {
  Handle group = open_group(file, "profile");
  const std::vector<std::string> labels = read_strings(group.get(), "label", 1);
  const std::vector<std::string> kinds = read_strings(group.get(), "kind", 1);
  const std::vector<double> seconds = read_doubles(group.get(), "seconds");
  const std::vector<std::int64_t> calls = read_int64s(group.get(), "calls");
  const std::size_t n = labels.size();
  if (kinds.size() != n || seconds.size() != n || calls.size() != n)
    throw ObjectError("/profile: datasets differ in length");
  std::vector<ProfileEntry> profile(n);
  for (std::size_t i = 0; i < n; ++i)
    profile[i] = ProfileEntry{labels[i], kinds[i], seconds[i], calls[i]};
  return profile;
}

/// The columns of /time_series; none where the file has no such group (files of format 1 written
/// before it existed).
std::vector<SeriesColumn> read_time_series(hid_t file) {
  std::vector<SeriesColumn> columns;
  if (H5Lexists(file, "time_series", H5P_DEFAULT) <= 0) return columns;
  Handle group = open_group(file, "time_series");
  for (const std::string& name : link_names(group.get())) {
    SeriesColumn c;
    c.name = name;
    c.values = read_doubles(group.get(), name);
    Handle dataset = own(H5Dopen2(group.get(), name.c_str(), H5P_DEFAULT), H5Dclose, "H5Dopen2",
                         Target{group.get(), name});
    c.unit = read_string_attribute(dataset.get(), "unit");
    columns.push_back(std::move(c));
  }
  return columns;
}

/// /surfaces where the file has it (robot shell runs); empty otherwise.
SurfaceSeries read_surfaces(hid_t file) {
  SurfaceSeries sf;
  if (H5Lexists(file, "surfaces", H5P_DEFAULT) <= 0) return sf;
  Handle group = open_group(file, "surfaces");
  sf.points = read_table<3>(group.get(), "points");
  std::vector<hsize_t> dims;
  const std::vector<std::int64_t> cells =
      read_numbers<std::int64_t>(group.get(), "cells", H5T_NATIVE_INT64, 2, dims);
  sf.nodes_per_cell = int(dims[1]);
  sf.cells.assign(cells.begin(), cells.end());
  sf.cell_type = read_string_attribute(group.get(), "cell_type");
  sf.outer_points = int(read_int64_attribute(group.get(), "outer_points"));
  Handle snapshots = open_group(group.get(), "snapshots");
  for (const std::string& name : link_names(snapshots.get())) {
    Handle entry = open_group(snapshots.get(), name);
    SurfaceSeries::Snapshot snap;
    snap.displacement = read_table<3>(entry.get(), "displacement");
    snap.time = read_double_attribute(entry.get(), "time");
    snap.alpha_m_deg = read_double_attribute(entry.get(), "alpha_m_deg");
    snap.direction = read_string_attribute(entry.get(), "direction");
    sf.snapshots.push_back(std::move(snap));
  }
  return sf;
}

RunResult read_file(const std::string& path) {
  require_regular_file(path);  // H5Fopen would block on a FIFO
  Handle file = own(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose, "H5Fopen",
                    Target{H5I_INVALID_HID, path});
  check_format(file.get());
  RunResult result;
  read_root_attributes(file.get(), result);
  result.scene_text = read_strings(file.get(), "scene", 0).front();
  result.sweeps = read_sweeps(file.get());
  result.backbones = read_backbones(file.get());
  result.profile = read_profile(file.get());
  result.time_series = read_time_series(file.get());
  result.surfaces = read_surfaces(file.get());
  if (H5Lexists(file.get(), "reference", H5P_DEFAULT) > 0) {
    Handle group = open_group(file.get(), "reference");
    result.reference_fidelity = read_string_attribute(group.get(), "fidelity");
    for (const std::string& direction : link_names(group.get()))
      result.reference_sweeps.push_back(read_sweep(group.get(), direction));
  }
  return result;
}

/// The image of `result` (and `resume`) put on disk at `path` by the safe writer; `caller` names
/// the public function in messages.
void write_image(const char* caller, const std::string& path, const RunResult& result,
                 const ResumeData* resume) {
  const SilenceHdf5Errors silence;
  std::string bytes;
  try {
    bytes = file_image(result, resume);
  } catch (const ObjectError& error) {
    throw std::runtime_error(std::string(caller) + ": cannot write '" + path +
                             "': " + error.what());
  }
  write_file_atomically(path, bytes);
}

}  // namespace

void write_results(const std::string& path, const RunResult& result) {
  write_image("write_results", path, result, nullptr);
}

const std::vector<double>& ResumeData::at(const std::string& name) const {
  for (const auto& [key, values] : arrays)
    if (key == name) return values;
  throw std::runtime_error("checkpoint: no array '" + name + "'");
}

void write_checkpoint(const std::string& path, const RunResult& partial, const ResumeData& resume) {
  write_image("write_checkpoint", path, partial, &resume);
}

std::pair<RunResult, ResumeData> read_checkpoint(const std::string& path) {
  const SilenceHdf5Errors silence;
  try {
    RunResult partial = read_file(path);
    Handle file = own(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose, "H5Fopen",
                      Target{H5I_INVALID_HID, path});
    if (H5Lexists(file.get(), "checkpoint", H5P_DEFAULT) <= 0)
      throw ObjectError("no /checkpoint group: a results file, not a checkpoint");
    Handle group = open_group(file.get(), "checkpoint");
    ResumeData resume;
    resume.scene_text = read_strings(group.get(), "scene", 0).front();
    Handle arrays = open_group(group.get(), "arrays");
    for (const std::string& name : link_names(arrays.get()))
      resume.arrays.emplace_back(name, read_doubles(arrays.get(), name));
    return {std::move(partial), std::move(resume)};
  } catch (const std::exception& error) {
    throw std::runtime_error("read_checkpoint: cannot read '" + path + "': " + error.what());
  }
}

RunResult read_results(const std::string& path) {
  const SilenceHdf5Errors silence;
  try {
    return read_file(path);
  } catch (const std::exception& error) {
    throw std::runtime_error("read_results: cannot read '" + path + "': " + error.what());
  }
}

}  // namespace ctrfe
