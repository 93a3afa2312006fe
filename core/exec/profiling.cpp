// SPDX-License-Identifier: MIT
#include "core/exec/profiling.hpp"

#include <algorithm>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>

namespace ctrfe::exec::profiling {

namespace detail {
std::atomic<bool> g_enabled{false};
}

namespace {

struct Totals {
  double seconds = 0.0;
  long calls = 0;
};

/// One thread's kernel records: a small open-addressing table keyed by label address (the same
/// text at two addresses makes two slots, merged by name when read). Only its
/// own thread writes it; readers lock `mutex`, which the owner takes only to insert a new label.
struct ThreadTable {
  static constexpr std::size_t kSlots = 512;  // power of two; more labels go to `overflow`
  struct Slot {
    const char* label = nullptr;
    Totals totals;
  };
  std::mutex mutex;
  Slot slots[kSlots];
  std::map<std::string, Totals> overflow;  // labels past the table's probe reach
  std::map<std::string, Totals> phases;

  void add(const char* label, double seconds) {
    std::size_t h = (reinterpret_cast<std::uintptr_t>(label) >> 3) & (kSlots - 1);
    for (std::size_t probe = 0; probe < kSlots / 8; ++probe, h = (h + 1) & (kSlots - 1)) {
      Slot& s = slots[h];
      if (s.label == label) {
        s.totals.seconds += seconds;
        ++s.totals.calls;
        return;
      }
      if (s.label == nullptr) {
        std::lock_guard lock(mutex);  // first call of this label on this thread
        s.label = label;
        s.totals = {seconds, 1};
        return;
      }
    }
    std::lock_guard lock(mutex);
    Totals& t = overflow[label];
    t.seconds += seconds;
    ++t.calls;
  }
};

/// Every thread's table, alive for the program (threads of the OpenMP pool come and go rarely).
struct Registry {
  std::mutex mutex;
  std::vector<std::shared_ptr<ThreadTable>> tables;
};
Registry& registry() {
  static Registry* r = new Registry;
  return *r;
}

ThreadTable& my_table() {
  thread_local std::shared_ptr<ThreadTable> table = [] {
    auto t = std::make_shared<ThreadTable>();
    std::lock_guard lock(registry().mutex);
    registry().tables.push_back(t);
    return t;
  }();
  return *table;
}

// Regions nest per thread: a phase opened inside a parallel task belongs to that task's path.
thread_local std::vector<std::string> t_region_stack;

std::vector<Record> sorted(const std::map<std::string, Totals>& table) {
  std::vector<Record> out;
  for (const auto& [name, t] : table) out.push_back({name, t.seconds, t.calls});
  std::stable_sort(out.begin(), out.end(),
                   [](const Record& a, const Record& b) { return a.seconds > b.seconds; });
  return out;
}

void merge(std::map<std::string, Totals>& into, const std::string& name, const Totals& t) {
  Totals& m = into[name];
  m.seconds += t.seconds;
  m.calls += t.calls;
}

}  // namespace

void set_enabled(bool on) { detail::g_enabled.store(on, std::memory_order_relaxed); }

void record_kernel(const char* label, double seconds) { my_table().add(label, seconds); }

void record_phase(const std::string& path, double seconds) {
  ThreadTable& t = my_table();
  std::lock_guard lock(t.mutex);
  Totals& p = t.phases[path];
  p.seconds += seconds;
  ++p.calls;
}

std::vector<Record> kernel_records() {
  std::map<std::string, Totals> all;
  std::lock_guard lock(registry().mutex);
  for (const auto& t : registry().tables) {
    std::lock_guard table_lock(t->mutex);
    for (const auto& s : t->slots)
      if (s.label) merge(all, s.label, s.totals);
    for (const auto& [name, totals] : t->overflow) merge(all, name, totals);
  }
  return sorted(all);
}

std::vector<Record> phase_records() {
  std::map<std::string, Totals> all;
  std::lock_guard lock(registry().mutex);
  for (const auto& t : registry().tables) {
    std::lock_guard table_lock(t->mutex);
    for (const auto& [name, totals] : t->phases) merge(all, name, totals);
  }
  return sorted(all);
}

void reset() {
  std::lock_guard lock(registry().mutex);
  for (const auto& t : registry().tables) {
    std::lock_guard table_lock(t->mutex);
    for (auto& s : t->slots) s = {};
    t->overflow.clear();
    t->phases.clear();
  }
}

ScopedRegion::ScopedRegion(const char* name) : active_(enabled()) {
  if (!active_) return;
  t_region_stack.push_back(t_region_stack.empty() ? std::string(name)
                                                  : t_region_stack.back() + "/" + name);
  start_ = std::chrono::steady_clock::now();
}

ScopedRegion::~ScopedRegion() {
  if (!active_) return;
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  record_phase(t_region_stack.back(), s);
  t_region_stack.pop_back();
}

}  // namespace ctrfe::exec::profiling
