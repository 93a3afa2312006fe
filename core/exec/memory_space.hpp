// SPDX-License-Identifier: MIT
#pragma once
/// @file memory_space.hpp
/// Memory spaces, Kokkos-style: where a View's values live.
/// - HostSpace: the host's memory; only host code touches it (a kernel may not capture it).
/// - DeviceSpace: the memory kernels work on. On a GPU it would be the device's; in this host
///   build it is host memory, except when the *checked device* is on (initialize's
///   `checked_device`): then every DeviceSpace allocation is an mmap'd region kept PROT_NONE while
///   no dispatch runs, so any host access to device data outside a kernel or a deep_copy faults
///   (SIGSEGV) instead of silently working as it would here and failing on a GPU. A guard page
///   after each allocation also faults on overruns. This is how the tests prove, on a machine
///   without a GPU, that the host reaches device data only through create_mirror_view/deep_copy.
///
/// The checked device costs two mprotect calls per live allocation per dispatch: a test mode,
/// never the default.

#include <cstddef>
#include <memory>

namespace ctrfe::exec {

struct HostSpace {
  static constexpr const char* name() { return "Host"; }
};
struct DeviceSpace {
  static constexpr const char* name() { return "Device"; }
};

template <class M>
inline constexpr bool is_memory_space_v =
    std::is_same_v<M, HostSpace> || std::is_same_v<M, DeviceSpace>;

/// Whether new DeviceSpace allocations are checked (protected outside dispatches).
bool checked_device();

namespace detail {

/// A View's memory: shared ownership of the bytes, and whether they are checked device memory
/// (then host code outside a dispatch or deep_copy may not touch them).
struct Allocation {
  std::shared_ptr<void> owner;
  bool checked = false;
};

/// `bytes` of zeroed memory, 64-byte aligned: checked device memory when `device` and the checked
/// device is on, host memory otherwise. The deleter frees or unmaps it. (A View checks that it is
/// not constructed in a kernel before it gets here: view_label.)
Allocation allocate(std::size_t bytes, bool device);

/// Makes every checked allocation readable and writable for the scope: the outermost one opens,
/// its end protects again. Dispatches and deep_copy hold one; nothing else should.
class DeviceAccess {
 public:
  DeviceAccess();
  ~DeviceAccess();
  DeviceAccess(const DeviceAccess&) = delete;
  DeviceAccess& operator=(const DeviceAccess&) = delete;

 private:
  bool active_;
};

/// Turns the checked device on or off for allocations made from now on (initialize's job).
void set_checked_device(bool on);

/// Marks the calling thread as running a kernel body for the scope (each thread of a dispatch
/// holds one): a View allocated there aborts, and tests that replace operator new use
/// in_kernel() to abort on any heap allocation in a kernel.
class KernelScope {
 public:
  KernelScope();
  ~KernelScope();
  KernelScope(const KernelScope&) = delete;
  KernelScope& operator=(const KernelScope&) = delete;
};

}  // namespace detail

/// True on a thread that is running a kernel body.
bool in_kernel();

namespace detail {
/// Prints "ctrfe: <message>" on stderr and aborts: the one error path of code that may not throw.
[[noreturn]] void abort_with(const char* message);
/// Prints "ctrfe: View '<label>' allocated inside a kernel" and aborts.
[[noreturn]] void view_allocated_in_kernel(const char* label);
/// Prints "ctrfe: <what> at <file>:<line>" and aborts: the kernel-side error path (a kernel may
/// not throw; a GPU kernel could not).
[[noreturn]] void kernel_abort(const char* what, const char* file, unsigned line);

}  // namespace detail
}  // namespace ctrfe::exec
