// SPDX-License-Identifier: MIT
/// @file test_results_writer.cpp
/// The HDF5 results file: round trip, readability by h5dump and h5py, atomic failure, the
/// twist-curve plotter, and the hysteresis summary.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/model/run_result.hpp"
#include "io/results_writer.hpp"

namespace ctrfe {
namespace {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// Helpers

/// Runs a shell command; its exit status, or -1 if it did not exit normally.
int run_shell(const std::string& command) {
  const int status = std::system(command.c_str());
  return (status != -1 && WIFEXITED(status)) ? WEXITSTATUS(status) : -1;
}

std::string quoted(const fs::path& path) { return "'" + path.string() + "'"; }

bool have_h5dump() { return run_shell("command -v h5dump >/dev/null 2>&1") == 0; }

constexpr const char* k_python = "/usr/bin/python3";

bool python_has(const std::string& modules) {
  return run_shell(std::string(k_python) + " -c 'import " + modules + "' >/dev/null 2>&1") == 0;
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

/// A double as Python parses it back exactly.
std::string python_float(double value) {
  std::ostringstream text;
  text << std::setprecision(17) << value;
  return "float('" + text.str() + "')";
}

SweepResult sweep_of(const std::string& direction, std::vector<double> alpha_m,
                     std::vector<double> alpha_L) {
  SweepResult sweep;
  sweep.direction = direction;
  sweep.alpha_m_deg = std::move(alpha_m);
  sweep.alpha_L_deg = std::move(alpha_L);
  return sweep;
}

/// Fills the per-state tip pose and tube angles from the state index, so each value is distinct.
void add_tip_data(SweepResult& sweep, double offset) {
  for (std::size_t i = 0; i < sweep.alpha_m_deg.size(); ++i) {
    const double s = static_cast<double>(i) + offset;
    sweep.tip_position.push_back({10.0 * s, -0.1 * s, 150.0 + s / 3.0});
    sweep.tip_quaternion.push_back({1.0 / (1.0 + s), 0.1 * s, -0.2 * s, 0.3 * s});
    sweep.tube_tip_angle_deg.push_back({sweep.alpha_m_deg[i] / 7.0, sweep.alpha_L_deg[i] / 3.0});
  }
}

/// Two sweeps with a snap each (the two states at the snap input), awkward doubles (-0, a
/// subnormal, 0.1), an iteration count beyond 32 bits, two backbones, profile entries and a
/// multi-line non-ASCII scene text.
RunResult synthetic_result() {
  RunResult result;
  result.fidelity = "kinematic";
  result.scene_name = "robot_c — 93 mm";
  result.scene_text =
      "# Robot C, α_m swept 0 → 360°\nname = \"robot_c\"\n\n[[tube]]\nradius_mm = 93.0  # ρ\n";
  result.version = "0.1.0-test";
  result.threads = 3;
  result.wall_s = 1.2345e-3;

  SweepResult cw = sweep_of("cw", {0.0, 1.0, 2.0, 2.5, 2.5, 3.0, 4.0},
                            {-0.0, 0.1, 4.9406564584124654e-324, 2.4, 190.25, 191.0, 192.0});
  add_tip_data(cw, 0.0);
  cw.snaps = {Snap{2.5, 2.4, 190.25}};
  cw.newton_iterations = 123456789012;
  cw.continuation_steps = 42;

  SweepResult ccw =
      sweep_of("ccw", {4.0, 3.0, 1.5, 1.5, 1.0, 0.0}, {192.0, 191.5, 189.0, 1.75, 1.0, 0.0});
  add_tip_data(ccw, 0.5);
  ccw.snaps = {Snap{1.5, 189.0, 1.75}};
  ccw.newton_iterations = 7;
  ccw.continuation_steps = 6;
  result.sweeps = {cw, ccw};

  result.backbones = {
      Backbone{0.0, "cw", {{0.0, 0.0, 0.0}, {0.5, 0.1, 75.0}, {2.0, 0.4, 150.0}}},
      Backbone{2.5,
               "ccw",
               {{0.0, 0.0, 0.0}, {-0.5, 0.2, 50.0}, {-1.0, 0.3, 100.0}, {-2.5, 0.9, 150.0}}}};
  result.profile = {ProfileEntry{"twist_bvp.solve", "kernel", 0.125, 9000000000},
                    ProfileEntry{"sweep · cw", "phase", 1.0e-3, 1},
                    ProfileEntry{"", "phase", 0.0, 0}};
  result.time_series = {{"time", "s", {0.0, 0.5, 1.0}},
                        {"lag_deg", "deg", {0.0, -1.25e-7, 3.0e-300}},
                        {"newton_iterations", "1", {0.0, 4.0, 5.0}}};
  return result;
}

/// No snaps, no backbones, no profile, and a sweep without states: every zero-length dataset.
RunResult empty_result() {
  RunResult result;
  result.fidelity = "rod";
  result.scene_name = "empty";
  result.scene_text = "";
  result.version = "0.1.0";
  SweepResult cw = sweep_of("cw", {0.0, 1.0}, {0.0, 1.5});
  add_tip_data(cw, 0.0);
  result.sweeps = {cw, sweep_of("ccw", {}, {})};
  return result;
}

void expect_same_bits(double expected, double actual, const std::string& where) {
  EXPECT_EQ(std::bit_cast<std::uint64_t>(expected), std::bit_cast<std::uint64_t>(actual))
      << where << ": expected " << expected << ", read " << actual;
}

void expect_same_values(const std::vector<double>& expected, const std::vector<double>& actual,
                        const std::string& where) {
  ASSERT_EQ(expected.size(), actual.size()) << where;
  for (std::size_t i = 0; i < expected.size(); ++i)
    expect_same_bits(expected[i], actual[i], where + "[" + std::to_string(i) + "]");
}

template <typename Row>
void expect_same_rows(const std::vector<Row>& expected, const std::vector<Row>& actual,
                      const std::string& where) {
  ASSERT_EQ(expected.size(), actual.size()) << where;
  for (std::size_t i = 0; i < expected.size(); ++i)
    expect_same_values(std::vector<double>(expected[i].begin(), expected[i].end()),
                       std::vector<double>(actual[i].begin(), actual[i].end()),
                       where + "[" + std::to_string(i) + "]");
}

void expect_same_sweep(const SweepResult& expected, const SweepResult& actual) {
  const std::string where = "sweep " + expected.direction;
  EXPECT_EQ(expected.direction, actual.direction);
  expect_same_values(expected.alpha_m_deg, actual.alpha_m_deg, where + " alpha_m_deg");
  expect_same_values(expected.alpha_L_deg, actual.alpha_L_deg, where + " alpha_L_deg");
  expect_same_rows(expected.tip_position, actual.tip_position, where + " tip_position");
  expect_same_rows(expected.tip_quaternion, actual.tip_quaternion, where + " tip_quaternion");
  expect_same_rows(expected.tube_tip_angle_deg, actual.tube_tip_angle_deg,
                   where + " tube_tip_angle_deg");
  ASSERT_EQ(expected.snaps.size(), actual.snaps.size()) << where;
  for (std::size_t i = 0; i < expected.snaps.size(); ++i) {
    expect_same_bits(expected.snaps[i].alpha_m_deg, actual.snaps[i].alpha_m_deg, where + " snap");
    expect_same_bits(expected.snaps[i].alpha_L_before_deg, actual.snaps[i].alpha_L_before_deg,
                     where + " snap before");
    expect_same_bits(expected.snaps[i].alpha_L_after_deg, actual.snaps[i].alpha_L_after_deg,
                     where + " snap after");
  }
  EXPECT_EQ(expected.newton_iterations, actual.newton_iterations) << where;
  EXPECT_EQ(expected.continuation_steps, actual.continuation_steps) << where;
}

void expect_same_result(const RunResult& expected, const RunResult& actual) {
  ASSERT_EQ(expected.time_series.size(), actual.time_series.size());
  for (std::size_t c = 0; c < expected.time_series.size(); ++c) {
    EXPECT_EQ(expected.time_series[c].name, actual.time_series[c].name);
    EXPECT_EQ(expected.time_series[c].unit, actual.time_series[c].unit);
    ASSERT_EQ(expected.time_series[c].values.size(), actual.time_series[c].values.size());
    for (std::size_t i = 0; i < expected.time_series[c].values.size(); ++i)
      expect_same_bits(expected.time_series[c].values[i], actual.time_series[c].values[i],
                       expected.time_series[c].name);
  }
  EXPECT_EQ(expected.fidelity, actual.fidelity);
  EXPECT_EQ(expected.scene_name, actual.scene_name);
  EXPECT_EQ(expected.scene_text, actual.scene_text);
  EXPECT_EQ(expected.version, actual.version);
  EXPECT_EQ(expected.threads, actual.threads);
  expect_same_bits(expected.wall_s, actual.wall_s, "wall_s");
  ASSERT_EQ(expected.sweeps.size(), actual.sweeps.size());
  for (std::size_t i = 0; i < expected.sweeps.size(); ++i)
    expect_same_sweep(expected.sweeps[i], actual.sweeps[i]);
  ASSERT_EQ(expected.backbones.size(), actual.backbones.size());
  for (std::size_t k = 0; k < expected.backbones.size(); ++k) {
    const std::string where = "backbone " + std::to_string(k);
    expect_same_bits(expected.backbones[k].alpha_m_deg, actual.backbones[k].alpha_m_deg, where);
    EXPECT_EQ(expected.backbones[k].direction, actual.backbones[k].direction) << where;
    expect_same_rows(expected.backbones[k].points, actual.backbones[k].points, where + " points");
  }
  const SurfaceSeries &es = expected.surfaces, &as = actual.surfaces;
  expect_same_rows(es.points, as.points, "surfaces points");
  EXPECT_EQ(es.cell_type, as.cell_type);
  EXPECT_EQ(es.nodes_per_cell, as.nodes_per_cell);
  EXPECT_EQ(es.cells, as.cells);
  EXPECT_EQ(es.outer_points, as.outer_points);
  ASSERT_EQ(es.snapshots.size(), as.snapshots.size());
  for (std::size_t k = 0; k < es.snapshots.size(); ++k) {
    const std::string where = "surface snapshot " + std::to_string(k);
    expect_same_bits(es.snapshots[k].time, as.snapshots[k].time, where + " time");
    expect_same_bits(es.snapshots[k].alpha_m_deg, as.snapshots[k].alpha_m_deg, where);
    EXPECT_EQ(es.snapshots[k].direction, as.snapshots[k].direction) << where;
    expect_same_rows(es.snapshots[k].displacement, as.snapshots[k].displacement, where);
  }
  EXPECT_EQ(expected.reference_fidelity, actual.reference_fidelity);
  ASSERT_EQ(expected.reference_sweeps.size(), actual.reference_sweeps.size());
  for (std::size_t i = 0; i < expected.reference_sweeps.size(); ++i)
    expect_same_sweep(expected.reference_sweeps[i], actual.reference_sweeps[i]);
  ASSERT_EQ(expected.profile.size(), actual.profile.size());
  for (std::size_t i = 0; i < expected.profile.size(); ++i) {
    const std::string where = "profile " + std::to_string(i);
    EXPECT_EQ(expected.profile[i].label, actual.profile[i].label) << where;
    EXPECT_EQ(expected.profile[i].kind, actual.profile[i].kind) << where;
    expect_same_bits(expected.profile[i].seconds, actual.profile[i].seconds, where);
    EXPECT_EQ(expected.profile[i].calls, actual.profile[i].calls) << where;
  }
}

/// A fresh directory per test, removed afterwards.
class ResultsWriterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("ctrfe_results_" + std::to_string(getpid()) + "_" +
                                        info->test_suite_name() + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }
  fs::path dir_;
};

// ---------------------------------------------------------------------------------------------
// Round trip

TEST_F(ResultsWriterTest, RoundTripPreservesEveryValue) {
  const RunResult written = synthetic_result();
  const fs::path path = dir_ / "run.h5";
  write_results(path.string(), written);
  EXPECT_TRUE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path.string() + ".partial"));
  expect_same_result(written, read_results(path.string()));
}

// A robot run's extras: both tubes' surfaces (two tri6 cells, two snapshots with displacements
// that are not round numbers) and the kinematic reference sweeps, read back bit for bit; a
// snapshot of the wrong size is refused with its path, and nothing is left on disk.
TEST_F(ResultsWriterTest, RobotSurfacesAndReferenceRoundTrip) {
  RunResult written = synthetic_result();
  SurfaceSeries& sf = written.surfaces;
  for (int i = 0; i < 9; ++i) sf.points.push_back({0.1 * i, std::sqrt(2.0 + i), -1.0 / (3 + i)});
  sf.cell_type = "triangle6";
  sf.nodes_per_cell = 6;
  sf.cells = {0, 1, 2, 3, 4, 5, 2, 1, 6, 4, 7, 8};
  sf.outer_points = 4;
  for (int k = 0; k < 2; ++k) {
    SurfaceSeries::Snapshot snap{0.25 * k, 30.0 * k, k ? "ccw" : "cw", {}};
    for (int i = 0; i < 9; ++i) snap.displacement.push_back({1e-3 * i * k, -std::exp(-i), 1.0 / 7});
    sf.snapshots.push_back(snap);
  }
  written.reference_fidelity = "kinematic";
  written.reference_sweeps = written.sweeps;
  const fs::path path = dir_ / "robot.h5";
  write_results(path.string(), written);
  expect_same_result(written, read_results(path.string()));

  RunResult bad = written;
  bad.surfaces.snapshots[1].displacement.pop_back();
  const fs::path bad_path = dir_ / "bad.h5";
  try {
    write_results(bad_path.string(), bad);
    ADD_FAILURE() << "a short snapshot was written";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("/surfaces/snapshots/1"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(bad_path));
}

// A checkpoint is a results file plus /checkpoint: both read back exactly; a plain results file
// is not a checkpoint, and reading it as one names the file and what is missing.
TEST_F(ResultsWriterTest, CheckpointRoundTripAndAResultsFileIsNotOne) {
  const RunResult written = synthetic_result();
  ResumeData resume;
  resume.scene_text = "name = \"x\"\n";
  resume.arrays = {{"time", {0.25}}, {"velocity", {1.0, -2.5e-300, 3.0}}, {"empty", {}}};
  const fs::path path = dir_ / "run.checkpoint.h5";
  write_checkpoint(path.string(), written, resume);
  const auto [partial, back] = read_checkpoint(path.string());
  expect_same_result(written, partial);
  EXPECT_EQ(back.scene_text, resume.scene_text);
  ASSERT_EQ(back.arrays.size(), 3u);
  EXPECT_EQ(back.at("velocity"), resume.at("velocity"));
  EXPECT_TRUE(back.at("empty").empty());
  EXPECT_THROW((void)back.at("missing"), std::runtime_error);
  const fs::path plain = dir_ / "run.h5";
  write_results(plain.string(), written);
  try {
    (void)read_checkpoint(plain.string());
    ADD_FAILURE() << "a results file read as a checkpoint";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(plain.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("/checkpoint"), std::string::npos) << e.what();
  }
}

TEST_F(ResultsWriterTest, ZeroLengthSnapsProfileAndSweepRoundTrip) {
  const RunResult written = empty_result();
  const fs::path path = dir_ / "empty.h5";
  write_results(path.string(), written);
  const RunResult read = read_results(path.string());
  expect_same_result(written, read);
  ASSERT_EQ(read.sweeps.size(), 2u);
  EXPECT_TRUE(read.sweeps[0].snaps.empty());
  EXPECT_TRUE(read.sweeps[1].alpha_m_deg.empty());
  EXPECT_TRUE(read.profile.empty());
}

TEST_F(ResultsWriterTest, CreatesMissingParentDirectories) {
  const fs::path path = dir_ / "a" / "b" / "run.h5";
  write_results(path.string(), synthetic_result());
  EXPECT_TRUE(fs::is_regular_file(path));
}

TEST_F(ResultsWriterTest, OverwritesAnExistingFile) {
  const fs::path path = dir_ / "run.h5";
  write_results(path.string(), synthetic_result());
  RunResult second = empty_result();
  second.scene_name = "second";
  write_results(path.string(), second);
  EXPECT_EQ(read_results(path.string()).scene_name, "second");
}

// ---------------------------------------------------------------------------------------------
// Failures

/// Runs `action`, expects std::runtime_error, and returns its message.
template <typename Action>
std::string runtime_error_message(Action action) {
  try {
    action();
  } catch (const std::runtime_error& error) {
    return error.what();
  }
  ADD_FAILURE() << "no std::runtime_error thrown";
  return "";
}

TEST_F(ResultsWriterTest, UncreatableDirectoryThrowsAndLeavesNothing) {
  write_text(dir_ / "blocker", "a regular file where a directory should be");
  const fs::path path = dir_ / "blocker" / "sub" / "run.h5";
  const std::string message =
      runtime_error_message([&] { write_results(path.string(), synthetic_result()); });
  EXPECT_NE(message.find(path.string()), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path.string() + ".partial"));
}

TEST_F(ResultsWriterTest, FailedWriteRemovesPartialAndKeepsPreviousFile) {
  const fs::path path = dir_ / "run.h5";
  RunResult first = synthetic_result();
  first.scene_name = "first";
  write_results(path.string(), first);

  // Two sweeps with the same direction: HDF5 refuses the second group half-way through the file.
  RunResult broken = synthetic_result();
  broken.sweeps.push_back(broken.sweeps.front());
  const std::string message = runtime_error_message([&] { write_results(path.string(), broken); });
  EXPECT_NE(message.find(path.string()), std::string::npos) << message;
  EXPECT_NE(message.find("/sweeps/cw"), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(path.string() + ".partial"));
  EXPECT_EQ(read_results(path.string()).scene_name, "first");
}

TEST_F(ResultsWriterTest, InconsistentSweepIsRejected) {
  RunResult result = synthetic_result();
  result.sweeps[0].tip_position.pop_back();
  const fs::path path = dir_ / "run.h5";
  const std::string message = runtime_error_message([&] { write_results(path.string(), result); });
  EXPECT_NE(message.find("tip_position"), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path.string() + ".partial"));
}

TEST_F(ResultsWriterTest, ReadingAMissingOrForeignFileThrowsNamingIt) {
  const fs::path missing = dir_ / "missing.h5";
  EXPECT_NE(runtime_error_message([&] { read_results(missing.string()); }).find(missing.string()),
            std::string::npos);
  const fs::path text = dir_ / "not_hdf5.h5";
  write_text(text, "plain text\n");
  EXPECT_NE(runtime_error_message([&] { read_results(text.string()); }).find(text.string()),
            std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// External readers

TEST_F(ResultsWriterTest, ReadableByH5dump) {
  if (!have_h5dump()) GTEST_SKIP() << "h5dump not installed";
  const fs::path path = dir_ / "run.h5";
  write_results(path.string(), synthetic_result());
  const fs::path out = dir_ / "h5dump.txt";
  ASSERT_EQ(run_shell("h5dump -H " + quoted(path) + " > " + quoted(out) + " 2>&1"), 0)
      << read_text(out);
  const std::string header = read_text(out);
  for (const char* expected :
       {"ATTRIBUTE \"format_version\"", "DATASET \"scene\"", "GROUP \"sweeps\"", "GROUP \"ccw\"",
        "DATASET \"tip_position\"", "( 7, 3 )", "DATASET \"alpha_L_before_deg\"",
        "GROUP \"summary\"", "DATASET \"points\"", "DATASET \"calls\"", "H5T_CSET_UTF8",
        "STRSIZE H5T_VARIABLE", "H5T_IEEE_F64LE", "H5T_STD_I64LE"})
    EXPECT_NE(header.find(expected), std::string::npos) << "missing " << expected;
}

TEST_F(ResultsWriterTest, ReadableByH5py) {
  if (!python_has("h5py")) GTEST_SKIP() << k_python << " cannot import h5py";
  const RunResult result = synthetic_result();
  const fs::path path = dir_ / "run.h5";
  write_results(path.string(), result);
  // Strings must come back as str (variable-length UTF-8), sweeps in written order.
  const std::string check =
      "import sys, h5py\n"
      "f = h5py.File(sys.argv[1], 'r')\n"
      "checks = {\n"
      "  'format': f.attrs['format'] == 'ctrfe-results',\n"
      "  'version': int(f.attrs['format_version']) == 1,\n"
      "  'scene_name': f.attrs['scene_name'] == '" +
      result.scene_name +
      "',\n"
      "  'scene': f['scene'].asstr()[()].startswith('# Robot C, α_m'),\n"
      "  'order': list(f['sweeps']) == ['cw', 'ccw'],\n"
      "  'alpha_L': f['sweeps/cw/alpha_L_deg'][4] == 190.25,\n"
      "  'shape': f['sweeps/ccw/tip_quaternion'].shape == (6, 4),\n"
      "  'snap': f['summary'].attrs['snap_ccw_deg'] == 1.5,\n"
      "  'hysteresis': f['summary'].attrs['max_hysteresis_deg'] == " +
      python_float(max_hysteresis_deg(result)) +
      ",\n"
      "  'states': int(f['summary'].attrs['states']) == 13,\n"
      "  'label': f['profile/label'].asstr()[1] == 'sweep · cw',\n"
      "}\n"
      "bad = [name for name, ok in checks.items() if not ok]\n"
      "print('failed:', bad)\n"
      "sys.exit(1 if bad else 0)\n";
  write_text(dir_ / "check.py", check);
  const fs::path out = dir_ / "h5py.txt";
  EXPECT_EQ(run_shell(std::string(k_python) + " " + quoted(dir_ / "check.py") + " " + quoted(path) +
                      " > " + quoted(out) + " 2>&1"),
            0)
      << read_text(out);
}

TEST_F(ResultsWriterTest, SummaryHasNanWhereNoSnap) {
  if (!python_has("h5py")) GTEST_SKIP() << k_python << " cannot import h5py";
  const fs::path path = dir_ / "empty.h5";
  write_results(path.string(), empty_result());
  const std::string check =
      "import sys, math, h5py\n"
      "s = h5py.File(sys.argv[1], 'r')['summary'].attrs\n"
      "ok = math.isnan(s['snap_cw_deg']) and math.isnan(s['snap_ccw_deg'])\n"
      "ok = ok and s['max_hysteresis_deg'] == 0.0 and int(s['states']) == 2\n"
      "sys.exit(0 if ok else 1)\n";
  write_text(dir_ / "check.py", check);
  EXPECT_EQ(run_shell(std::string(k_python) + " " + quoted(dir_ / "check.py") + " " + quoted(path)),
            0);
}

// ---------------------------------------------------------------------------------------------
// The plotter

const fs::path k_plot_script = fs::path(CTRFE_SOURCE_DIR) / "apps" / "plot_twist.py";

TEST_F(ResultsWriterTest, PlotScriptWritesPng) {
  if (!python_has("matplotlib, h5py")) GTEST_SKIP() << k_python << " lacks matplotlib or h5py";
  const fs::path path = dir_ / "run.h5";
  write_results(path.string(), synthetic_result());
  // The PNG goes to standard output only: the script opens no file for writing (ctrfe writes
  // what it prints through io/safe_output.hpp).
  const fs::path png = dir_ / "twist.png";
  const fs::path err = dir_ / "plot.txt";
  ASSERT_EQ(run_shell(std::string(k_python) + " " + quoted(k_plot_script) + " " + quoted(path) +
                      " > " + quoted(png) + " 2> " + quoted(err)),
            0)
      << read_text(err);
  EXPECT_EQ(read_text(err), "");
  const std::string bytes = read_text(png);
  ASSERT_GE(bytes.size(), 8u);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
}

TEST_F(ResultsWriterTest, PlotScriptFailsOnUnreadableFile) {
  if (!python_has("matplotlib, h5py")) GTEST_SKIP() << k_python << " lacks matplotlib or h5py";
  const fs::path text = dir_ / "not_hdf5.h5";
  write_text(text, "plain text\n");
  const fs::path png = dir_ / "twist.png";
  const fs::path out = dir_ / "plot.txt";
  EXPECT_NE(run_shell(std::string(k_python) + " " + quoted(k_plot_script) + " " + quoted(text) +
                      " > " + quoted(png) + " 2> " + quoted(out)),
            0);
  EXPECT_NE(read_text(out).find(text.string()), std::string::npos) << read_text(out);
  EXPECT_EQ(read_text(png), "") << "nothing rendered";
}

// ---------------------------------------------------------------------------------------------
// first_non_finite: where a NaN sits, so that a run holding one fails and says where

TEST(NonFiniteTest, NamesTheFirstNonFiniteNumberByItsPathInTheFile) {
  RunResult r = synthetic_result();
  ASSERT_EQ(first_non_finite(r), std::nullopt);
  RunResult tip = r;
  tip.sweeps.back().tip_position[1][2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(first_non_finite(tip), "/sweeps/" + r.sweeps.back().direction + "/tip_position[1][2]");
  RunResult backbone = r;
  backbone.backbones.front().points.back()[0] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(
      first_non_finite(backbone),
      "/backbones/0/points[" + std::to_string(r.backbones.front().points.size() - 1) + "][0]");
  RunResult series = r;
  series.time_series.push_back({"lag_deg", "deg", {0.0, -std::numeric_limits<double>::infinity()}});
  EXPECT_EQ(first_non_finite(series), "/time_series/lag_deg[1]");
}

// ---------------------------------------------------------------------------------------------
// max_hysteresis_deg

RunResult with_sweeps(std::vector<SweepResult> sweeps) {
  RunResult result;
  result.sweeps = std::move(sweeps);
  return result;
}

TEST(HysteresisTest, KnownMaximumOnCommonGrid) {
  const RunResult result = with_sweeps({sweep_of("cw", {0, 1, 2, 3, 4}, {0, 1, 2, 3, 4}),
                                        sweep_of("ccw", {4, 3, 2, 1, 0}, {4, 3.5, 2.25, 1, 0})});
  EXPECT_DOUBLE_EQ(max_hysteresis_deg(result), 0.5);
}

TEST(HysteresisTest, SignOfTheGapDoesNotMatter) {
  const RunResult result =
      with_sweeps({sweep_of("ccw", {2, 1, 0}, {2, 1, 0}), sweep_of("cw", {0, 1, 2}, {0, 4, 2})});
  EXPECT_DOUBLE_EQ(max_hysteresis_deg(result), 3.0);
}

TEST(HysteresisTest, IgnoresInputsRepeatedAtSnaps) {
  // CW snaps at 2 (two states there); CCW snaps at 1.5, its two inputs 1e-12 apart. Both inputs
  // are sampled once by the other sweep, where a naive comparison would find gaps of ~58 and ~98.
  const RunResult result = with_sweeps(
      {sweep_of("cw", {0, 1, 1.5, 2, 2, 3}, {0, 1, 1.5, 2, 100, 101}),
       sweep_of("ccw", {3, 2, 1.5, 1.5 + 1e-12, 1, 0}, {101.25, 100.5, 60, 1.5, 1, 0})});
  EXPECT_DOUBLE_EQ(max_hysteresis_deg(result), 0.25);
}

TEST(HysteresisTest, MatchesInputsWithinTolerance) {
  // 0.1 + 0.2 is one ulp above 0.3: the same input. 1 + 1e-6 is a different input.
  const RunResult result = with_sweeps({sweep_of("cw", {0, 0.1 + 0.2, 1}, {0, 0, 0}),
                                        sweep_of("ccw", {1 + 1e-6, 0.3, 0}, {50, 5, 0})});
  EXPECT_DOUBLE_EQ(max_hysteresis_deg(result), 5.0);
}

TEST(HysteresisTest, SkipsNonFiniteSamples) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const RunResult result = with_sweeps(
      {sweep_of("cw", {0, 1, 2}, {0, nan, 2}), sweep_of("ccw", {2, 1, 0}, {2.5, 9, 0})});
  EXPECT_DOUBLE_EQ(max_hysteresis_deg(result), 0.5);
}

TEST(HysteresisTest, MissingSweepGivesZero) {
  const SweepResult cw = sweep_of("cw", {0, 1}, {0, 5});
  const SweepResult ccw = sweep_of("ccw", {1, 0}, {1, 0});
  EXPECT_EQ(max_hysteresis_deg(with_sweeps({cw})), 0.0);
  EXPECT_EQ(max_hysteresis_deg(with_sweeps({ccw})), 0.0);
  EXPECT_EQ(max_hysteresis_deg(with_sweeps({})), 0.0);
  EXPECT_EQ(max_hysteresis_deg(with_sweeps({cw, sweep_of("loop", {1, 0}, {1, 0})})), 0.0);
  EXPECT_DOUBLE_EQ(max_hysteresis_deg(with_sweeps({cw, ccw})), 4.0);
}

TEST(HysteresisTest, NoCommonInputGivesZero) {
  const RunResult result =
      with_sweeps({sweep_of("cw", {0, 2}, {0, 2}), sweep_of("ccw", {3, 1}, {30, 10})});
  EXPECT_EQ(max_hysteresis_deg(result), 0.0);
}

TEST(HysteresisTest, MismatchedLengthsThrow) {
  const RunResult result =
      with_sweeps({sweep_of("cw", {0, 1, 2}, {0, 1}), sweep_of("ccw", {1, 0}, {1, 0})});
  EXPECT_THROW(max_hysteresis_deg(result), std::invalid_argument);
}

}  // namespace
}  // namespace ctrfe
