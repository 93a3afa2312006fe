// SPDX-License-Identifier: MIT
// Linked into the test programs of the execution layer, the kernels and the solvers: replaces
// the global operator new so that any heap allocation made on a thread that is running a kernel
// body aborts, naming the size. That is the run-time half of "kernel bodies allocate nothing"
// (a std::vector, a dynamic Eigen temporary, a growing std::string); the compile-time half is
// CTRFE_LAMBDA's capture check. [new.delete.single]: a program may replace these.
#include <cstdio>
#include <cstdlib>
#include <new>

#include "core/exec/memory_space.hpp"

namespace {
[[noreturn]] void allocation_in_kernel(std::size_t bytes) {
  std::fprintf(stderr, "ctrfe: heap allocation of %zu bytes inside a kernel\n", bytes);
  std::fflush(stderr);
  std::abort();
}
void* allocate(std::size_t bytes) {
  if (ctrfe::exec::in_kernel()) allocation_in_kernel(bytes);
  if (void* p = std::malloc(bytes == 0 ? 1 : bytes)) return p;
  throw std::bad_alloc();
}
void* allocate_aligned(std::size_t bytes, std::align_val_t align) {
  if (ctrfe::exec::in_kernel()) allocation_in_kernel(bytes);
  const auto a = static_cast<std::size_t>(align);
  if (void* p = std::aligned_alloc(a, (bytes + a - 1) / a * a)) return p;
  throw std::bad_alloc();
}
}  // namespace

void* operator new(std::size_t bytes) { return allocate(bytes); }
void* operator new[](std::size_t bytes) { return allocate(bytes); }
void* operator new(std::size_t bytes, std::align_val_t a) { return allocate_aligned(bytes, a); }
void* operator new[](std::size_t bytes, std::align_val_t a) { return allocate_aligned(bytes, a); }
// The nothrow forms too: every form a program can reach must come from here, or a sanitizer sees
// its own operator new paired with this file's free (alloc-dealloc-mismatch).
void* operator new(std::size_t bytes, const std::nothrow_t&) noexcept {
  try {
    return allocate(bytes);
  } catch (const std::bad_alloc&) {
    return nullptr;
  }
}
void* operator new[](std::size_t bytes, const std::nothrow_t& tag) noexcept {
  return operator new(bytes, tag);
}
void* operator new(std::size_t bytes, std::align_val_t a, const std::nothrow_t&) noexcept {
  try {
    return allocate_aligned(bytes, a);
  } catch (const std::bad_alloc&) {
    return nullptr;
  }
}
void* operator new[](std::size_t bytes, std::align_val_t a, const std::nothrow_t& tag) noexcept {
  return operator new(bytes, a, tag);
}
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
