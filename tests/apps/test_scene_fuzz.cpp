// SPDX-License-Identifier: MIT
// A seeded scene-file fuzzer for `ctrfe run`. Each case takes one of the shipped robot and tube
// scenes, changes its values and its structure — numbers pushed to extremes, keys dropped, added
// or duplicated, tables moved, types swapped, strings and arrays replaced, lines duplicated or cut
// — and runs it. Whatever the scene, the run must end in one of the documented ways
// (apps/exit_status.hpp): 0 with a complete, NaN-free result; 1 with a diagnosis; 2 a clean
// refusal; 3 an I/O failure; never a crash, a hang, a partial file or a lock left behind, and
// with --json always one JSON object as the last line.
//
// Work is bounded the way a batch would bound it: kinematic cases with limits.max_states = 5000,
// shell cases with limits.max_memory_mb = 64 and --stop-after 2, so that a legitimately long run
// is refused by its estimate rather than taken for a hang; a hang is a case past k_hang (far past
// any estimate such a run can have).
//
// CTRFE_FUZZ_CASES (default 520) and CTRFE_FUZZ_SEED (default 20261221) change the run; a failing
// case's scene is kept under the test's folder and its seed and index are printed.

#include <gtest/gtest.h>
#include <toml++/toml.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core/model/run_result.hpp"
#include "io/results_writer.hpp"
#include "tests/apps/cli_support.hpp"

namespace {

using namespace cli_test;
using namespace std::chrono_literals;

constexpr auto k_hang = 300s;

long env_or(const char* name, long fallback) {
  const char* v = std::getenv(name);
  return v ? std::atol(v) : fallback;
}

/// A random walk to one node of the table: its parent and the key (or index) it sits at.
struct Site {
  toml::table* table = nullptr;  ///< the node is table->at(key)
  std::string key;
  toml::array* array = nullptr;  ///< or array->at(index)
  std::size_t index = 0;

  toml::node* node() const {
    if (table) return table->get(key);
    return array && index < array->size() ? array->get(index) : nullptr;
  }
  void replace(toml::node&& value) const {
    if (table) {
      table->insert_or_assign(key, std::move(value));
    } else if (array && index < array->size()) {
      array->replace(array->cbegin() + std::ptrdiff_t(index), std::move(value));
    }
  }
  void remove() const {
    if (table) {
      table->erase(key);
    } else if (array && index < array->size()) {
      array->erase(array->cbegin() + std::ptrdiff_t(index));
    }
  }
};

class Mutator {
 public:
  explicit Mutator(std::uint64_t seed) : rng_(seed) {}

  std::size_t below(std::size_t n) { return n == 0 ? 0 : std::size_t(rng_() % n); }
  bool chance(double p) { return std::uniform_real_distribution<double>(0, 1)(rng_) < p; }

  /// Every node of the tree with where it sits, depth first.
  void collect(toml::table& t, std::vector<Site>& out) {
    for (auto& [k, v] : t) {
      out.push_back({&t, std::string(k.str()), nullptr, 0});
      if (auto* sub = v.as_table()) collect(*sub, out);
      if (auto* arr = v.as_array()) collect(*arr, out);
    }
  }
  void collect(toml::array& a, std::vector<Site>& out) {
    for (std::size_t i = 0; i < a.size(); ++i) {
      out.push_back({nullptr, "", &a, i});
      if (auto* sub = a.get(i)->as_table()) collect(*sub, out);
      if (auto* arr = a.get(i)->as_array()) collect(*arr, out);
    }
  }
  std::vector<toml::table*> tables(toml::table& root) {
    std::vector<toml::table*> out{&root};
    std::vector<Site> sites;
    collect(root, sites);
    for (const Site& s : sites)
      if (auto* t = s.node() ? s.node()->as_table() : nullptr) out.push_back(t);
    return out;
  }

  double extreme(double x) {
    const double picks[] = {0.0,
                            -0.0,
                            -1.0,
                            1.0,
                            1e308,
                            -1e308,
                            1e-300,
                            5e-324,
                            std::numeric_limits<double>::quiet_NaN(),
                            std::numeric_limits<double>::infinity(),
                            -std::numeric_limits<double>::infinity(),
                            9007199254740993.0,
                            1e9,
                            0.5,
                            x * 1e6,
                            x * 1e-6,
                            -x,
                            x * (1.0 + 1e-12),
                            x * 10.0,
                            x * 0.1};
    return picks[below(std::size(picks))];
  }
  std::int64_t extreme(std::int64_t n) {
    const std::int64_t picks[] = {0,
                                  -1,
                                  1,
                                  2,
                                  std::numeric_limits<std::int64_t>::max(),
                                  std::numeric_limits<std::int64_t>::min(),
                                  1000000000,
                                  n * 1000,
                                  -n,
                                  n + 1};
    return picks[below(std::size(picks))];
  }

  /// A value of some TOML type, as a one-key table holding it at "v" (the node is moved out).
  toml::table any_value() {
    const char* picks[] = {"\"x\"",     "3",          "2.5", "true",         "[1, 2]",
                           "{ a = 1 }", "2026-12-21", "[]",  "[[1], \"a\"]", "-inf"};
    return toml::parse(std::string("v = ") + picks[below(std::size(picks))]);
  }

  std::string any_string() {
    const char* picks[] = {"",       "../../etc/x.h5", "/etc/passwd", "cw",    "ccw",
                           "inner",  "outer",          "nitinol",     "mitc6", "direct",
                           "curved", "straight",       "shell",       "rod",   "paper",
                           "a b/c",  "results/x.h5",   "con",         "\t\x01"};
    if (chance(0.05)) return std::string(100000, 'z');
    return picks[below(std::size(picks))];
  }

  /// One structural or value mutation of the tree; the name says which, for failure reports.
  std::string mutate(toml::table& root) {
    std::vector<Site> sites;
    collect(root, sites);
    if (sites.empty()) return "empty";
    const Site site = sites[below(sites.size())];
    toml::node* node = site.node();
    switch (below(10)) {
      case 8:
      case 9:  // a number moved within a factor of 2: a plausible scene that runs, deep paths
        for (int tries = 0; tries < 20; ++tries) {
          const Site s = sites[below(sites.size())];
          toml::node* n = s.node();
          const double factor = std::uniform_real_distribution<double>(0.5, 2.0)(rng_);
          if (auto* f = n ? n->as_floating_point() : nullptr) {
            s.replace(toml::value<double>(f->get() * factor));
            return "scale";
          }
          if (auto* i = n ? n->as_integer() : nullptr) {
            s.replace(
                toml::value<std::int64_t>(std::int64_t(std::llround(double(i->get()) * factor))));
            return "scale";
          }
        }
        return "none";
      case 0:
      case 1:  // a number to an extreme (the most common change: values, not only syntax)
        for (int tries = 0; tries < 20; ++tries) {
          const Site s = sites[below(sites.size())];
          toml::node* n = s.node();
          if (auto* f = n ? n->as_floating_point() : nullptr) {
            s.replace(toml::value<double>(extreme(f->get())));
            return "number";
          }
          if (auto* i = n ? n->as_integer() : nullptr) {
            if (chance(0.5)) {
              s.replace(toml::value<std::int64_t>(extreme(i->get())));
            } else {
              s.replace(toml::value<double>(extreme(double(i->get()))));
            }
            return "number";
          }
        }
        return "none";
      case 2:  // a key or entry dropped
        site.remove();
        return "drop";
      case 3: {  // a type swapped
        toml::table holder = any_value();
        site.replace(std::move(*holder.get("v")));
        return "type";
      }
      case 4: {  // a table or array moved under another table
        if (!node || !(node->is_table() || node->is_array())) return "none";
        std::unique_ptr<toml::node> moved;
        if (node->is_table()) moved = std::make_unique<toml::table>(*node->as_table());
        if (node->is_array()) moved = std::make_unique<toml::array>(*node->as_array());
        site.remove();
        std::vector<toml::table*> ts = tables(root);
        toml::table* to = ts[below(ts.size())];
        to->insert_or_assign(site.table ? site.key : std::string("moved"), std::move(*moved));
        return "move";
      }
      case 5: {  // an unknown key added to some table
        std::vector<toml::table*> ts = tables(root);
        toml::table holder = any_value();
        ts[below(ts.size())]->insert_or_assign("fuzz_key", std::move(*holder.get("v")));
        return "add";
      }
      case 6:  // a string replaced
        if (node && node->is_string()) {
          site.replace(toml::value<std::string>(any_string()));
          return "string";
        }
        if (site.table) site.table->insert_or_assign(site.key, any_string());
        return "string";
      default: {  // an array emptied, or one of its entries repeated
        for (int tries = 0; tries < 20; ++tries) {
          const Site s = sites[below(sites.size())];
          auto* a = s.node() ? s.node()->as_array() : nullptr;
          if (!a) continue;
          if (a->empty() || chance(0.3)) {
            a->clear();
          } else {
            const std::size_t i = below(a->size());
            toml::array copy = *a;
            copy.push_back(*a->get(i));
            s.replace(std::move(copy));
          }
          return "array";
        }
        return "none";
      }
    }
  }

  /// Text-level changes the tree cannot express: a key duplicated (a repeated line), a line
  /// dropped, the file cut short.
  std::string mutate_text(std::string& text) {
    std::vector<std::string> lines;
    std::istringstream in(text);
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    if (lines.empty()) return "none";
    const std::size_t i = below(lines.size());
    switch (below(3)) {
      case 0:
        lines.insert(lines.begin() + std::ptrdiff_t(i), lines[i]);
        break;
      case 1:
        lines.erase(lines.begin() + std::ptrdiff_t(i));
        break;
      default:
        text = text.substr(0, below(text.size()));
        return "cut";
    }
    text.clear();
    for (const auto& l : lines) text += l + "\n";
    return "line";
  }

 private:
  std::mt19937_64 rng_;
};

TEST(SceneFuzz, EveryMutatedSceneEndsInADocumentedWay) {
  const long cases = env_or("CTRFE_FUZZ_CASES", 520);
  const auto seed = std::uint64_t(env_or("CTRFE_FUZZ_SEED", 20261221));
  const fs::path dir = fs::temp_directory_path() / "ctrfe_scene_fuzz";
  fs::remove_all(dir);
  fs::create_directories(dir);
  Mutator m(seed);

  struct Base {
    std::string name;
    bool shell;
  };
  const std::vector<Base> bases{
      {"robot_a", false}, {"robot_b", false}, {"robot_c", false}, {"tube_turn", true}};
  std::map<int, int> by_status;
  std::map<std::string, int> by_kind;
  int failures = 0;
  for (long k = 0; k < cases && failures < 5; ++k) {
    const Base& base = bases[m.below(bases.size())];
    toml::table root = toml::parse_file(scene(base.name));
    if (base.shell) {
      // The small mesh of the CLI tests, so that a case runs its two steps in seconds.
      root.insert_or_assign("shell", toml::table{{"n_circ", 8}, {"element_length", 10.0}});
    }
    std::string what;
    const std::size_t mutations = 1 + m.below(3);
    for (std::size_t i = 0; i < mutations; ++i) what += m.mutate(root) + " ";
    std::ostringstream text;
    text << root << "\n";
    std::string scene_text = text.str();
    if (m.chance(0.15)) what += m.mutate_text(scene_text);

    const fs::path file = dir / ("case_" + std::to_string(k) + ".toml");
    std::ofstream(file, std::ios::binary) << scene_text;
    const fs::path out = dir / ("out_" + std::to_string(k) + ".h5");
    std::vector<std::string> args{"run",        file.string(), "--out",
                                  out.string(), "--no-plot",   "--json"};
    if (base.shell) {
      for (const char* a : {"--stop-after", "2", "--set", "limits.max_memory_mb=64"})
        args.push_back(a);
    } else {
      for (const char* a : {"--set", "limits.max_states=5000"}) args.push_back(a);
    }
    const fs::path log = dir / ("log_" + std::to_string(k));
    const fs::path errors = dir / ("errors_" + std::to_string(k));
    const Child c = spawn_ctrfe(args, log, errors);
    const int status = wait_for(c, k_hang);
    const std::string output = read_file(log);
    const std::string json = last_line(output);  // of standard output alone
    ++by_status[status];

    std::vector<std::string> problems;
    if (status < 0)
      problems.push_back("hang (no exit within " + std::to_string(k_hang.count()) + " s)");
    if (status > 3) problems.push_back("exit status " + std::to_string(status) + " (a crash?)");
    if (json.empty() || json.front() != '{' || json.back() != '}')
      problems.push_back("the last line is not one JSON object");
    const fs::path checkpoint = dir / ("out_" + std::to_string(k) + ".checkpoint.h5");
    if (status == 0) {
      const bool stopped = output.find("stopped after") != std::string::npos;
      const fs::path written = stopped ? checkpoint : out;
      if (!fs::exists(written)) {
        problems.push_back("exit 0 without " + written.string());
      } else {
        try {
          const ctrfe::RunResult r = ctrfe::read_results(written.string());
          if (const auto where = ctrfe::first_non_finite(r))
            problems.push_back("a NaN in a successful result at " + *where);
        } catch (const std::exception& e) {
          problems.push_back(std::string("unreadable result: ") + e.what());
        }
      }
    } else if (status >= 1 && status <= 3) {
      if (json.find("\"error\":") == std::string::npos ||
          json.find("\"exit\":" + std::to_string(status)) == std::string::npos)
        problems.push_back("no error object with its exit status");
      if (fs::exists(out)) problems.push_back("a failed run left its results file");
      const auto kind = json.find("\"kind\":\"");
      if (kind != std::string::npos)
        ++by_kind[json.substr(kind + 8, json.find('"', kind + 8) - kind - 8)];
    }
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string name = e.path().filename().string();
      if (name.find(".partial") != std::string::npos || name.find(".lock") != std::string::npos)
        problems.push_back("left " + name);
    }
    if (!problems.empty()) {
      ++failures;
      std::string all;
      for (const auto& p : problems) all += "\n  - " + p;
      ADD_FAILURE() << "case " << k << " (seed " << seed << ", base " << base.name
                    << ", mutations: " << what << "): " << all << "\nscene kept at " << file
                    << "\noutput:\n"
                    << output.substr(0, 3000) << "\nstderr:\n"
                    << read_file(errors).substr(0, 3000);
      continue;
    }
    for (const fs::path& p :
         {file, out, checkpoint, log, errors, fs::path(out).replace_extension(".xdmf")})
      fs::remove(p);
  }
  std::string summary;
  for (const auto& [s, n] : by_status)
    summary += " exit " + std::to_string(s) + ": " + std::to_string(n) + ";";
  for (const auto& [kind, n] : by_kind) summary += " " + kind + ": " + std::to_string(n) + ";";
  std::printf("scene fuzz: %ld cases, seed %llu:%s\n", cases, static_cast<unsigned long long>(seed),
              summary.c_str());
  RecordProperty("outcomes", summary);
  if (failures == 0) fs::remove_all(dir);
}

}  // namespace
