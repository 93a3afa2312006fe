// SPDX-License-Identifier: MIT
#include "core/exec/memory_space.hpp"

#include <sys/mman.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <new>
#include <unordered_set>
#include <utility>

namespace ctrfe::exec {

namespace {

constexpr std::size_t kAlignment = 64;

std::size_t round_up(std::size_t n, std::size_t to) { return (n + to - 1) / to * to; }

std::size_t page_size() {
  static const auto page = static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
  return page;
}

/// One checked allocation: [base, base + mapped) mapped, the last page a guard page (never
/// accessible), the values at the end of the accessible part so that an overrun hits the guard.
struct CheckedRegion {
  char* base = nullptr;
  std::size_t accessible = 0;  // bytes before the guard page
  std::size_t mapped = 0;
};

/// The live checked allocations and how many scopes hold device access. Only the checked device
/// takes this lock: the host build's dispatches never do.
struct Registry {
  std::mutex mutex;
  std::unordered_set<const CheckedRegion*> regions;
  int open_scopes = 0;
};
Registry& registry() {
  static Registry* r = new Registry;  // never destroyed: Views may outlive static destruction
  return *r;
}

std::atomic<bool> g_checked{false};
std::atomic<long> g_live_checked{0};  // checked regions alive, whatever the mode is now
thread_local int t_kernel_depth = 0;

void protect(const CheckedRegion& r, int prot) {
  if (r.accessible > 0 && mprotect(r.base, r.accessible, prot) != 0) {
    std::perror("ctrfe: mprotect of checked device memory");
    std::abort();
  }
}

}  // namespace

bool checked_device() { return g_checked.load(std::memory_order_relaxed); }
bool in_kernel() { return t_kernel_depth > 0; }

namespace detail {

void set_checked_device(bool on) { g_checked.store(on, std::memory_order_relaxed); }

void abort_with(const char* message) {
  std::fprintf(stderr, "ctrfe: %s\n", message);
  std::fflush(stderr);
  std::abort();
}

void kernel_abort(const char* what, const char* file, unsigned line) {
  char message[512];
  std::snprintf(message, sizeof message, "%s at %s:%u", what, file, line);
  abort_with(message);
}

KernelScope::KernelScope() { ++t_kernel_depth; }
KernelScope::~KernelScope() { --t_kernel_depth; }

void view_allocated_in_kernel(const char* label) {
  char message[256];
  std::snprintf(message, sizeof message, "View '%s' allocated inside a kernel", label);
  abort_with(message);
}

Allocation allocate(std::size_t bytes, bool device) {
  if (!(device && checked_device())) {
    const std::size_t n = round_up(bytes == 0 ? 1 : bytes, kAlignment);
    void* p = std::aligned_alloc(kAlignment, n);
    if (p == nullptr) throw std::bad_alloc();
    std::memset(p, 0, n);
    return {std::shared_ptr<void>(p, [](void* q) { std::free(q); }), false};
  }
  auto* region = new CheckedRegion;
  region->accessible = round_up(bytes == 0 ? 1 : bytes, page_size());
  region->mapped = region->accessible + page_size();
  void* p = mmap(nullptr, region->mapped, PROT_NONE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (p == MAP_FAILED) {
    delete region;
    throw std::bad_alloc();
  }
  region->base = static_cast<char*>(p);
  char* data = region->base + region->accessible - round_up(bytes, kAlignment);
  {
    Registry& reg = registry();
    std::lock_guard lock(reg.mutex);
    reg.regions.insert(region);
    g_live_checked.fetch_add(1, std::memory_order_relaxed);
    if (reg.open_scopes > 0) protect(*region, PROT_READ | PROT_WRITE);
  }
  // The control block's pointer is the data; the region rides in the deleter.
  std::shared_ptr<void> owner(data, [region](void*) {
    Registry& reg = registry();
    {
      std::lock_guard lock(reg.mutex);
      reg.regions.erase(region);
      g_live_checked.fetch_sub(1, std::memory_order_relaxed);
    }
    munmap(region->base, region->mapped);
    delete region;
  });
  return {std::move(owner), true};
}

// Active while any checked region lives (even after the mode was switched off, so that those
// regions stay reachable by kernels); otherwise one relaxed load and nothing else.
DeviceAccess::DeviceAccess() : active_(g_live_checked.load(std::memory_order_relaxed) > 0) {
  if (!active_) return;
  Registry& reg = registry();
  std::lock_guard lock(reg.mutex);
  if (reg.open_scopes++ == 0)
    for (const CheckedRegion* r : reg.regions) protect(*r, PROT_READ | PROT_WRITE);
}

DeviceAccess::~DeviceAccess() {
  if (!active_) return;
  Registry& reg = registry();
  std::lock_guard lock(reg.mutex);
  if (--reg.open_scopes == 0)
    for (const CheckedRegion* r : reg.regions) protect(*r, PROT_NONE);
}

}  // namespace detail
}  // namespace ctrfe::exec
