// SPDX-License-Identifier: MIT
/// @file scene_loader.cpp
/// Scene files, in three stages: parse the TOML, apply the `--set` overrides to the parsed table,
/// then validate the table against the schema of docs/scenes.md while filling the Scene. Overrides
/// act on the table, not on the Scene, so an overridden value passes the same checks as one
/// written in the file, and the stored resolved_text is exactly what was validated.

#include "io/scene_loader.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <iomanip>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <sstream>
#include <string_view>
#include <utility>

#include "core/model/run_estimate.hpp"
#include "core/model/shell_mesh_plan.hpp"
#include "io/input_file.hpp"
#include "io/safe_output.hpp"
#include "io/scene_table.hpp"

namespace ctrfe {
namespace {

constexpr double infinity = std::numeric_limits<double>::infinity();
/// Overrides name this as their file: the error is in the command line, not in the scene file.
constexpr const char* override_source = "--set";

// ---- Message helpers -------------------------------------------------------------------------

/// 12 significant digits: binary round-off disappears (2.66 - 0.44 prints as 2.22), while values
/// that differ in a late digit still print apart.
std::string format_number(double x) {
  std::ostringstream os;
  os << std::setprecision(12) << x;
  return os.str();
}

std::string quote(std::string_view text) { return "\"" + std::string(text) + "\""; }

std::string quoted_list(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& item : items) out += (out.empty() ? "" : ", ") + quote(item);
  return out;
}

/// The TOML type names a user reads in the format description.
std::string type_name(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::table:
      return "table";
    case toml::node_type::array:
      return "array";
    case toml::node_type::string:
      return "string";
    case toml::node_type::integer:
      return "integer";
    case toml::node_type::floating_point:
      return "float";
    case toml::node_type::boolean:
      return "boolean";
    case toml::node_type::date:
      return "date";
    case toml::node_type::time:
      return "time";
    case toml::node_type::date_time:
      return "date-time";
    case toml::node_type::none:
      break;
  }
  return "nothing";
}

std::string child_key(const std::string& parent, std::string_view name) {
  return parent.empty() ? std::string(name) : parent + "." + std::string(name);
}

std::string element_key(const std::string& parent, std::size_t index) {
  return parent + "[" + std::to_string(index) + "]";
}

/// Names are used in file names and as `--set tubes.NAME.key` path steps, so they are restricted
/// to the characters of a TOML bare key.
bool is_bare_name(std::string_view text) {
  const auto allowed = [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '-';
  };
  return !text.empty() && std::all_of(text.begin(), text.end(), allowed);
}

// ---- Allowed ranges --------------------------------------------------------------------------

/// An interval of allowed values, each end open or closed, infinite where unbounded. Infinite and
/// NaN inputs are never contained: every end comparison fails for them.
struct Interval {
  double lo = -infinity;
  bool lo_closed = false;
  double hi = infinity;
  bool hi_closed = false;

  bool contains(double x) const {
    const bool above = lo_closed ? x >= lo : x > lo;
    const bool below = hi_closed ? x <= hi : x < hi;
    return above && below;
  }

  std::string describe() const {
    const bool has_lo = lo > -infinity;
    const bool has_hi = hi < infinity;
    if (has_lo && has_hi) {
      return std::string("in ") + (lo_closed ? "[" : "(") + format_number(lo) + ", " +
             format_number(hi) + (hi_closed ? "]" : ")");
    }
    if (has_lo) return (lo_closed ? ">= " : "> ") + format_number(lo);
    if (has_hi) return (hi_closed ? "<= " : "< ") + format_number(hi);
    return "finite";
  }
};

constexpr Interval any_finite{};
constexpr Interval positive{0.0, false, infinity, false};
constexpr Interval open_interval(double lo, double hi) { return {lo, false, hi, false}; }
constexpr Interval closed_interval(double lo, double hi) { return {lo, true, hi, true}; }
constexpr Interval left_open_interval(double lo, double hi) { return {lo, false, hi, true}; }

// ---- Reading one table -----------------------------------------------------------------------

/// One TOML table under validation, with the dotted key it sits at, so that every error names the
/// file and the full key ("tubes[1].segments[0].radius"). An absent table reads as empty: each of
/// its keys is then missing and takes its default, or is reported as a missing required key.
class Section {
 public:
  Section(std::string file, const toml::table* table, std::string key)
      : file_(std::move(file)), table_(table), key_(std::move(key)) {}

  const std::string& file() const { return file_; }
  std::string key_of(std::string_view name) const { return child_key(key_, name); }
  bool present() const { return table_ != nullptr; }
  bool empty() const { return table_ == nullptr || table_->empty(); }

  [[noreturn]] void fail(std::string_view name, const std::string& message) const {
    throw SceneError(file_, key_of(name), message);
  }
  [[noreturn]] void fail_here(const std::string& message) const {
    throw SceneError(file_, key_, message);
  }

  const toml::node* find(std::string_view name) const {
    return table_ == nullptr ? nullptr : table_->get(name);
  }

  std::vector<std::string> names() const {
    std::vector<std::string> out;
    if (table_ != nullptr) {
      for (const auto& entry : *table_) out.emplace_back(entry.first.str());
    }
    return out;
  }

  /// Rejects every key not in `allowed`: a misspelt optional key must not fall back silently to
  /// its default.
  void allow_only(std::initializer_list<std::string_view> allowed) const {
    for (const auto& name : names()) {
      if (std::find(allowed.begin(), allowed.end(), name) != allowed.end()) continue;
      std::vector<std::string> listed(allowed.begin(), allowed.end());
      fail(name, "unknown key; allowed here: " + quoted_list(listed));
    }
  }

  /// A float or an integer (TOML writes `length = 150` for a whole number) within `allowed`.
  double number(std::string_view name, const Interval& allowed,
                std::optional<double> fallback = std::nullopt) const {
    const toml::node* node = find(name);
    if (node == nullptr) {
      if (fallback) return *fallback;
      const std::string range = allowed.describe();
      fail(name,
           "missing required key; expected a number" + (range == "finite" ? "" : " " + range));
    }
    double x = 0.0;
    if (const auto* i = node->as_integer()) {
      x = static_cast<double>(i->get());
    } else if (const auto* f = node->as_floating_point()) {
      x = f->get();
    } else {
      fail(name, "expected a number, got " + type_name(*node));
    }
    if (!allowed.contains(x)) {
      fail(name, "must be " + allowed.describe() + " (got " + format_number(x) + ")");
    }
    return x;
  }

  /// An integer in [lo, hi]; a float is refused even when whole, as the type says a count.
  std::int64_t integer(std::string_view name, std::int64_t lo, std::int64_t hi,
                       std::int64_t fallback) const {
    const toml::node* node = find(name);
    if (node == nullptr) return fallback;
    const auto* i = node->as_integer();
    if (i == nullptr) fail(name, "expected an integer, got " + type_name(*node));
    const std::int64_t n = i->get();
    if (n < lo || n > hi) {
      fail(name, "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                     "] (got " + std::to_string(n) + ")");
    }
    return n;
  }

  std::string string(std::string_view name, std::optional<std::string> fallback = std::nullopt,
                     std::string_view what = "a string") const {
    const toml::node* node = find(name);
    if (node == nullptr) {
      if (fallback) return *fallback;
      fail(name, "missing required key; expected " + std::string(what));
    }
    const auto* s = node->as_string();
    if (s == nullptr) fail(name, "expected a string, got " + type_name(*node));
    return s->get();
  }

  /// A string from a fixed set of words.
  std::string choice(std::string_view name, const std::vector<std::string>& allowed,
                     std::optional<std::string> fallback = std::nullopt) const {
    const std::string word = string(name, fallback, "one of " + quoted_list(allowed));
    if (std::find(allowed.begin(), allowed.end(), word) == allowed.end()) {
      fail(name, "must be one of " + quoted_list(allowed) + " (got " + quote(word) + ")");
    }
    return word;
  }

  /// The array at `name`, or nullptr when absent.
  const toml::array* array(std::string_view name) const {
    const toml::node* node = find(name);
    if (node == nullptr) return nullptr;
    const auto* a = node->as_array();
    if (a == nullptr) fail(name, "expected an array, got " + type_name(*node));
    return a;
  }

  /// The sub-table at `name`; an absent one when the key is absent.
  Section table(std::string_view name) const {
    const toml::node* node = find(name);
    if (node == nullptr) return Section(file_, nullptr, key_of(name));
    const auto* t = node->as_table();
    if (t == nullptr) fail(name, "expected a table, got " + type_name(*node));
    return Section(file_, t, key_of(name));
  }

  /// The tables of the array at `name` ([[tubes]] or an array of inline tables); none when absent.
  std::vector<Section> tables(std::string_view name) const {
    std::vector<Section> out;
    const toml::array* a = array(name);
    if (a == nullptr) return out;
    for (std::size_t i = 0; i < a->size(); ++i) {
      const std::string key = element_key(key_of(name), i);
      const auto* t = (*a)[i].as_table();
      if (t == nullptr) throw SceneError(file_, key, "expected a table, got " + type_name((*a)[i]));
      out.emplace_back(file_, t, key);
    }
    return out;
  }

 private:
  std::string file_;
  const toml::table* table_;  ///< nullptr: the table is absent
  std::string key_;
};

// ---- The schema, table by table --------------------------------------------------------------

using MaterialMap = std::map<std::string, Material, std::less<>>;

/// A scene's or a tube's name: it becomes part of file names (results/<name>.h5, at most 255
/// bytes on common file systems) and of --set key paths.
constexpr std::size_t k_max_name = 100;

std::string read_name(const Section& s) {
  const std::string name = s.string("name", std::nullopt, "a string of [A-Za-z0-9_-]+");
  if (!is_bare_name(name) || name.size() > k_max_name) {
    const std::string shown = name.size() > 40 ? name.substr(0, 40) + "..." : name;
    s.fail("name", "must be a non-empty string of at most " + std::to_string(k_max_name) +
                       " characters of [A-Za-z0-9_-] (got " + quote(shown) + ", " +
                       std::to_string(name.size()) + " characters)");
  }
  return name;
}

void read_header(const Section& s, Scene& scene) {
  s.allow_only({"name", "description", "fidelity"});
  scene.name = read_name(s);
  scene.description = s.string("description", "");
  const std::string fidelity = s.choice("fidelity", {"kinematic", "rod", "shell"}, "kinematic");
  scene.fidelity = fidelity == "rod"     ? Fidelity::rod
                   : fidelity == "shell" ? Fidelity::shell
                                         : Fidelity::kinematic;
}

Material read_material(const Section& s, const std::string& name) {
  s.allow_only({"youngs_modulus", "poisson_ratio", "density"});
  Material m;
  m.name = name;
  // Ranges wide enough for any engineering solid (rubber to diamond, aerogel to osmium) and narrow
  // enough that stiffnesses and masses of a tube stay far from overflow and underflow.
  m.youngs_modulus = s.number("youngs_modulus", closed_interval(1e-3, 1e7));
  m.poisson_ratio = s.number("poisson_ratio", open_interval(-1.0, 0.5));
  m.density = s.number("density", closed_interval(1e-12, 1e-7));
  return m;
}

/// The built-in nitinol is always there, so that a scene of nitinol tubes needs no [materials];
/// a [materials.nitinol] table replaces it.
MaterialMap read_materials(const Section& top) {
  MaterialMap materials{{"nitinol", nitinol()}};
  const Section section = top.table("materials");
  if (!section.present()) return materials;
  if (section.empty()) {
    section.fail_here("must define at least one material ([materials.NAME]), or be left out");
  }
  for (const auto& name : section.names()) {
    materials[name] = read_material(section.table(name), name);
  }
  return materials;
}

Material lookup_material(const Section& s, const MaterialMap& materials) {
  std::vector<std::string> defined;
  for (const auto& entry : materials) defined.push_back(entry.first);
  const std::string name = s.string("material", std::nullopt, "one of " + quoted_list(defined));
  const auto found = materials.find(name);
  if (found == materials.end()) {
    s.fail("material", "unknown material " + quote(name) + "; defined: " + quoted_list(defined));
  }
  return found->second;
}

Segment read_segment(const Section& s, double outer_diameter) {
  s.allow_only({"kind", "length", "radius"});
  Segment seg;
  seg.kind = s.choice("kind", {"straight", "curved"}) == "curved" ? SegmentKind::curved
                                                                  : SegmentKind::straight;
  seg.length = s.number("length", closed_interval(1e-3, 1e4));
  if (seg.kind == SegmentKind::curved) {
    seg.radius = s.number("radius", left_open_interval(0.0, 1e7));
    // The inside of the bend, at radius - OD/2, must exist: a smaller radius folds the wall.
    if (!(seg.radius > outer_diameter / 2.0)) {
      s.fail("radius", "must be > outer_diameter/2 = " + format_number(outer_diameter / 2.0) +
                           " mm (the inside of the bend folds otherwise; got " +
                           format_number(seg.radius) + ")");
    }
    // A planar arc longer than its circle overlaps itself.
    if (seg.length / seg.radius > 2.0 * std::numbers::pi) {
      s.fail("length",
             "a curved segment may turn at most one full circle: length / radius must "
             "be <= 2 pi (got " +
                 format_number(seg.length) + " / " + format_number(seg.radius) + " = " +
                 format_number(seg.length / seg.radius) + ")");
    }
  } else if (s.find("radius") != nullptr) {
    s.fail("radius", "not allowed on a straight segment (only kind = \"curved\" has a radius)");
  }
  return seg;
}

std::vector<Segment> read_segments(const Section& tube, double outer_diameter) {
  const std::vector<Section> entries = tube.tables("segments");
  if (entries.empty()) {
    tube.fail("segments",
              "needs at least one segment, e.g. [ { kind = \"straight\", length = 10 } ]");
  }
  std::vector<Segment> segments;
  for (const auto& entry : entries) segments.push_back(read_segment(entry, outer_diameter));
  return segments;
}

/// The wall bound depends on the tube's own OD, so it has its own message. Thinner than OD/200 the
/// tube is a membrane no shell or rod of ctrfe's models resolves.
double read_wall(const Section& s, double outer_diameter) {
  const double thinnest = outer_diameter / 200.0;
  const std::string allowed = ">= outer_diameter/200 = " + format_number(thinnest) +
                              " and < outer_diameter/2 = " + format_number(outer_diameter / 2.0);
  if (s.find("wall") == nullptr) {
    s.fail("wall", "missing required key; expected a number " + allowed + " mm");
  }
  const double wall = s.number("wall", any_finite);
  if (!(wall >= thinnest && wall < outer_diameter / 2.0)) {
    s.fail("wall", "must be " + allowed + " mm (got " + format_number(wall) + ")");
  }
  return wall;
}

/// s = 0 is the front plate: a tube that ends behind it takes no part in the robot.
void check_tip_beyond_front_plate(const Section& s, const Tube& tube) {
  const double tip = tube.tip_position();
  if (!(tip > 0.0)) {
    s.fail("base_position", "the tube's tip, base_position + length = " + format_number(tip) +
                                " mm, must be > 0 (beyond the front plate at s = 0)");
  }
}

Tube read_tube(const Section& s, const MaterialMap& materials) {
  s.allow_only({"name", "outer_diameter", "wall", "material", "base_position", "base_rotation_deg",
                "segments"});
  Tube tube;
  tube.name = read_name(s);
  tube.outer_diameter = s.number("outer_diameter", closed_interval(0.01, 100.0));
  tube.wall = read_wall(s, tube.outer_diameter);
  tube.material = lookup_material(s, materials);
  tube.base_position = s.number("base_position", closed_interval(-10000.0, 10000.0), 0.0);
  tube.base_rotation = s.number("base_rotation_deg", closed_interval(-3600.0, 3600.0), 0.0) *
                       std::numbers::pi / 180.0;
  tube.segments = read_segments(s, tube.outer_diameter);
  check_tip_beyond_front_plate(s, tube);
  return tube;
}

void check_unique_name(const Section& s, const Tube& tube, const std::vector<Tube>& before) {
  for (std::size_t i = 0; i < before.size(); ++i) {
    if (before[i].name == tube.name) {
      s.fail("name", "duplicate tube name " + quote(tube.name) + " (tubes[" + std::to_string(i) +
                         "] has it); tube names must be unique");
    }
  }
}

void check_fits_inside(const Section& s, const Tube& tube, const Tube& outer) {
  if (tube.outer_diameter < outer.inner_diameter()) return;
  s.fail("outer_diameter",
         "tube " + quote(tube.name) + " (OD " + format_number(tube.outer_diameter) +
             " mm) does not fit inside tube " + quote(outer.name) + " (ID " +
             format_number(outer.inner_diameter()) + " mm); tubes are listed outermost first");
}

std::vector<Tube> read_tubes(const Section& top, const MaterialMap& materials) {
  const std::vector<Section> entries = top.tables("tubes");
  if (entries.empty()) {
    top.fail("tubes", "needs at least one tube ([[tubes]] tables, outermost first)");
  }
  std::vector<Tube> tubes;
  for (const auto& entry : entries) {
    Tube tube = read_tube(entry, materials);
    check_unique_name(entry, tube, tubes);
    if (!tubes.empty()) check_fits_inside(entry, tube, tubes.back());
    tubes.push_back(std::move(tube));
  }
  return tubes;
}

/// Only the innermost tube has an obvious default; with several tubes the choice is written out.
std::size_t select_actuated_tube(const Section& s, const std::vector<Tube>& tubes) {
  std::vector<std::string> names;
  for (const auto& tube : tubes) names.push_back(tube.name);
  if (s.find("tube") == nullptr) {
    if (tubes.size() > 1) {
      s.fail("tube", "missing required key (the scene has several tubes); expected one of " +
                         quoted_list(names));
    }
    return tubes.size() - 1;
  }
  const std::string name = s.string("tube");
  const auto found = std::find(names.begin(), names.end(), name);
  if (found == names.end()) {
    s.fail("tube", "unknown tube " + quote(name) + "; tubes: " + quoted_list(names));
  }
  return static_cast<std::size_t>(found - names.begin());
}

void read_sweep_range(const Section& s, ActuationSweep& sweep) {
  const ActuationSweep defaults;
  sweep.from_deg = s.number("from_deg", closed_interval(-3600.0, 3600.0), defaults.from_deg);
  sweep.to_deg = s.number("to_deg", closed_interval(-3600.0, 3600.0), defaults.to_deg);
  const double span = sweep.to_deg - sweep.from_deg;
  if (!(span > 0.0)) {
    s.fail("to_deg", "must be > from_deg = " + format_number(sweep.from_deg) + " (got " +
                         format_number(sweep.to_deg) + ")");
  }
  if (span > 3600.0) {
    s.fail("to_deg", "to_deg - from_deg must be <= 3600 (got " + format_number(span) + ")");
  }
  // Checked even when defaulted: a short sweep needs a smaller step than the default.
  sweep.step_deg = s.number("step_deg", positive, defaults.step_deg);
  if (sweep.step_deg > span) {
    s.fail("step_deg", "must be > 0 and <= to_deg - from_deg = " + format_number(span) + " (got " +
                           format_number(sweep.step_deg) + ")");
  }
}

void read_directions(const Section& s, ActuationSweep& sweep) {
  const toml::array* directions = s.array("directions");
  if (directions == nullptr) return;  // the defaults: both
  if (directions->empty()) s.fail("directions", "must list at least one of \"cw\", \"ccw\"");
  sweep.cw = false;
  sweep.ccw = false;
  for (std::size_t i = 0; i < directions->size(); ++i) {
    const std::string key = element_key(s.key_of("directions"), i);
    const auto* word = (*directions)[i].as_string();
    if (word == nullptr) {
      throw SceneError(s.file(), key, "expected a string, got " + type_name((*directions)[i]));
    }
    if (word->get() != "cw" && word->get() != "ccw") {
      throw SceneError(s.file(), key, "must be \"cw\" or \"ccw\" (got " + quote(word->get()) + ")");
    }
    bool& flag = word->get() == "cw" ? sweep.cw : sweep.ccw;
    if (flag) throw SceneError(s.file(), key, "duplicate direction " + quote(word->get()));
    flag = true;
  }
}

ActuationSweep read_actuation(const Section& s, const std::vector<Tube>& tubes) {
  s.allow_only({"tube", "from_deg", "to_deg", "step_deg", "directions"});
  ActuationSweep sweep;
  sweep.tube_index = select_actuated_tube(s, tubes);
  sweep.tube = tubes[sweep.tube_index].name;
  read_sweep_range(s, sweep);
  read_directions(s, sweep);
  return sweep;
}

KinematicOptions read_kinematic(const Section& s) {
  s.allow_only({"motor_relation", "max_phase_step", "newton_tolerance", "max_newton_iterations",
                "backbone_points"});
  KinematicOptions options;  // its member initialisers are the documented defaults
  options.motor_relation = s.choice("motor_relation", {"derived", "paper"}, "derived") == "paper"
                               ? MotorRelation::paper
                               : MotorRelation::derived;
  // Below 1e-3 rad the RK4 error (~h^4) is at round-off and the run only gets slower (1e-4 takes
  // ten times 1e-3's time for robot C): the lower end bounds the work.
  options.max_phase_step =
      s.number("max_phase_step", closed_interval(1e-3, 0.5), options.max_phase_step);
  options.newton_tolerance =
      s.number("newton_tolerance", closed_interval(1e-15, 1e-3), options.newton_tolerance);
  options.max_newton_iterations =
      static_cast<int>(s.integer("max_newton_iterations", 1, 1000, options.max_newton_iterations));
  options.backbone_points =
      static_cast<int>(s.integer("backbone_points", 2, 100000, options.backbone_points));
  return options;
}

ShellOptions read_shell(const Section& s) {
  s.allow_only({"mesh", "element", "n_circ", "element_length", "rate_deg_per_s", "mass", "scheme",
                "gamma", "rho_infinity", "hht_alpha", "rayleigh_alpha", "rayleigh_beta",
                "linear_solver", "newton_tolerance", "increment_tolerance", "krylov_tolerance",
                "max_newton_iterations", "max_cuts", "backbone_every_deg"});
  ShellOptions o;  // its member initialisers are the documented defaults
  o.mesh = s.choice("mesh", {"custom", "coarse", "medium", "paper"}, o.mesh);
  // A preset sets the three mesh keys' defaults; a key the scene gives overrides it.
  if (const ShellMeshPreset* p = find_shell_mesh_preset(o.mesh)) {
    o.element = p->element;
    o.n_circ = p->n_circ;
    o.element_length = p->element_length;
  }
  o.element = s.choice("element", {"mitc4", "mitc6"}, o.element);
  o.n_circ = static_cast<int>(s.integer("n_circ", 4, 512, o.n_circ));
  o.element_length = s.number("element_length", left_open_interval(0.0, 1000.0), o.element_length);
  o.rate_deg_per_s = s.number("rate_deg_per_s", left_open_interval(0.0, 1e6), o.rate_deg_per_s);
  o.mass = s.choice("mass", {"lumped", "consistent"}, o.mass);
  o.scheme = s.choice(
      "scheme", {"bathe", "rho-bathe", "trapezoidal", "hht", "generalized-alpha", "backward-euler"},
      o.scheme);
  o.gamma = s.number("gamma", open_interval(0.0, 1.0), o.gamma);
  if (s.find("rho_infinity") != nullptr)
    o.rho_infinity = s.number("rho_infinity", closed_interval(0.0, 1.0));
  o.hht_alpha = s.number("hht_alpha", closed_interval(-1.0 / 3.0, 0.0), o.hht_alpha);
  o.rayleigh_alpha = s.number("rayleigh_alpha", closed_interval(0.0, 1e6), o.rayleigh_alpha);
  o.rayleigh_beta = s.number("rayleigh_beta", closed_interval(0.0, 1.0), o.rayleigh_beta);
  o.linear_solver =
      s.choice("linear_solver", {"direct", "cg_block_jacobi", "cg_two_level"}, o.linear_solver);
  o.newton_tolerance =
      s.number("newton_tolerance", closed_interval(1e-14, 1e-2), o.newton_tolerance);
  o.increment_tolerance =
      s.number("increment_tolerance", closed_interval(1e-14, 1e-2), o.increment_tolerance);
  o.krylov_tolerance =
      s.number("krylov_tolerance", closed_interval(1e-14, 1e-2), o.krylov_tolerance);
  o.max_newton_iterations =
      static_cast<int>(s.integer("max_newton_iterations", 1, 1000, o.max_newton_iterations));
  o.max_cuts = static_cast<int>(s.integer("max_cuts", 0, 30, o.max_cuts));
  o.backbone_every_deg =
      s.number("backbone_every_deg", left_open_interval(0.0, 3600.0), o.backbone_every_deg);
  return o;
}

ContactOptions read_contact(const Section& s) {
  s.allow_only(
      {"damping_normal", "damping_tangential", "friction", "friction_velocity", "barrier"});
  ContactOptions o;
  o.damping_normal = s.number("damping_normal", closed_interval(0.0, 1e6), o.damping_normal);
  o.damping_tangential =
      s.number("damping_tangential", closed_interval(0.0, 1e6), o.damping_tangential);
  o.friction = s.number("friction", closed_interval(0.0, 10.0), o.friction);
  o.friction_velocity =
      s.number("friction_velocity", left_open_interval(0.0, 1e6), o.friction_velocity);
  o.barrier = s.number("barrier", closed_interval(1e-9, 1.0), o.barrier);
  return o;
}

/// A scene's output path is relative and stays inside the working directory (docs/scenes.md,
/// [output]; the rule is io/safe_output.hpp's). What lies on disk at the path is checked when a
/// run starts.
void check_scene_path(const Section& s, std::string_view key, const std::string& path) {
  if (const std::string why = scene_path_problem(path); !why.empty())
    s.fail(key, why + " (got " + quote(path) + ")");
}

RunLimits read_limits(const Section& s) {
  s.allow_only({"max_states", "max_memory_mb", "max_output_mb"});
  RunLimits l;  // its member initialisers are the documented defaults
  l.max_states = double(s.integer("max_states", 1, 1'000'000'000, std::int64_t(l.max_states)));
  l.max_memory_mb = s.number("max_memory_mb", closed_interval(1.0, 1e7), l.max_memory_mb);
  l.max_output_mb = s.number("max_output_mb", closed_interval(1.0, 1e7), l.max_output_mb);
  return l;
}

/// Refuses a scene whose run would exceed its limits, naming the key that drives the estimate.
void check_limits(const Section& top, const Scene& scene) {
  const RunEstimate e = estimate_run(scene);
  const RunLimits& l = scene.limits;
  const bool shell = scene.fidelity == Fidelity::shell;
  constexpr double mib = 1024.0 * 1024.0;
  if (e.states > l.max_states) {
    top.fail("actuation.step_deg",
             "the sweep gives ~" + format_number(e.states) + " " +
                 (shell ? "time steps" : "states") + ", more than limits.max_states = " +
                 format_number(l.max_states) + "; use a larger step_deg (>= " +
                 format_number(scene.actuation.step_deg * e.states / l.max_states) +
                 ") or raise limits.max_states");
  }
  const std::string drivers =
      shell ? "shell.n_circ and shell.element_length (" + format_number(e.nodes) + " nodes)"
            : "actuation.step_deg and kinematic.backbone_points";
  const std::string key = shell ? "shell.element_length" : "actuation.step_deg";
  if (e.memory_bytes / mib > l.max_memory_mb) {
    top.fail(key, "the run needs ~" + format_number(std::round(e.memory_bytes / mib)) +
                      " MiB of memory, more than limits.max_memory_mb = " +
                      format_number(l.max_memory_mb) + "; coarsen " + drivers +
                      " or raise limits.max_memory_mb");
  }
  if (e.output_bytes / mib > l.max_output_mb) {
    top.fail(key, "the results would take ~" + format_number(std::round(e.output_bytes / mib)) +
                      " MiB, more than limits.max_output_mb = " + format_number(l.max_output_mb) +
                      "; coarsen " + drivers + " or raise limits.max_output_mb");
  }
}

/// Nested tubes at the shell fidelity: the mesh must resolve each clearance (the bore's faceting
/// sag at most kSagPerClearance of it; core/model/shell_mesh_plan.hpp).
void check_shell_mesh(const Section& top, const Scene& scene) {
  if (scene.fidelity != Fidelity::shell || scene.tubes.size() < 2) return;
  const ShellOptions& o = scene.shell;
  const ShellMeshPlan plan = plan_shell_mesh(scene);
  for (std::size_t k = 0; k < plan.interfaces.size(); ++k) {
    const TubeInterface& i = plan.interfaces[k];
    if (i.bore_sag <= kSagPerClearance * i.clearance) continue;
    const double rho = 0.5 * scene.tubes[k].inner_diameter();
    std::ostringstream m;
    m << "the bore of tube " << quote(i.outer) << " meshed " << o.n_circ << " around with "
      << o.element << " lies up to " << format_number(i.bore_sag)
      << " mm inside its circle, more than " << format_number(kSagPerClearance) << " of the "
      << format_number(i.clearance) << " mm clearance to tube " << quote(i.inner)
      << " (the contact would not see the gap); use n_circ >= "
      << resolving_n_circ(o.element, rho, i.clearance) << " with " << o.element
      << ", n_circ >= " << resolving_n_circ("mitc6", rho, i.clearance)
      << " with element = \"mitc6\", or a preset (shell.mesh = \"coarse\", \"medium\" or "
         "\"paper\")";
    top.fail("shell.n_circ", m.str());
  }
}

OutputOptions read_output(const Section& s, const std::string& scene_name) {
  s.allow_only({"file", "plot"});
  OutputOptions output;
  output.file = s.string("file", "results/" + scene_name + ".h5");
  check_scene_path(s, "file", output.file);
  const std::string plot_default =
      std::filesystem::path(output.file).replace_extension(".png").string();
  output.plot = s.string("plot", plot_default);
  check_scene_path(s, "plot", output.plot);
  return output;
}

Scene validate(const toml::table& root, const std::string& source) {
  const Section top(source, &root, "");
  top.allow_only(
      {"scene", "materials", "tubes", "actuation", "kinematic", "shell", "contact", "limits",
       "output"});
  Scene scene;
  scene.source = source;
  read_header(top.table("scene"), scene);
  const MaterialMap materials = read_materials(top);
  scene.tubes = read_tubes(top, materials);
  scene.actuation = read_actuation(top.table("actuation"), scene.tubes);
  scene.kinematic = read_kinematic(top.table("kinematic"));
  scene.shell = read_shell(top.table("shell"));
  scene.contact = read_contact(top.table("contact"));
  scene.limits = read_limits(top.table("limits"));
  scene.output = read_output(top.table("output"), scene.name);
  check_shell_mesh(top, scene);
  check_limits(top, scene);
  return scene;
}

// ---- Overrides -------------------------------------------------------------------------------

/// One step of an override's key path: a key of a table (which, applied to an array of named
/// tables, picks the entry with that name), or an index into an array.
struct PathStep {
  std::string name;
  std::optional<std::size_t> index;

  std::string text() const {
    if (!index) return name;
    // Appended piecewise: GCC 12's -Wrestrict misfires on `"[" + std::string` when inlined.
    std::string t(1, '[');
    t += std::to_string(*index);
    t += ']';
    return t;
  }
};

[[noreturn]] void fail_path(const std::string& key, const std::string& message) {
  throw SceneError(override_source, key, message);
}

/// One dotted part of a key path, "segments[1]": its name, then any "[n]" indices.
void append_path_part(const std::string& part, const std::string& key,
                      std::vector<PathStep>& steps) {
  const std::string expected =
      "malformed key path; expected dotted names of [A-Za-z0-9_-] with optional [index], e.g. "
      "tubes[1].segments[0].radius";
  const std::size_t bracket = part.find('[');
  const std::string name = part.substr(0, bracket);
  if (!is_bare_name(name)) fail_path(key, expected);
  steps.push_back({name, std::nullopt});
  for (std::size_t at = bracket; at != std::string::npos && at < part.size();) {
    const std::size_t close = part.find(']', at);
    const std::string digits =
        close == std::string::npos ? "" : part.substr(at + 1, close - at - 1);
    // At most 9 digits, so that stoul cannot overflow.
    const bool is_index =
        part[at] == '[' && !digits.empty() && digits.size() <= 9 &&
        std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; });
    if (!is_index) fail_path(key, expected);
    steps.push_back({"", static_cast<std::size_t>(std::stoul(digits))});
    at = close + 1;
  }
}

/// "tubes.inner.segments[1].radius" -> tubes, inner, segments, [1], radius.
std::vector<PathStep> split_key_path(const std::string& key) {
  std::vector<PathStep> steps;
  std::size_t start = 0;
  while (true) {
    const std::size_t dot = key.find('.', start);
    append_path_part(key.substr(start, dot == std::string::npos ? dot : dot - start), key, steps);
    if (dot == std::string::npos) return steps;
    start = dot + 1;
  }
}

/// Where a path step lands: a key of a table (which may be absent) or an element of an array.
struct Slot {
  toml::table* table = nullptr;  ///< set: the step is `key` of this table
  std::string key;
  toml::array* array = nullptr;  ///< set: the step is element `index` of this array
  std::size_t index = 0;

  toml::node* get() const { return table != nullptr ? table->get(key) : &(*array)[index]; }

  void put(toml::node&& value) const {
    if (table != nullptr) {
      table->insert_or_assign(key, std::move(value));
    } else {
      array->replace(array->cbegin() + static_cast<std::ptrdiff_t>(index), std::move(value));
    }
  }
};

Slot element_by_name(toml::array& array, const std::string& name, const std::string& where,
                     const std::string& key) {
  std::vector<std::string> names;
  for (std::size_t i = 0; i < array.size(); ++i) {
    const auto* entry = array[i].as_table();
    const auto* entry_name = entry == nullptr ? nullptr : entry->get_as<std::string>("name");
    if (entry_name == nullptr) continue;
    if (entry_name->get() == name) return Slot{nullptr, "", &array, i};
    names.push_back(entry_name->get());
  }
  fail_path(key, "no entry of `" + where + "` has name = " + quote(name) +
                     " (names: " + quoted_list(names) + ")");
}

/// The slot a path step names below `parent`: a table's key (absent keys too, so the caller may
/// create them), an array's element by index or by its `name` key. Throws where the path cannot
/// go on. `where` is the path up to `parent`, for messages.
Slot locate(toml::node& parent, const PathStep& step, const std::string& where,
            const std::string& key) {
  if (auto* table = parent.as_table()) {
    if (step.index) fail_path(key, "`" + where + "` is a table, not an array; it has no index");
    return Slot{table, step.name, nullptr, 0};
  }
  if (auto* array = parent.as_array()) {
    if (!step.index) return element_by_name(*array, step.name, where, key);
    if (*step.index >= array->size()) {
      fail_path(key, "index " + std::to_string(*step.index) + " is out of range: `" + where +
                         "` has " + std::to_string(array->size()) + " entries");
    }
    return Slot{nullptr, "", array, *step.index};
  }
  fail_path(key, "`" + where + "` is a " + type_name(parent) + ", which has no keys or entries");
}

/// The override's value as a TOML value; text that is not one is a bare string, so that
/// `--set kinematic.motor_relation=paper` needs no shell-quoted TOML quotes.
toml::table parse_override_value(const std::string& text) {
  try {
    toml::table holder = toml::parse("v = " + text, std::string_view(override_source));
    if (holder.size() == 1 && holder.contains("v")) return holder;
  } catch (const toml::parse_error&) {
    // not a TOML value: taken as a string below
  }
  toml::table holder;
  holder.insert("v", text);
  return holder;
}

void apply_override(toml::table& root, const Override& override_) {
  const std::vector<PathStep> steps = split_key_path(override_.key);
  toml::node* node = &root;
  std::string where;
  for (std::size_t i = 0; i + 1 < steps.size(); ++i) {
    const Slot slot = locate(*node, steps[i], where, override_.key);
    // Appended piecewise: GCC 12's -Wrestrict misfires on `const char* + std::string` here.
    if (!steps[i].index && !where.empty()) where += '.';
    where += steps[i].text();
    node = slot.get();
    if (node != nullptr) continue;
    // A missing table on the way is created: `--set kinematic.motor_relation=paper` must work
    // without a [kinematic] in the file. A missing array cannot be, its index would be invalid.
    if (steps[i + 1].index) {
      fail_path(override_.key, "index out of range: `" + where + "` is absent");
    }
    slot.put(toml::table{});
    node = slot.get();
  }
  toml::table holder = parse_override_value(override_.value);
  locate(*node, steps.back(), where, override_.key).put(std::move(*holder.get("v")));
}

std::string trim(std::string_view text) {
  const auto space = [](char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; };
  const auto first = std::find_if_not(text.begin(), text.end(), space);
  const auto last = std::find_if_not(text.rbegin(), text.rend(), space).base();
  return first < last ? std::string(first, last) : std::string();
}

}  // namespace

Override parse_override(const std::string& text) {
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos) throw SceneError(override_source, text, "expected key=value");
  Override result{trim(std::string_view(text).substr(0, eq)), trim(text.substr(eq + 1))};
  if (result.key.empty()) throw SceneError(override_source, text, "expected key=value");
  return result;
}

toml::table parse_scene_table(const std::string& text, const std::string& source,
                              const std::vector<Override>& overrides) {
  toml::table root;
  try {
    root = toml::parse(text, std::string_view(source));
  } catch (const toml::parse_error& e) {
    const auto& begin = e.source().begin;
    throw SceneError(source, "",
                     std::to_string(begin.line) + ":" + std::to_string(begin.column) +
                         ": TOML syntax error: " + std::string(e.description()));
  }
  for (const auto& override_ : overrides) apply_override(root, override_);
  return root;
}

std::string read_scene_file(const std::string& path) {
  try {
    return read_regular_file(path, k_max_scene_bytes);
  } catch (const InputFileError& e) {
    // The path is the file part of the SceneError; the rest of the message says why.
    const std::string why = std::string(e.what()).substr(path.size() + 2);
    throw SceneError(path, "", "cannot read scene file: " + why);
  }
}

Scene parse_scene(const std::string& text, const std::string& source,
                  const std::vector<Override>& overrides) {
  const toml::table root = parse_scene_table(text, source, overrides);
  Scene scene = validate(root, source);
  std::ostringstream resolved;
  resolved << root;
  scene.resolved_text = resolved.str();
  return scene;
}

Scene load_scene(const std::string& path, const std::vector<Override>& overrides) {
  return parse_scene(read_scene_file(path), path, overrides);
}

}  // namespace ctrfe
