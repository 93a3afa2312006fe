// SPDX-License-Identifier: MIT
#pragma once
/// @file kernel.hpp
/// Kernel bodies, written so that a device compiler could build them:
///
///   exec::parallel_for("blas::axpy", policy, CTRFE_LAMBDA(a, x, y)(std::size_t i) {
///     y(i) += a * x(i);
///   });
///
/// CTRFE_LAMBDA(names...) is a lambda that captures exactly the named variables, by value (as
/// KOKKOS_LAMBDA's [=]), each through exec::capture, which admits only what a device can hold:
/// Views of DeviceSpace and plain values (arithmetic and enum types, fixed-size Eigen matrices,
/// std::array of those, and structs that declare `static constexpr bool kernel_value = true`
/// and are trivially copyable). So these fail to compile, as they would fail on a GPU:
/// - capturing a std::vector, an Eigen::VectorXd, a std::string or a HostSpace View;
/// - capturing a pointer or a reference (host memory behind it) or `this` (never named);
/// - using a variable the list does not name (no default capture).
/// Polymorphic types are not trivially copyable, so no virtual call reaches a kernel through a
/// capture. The body runs inside a noexcept call: an exception thrown in it terminates (a kernel
/// reports errors through its Views, or aborts with kernel_abort). What C++ cannot check at
/// compile time — a kernel body that allocates, calls a global, or throws — the checked device
/// and the tests' allocation guard catch at run time (docs/execution.md).
///
/// A dispatch (parallel.hpp) takes only such a kernel; host work over host data (an FCL query, a
/// kinematic sweep) is a host task, exec::host_parallel_for, which takes any callable.

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <type_traits>
#include <utility>

#include "core/exec/view.hpp"

/// The annotation a device compiler needs on a kernel lambda; nothing on the host.
#if defined(__CUDACC__) || defined(__HIPCC__)
#define CTRFE_DEVICE_FUNCTION __host__ __device__
#else
#define CTRFE_DEVICE_FUNCTION
#endif

/// CTRFE_SIMD_SUM(s0, s1) before a loop of sums into s0, s1: lets the compiler split each sum
/// over the vector lanes and add the lanes at the end (OpenMP's `simd reduction`, the one
/// reassociation it may do; without it a reduction runs as one chain of dependent additions).
/// The result then depends on the vector width the build targets (fixed per build, as FMA
/// contraction is), never on the thread count. Nothing where a device compiler builds: a GPU
/// thread runs the loop as written.
#if defined(__CUDACC__) || defined(__HIPCC__) || !defined(_OPENMP)
#define CTRFE_SIMD_SUM(...)
#else
#define CTRFE_PRAGMA(text) _Pragma(#text)
#define CTRFE_SIMD_SUM(...) CTRFE_PRAGMA(omp simd reduction(+ : __VA_ARGS__))
#endif

namespace ctrfe::exec {

/// Plain values a kernel may capture (see the file comment); specialise for more.
template <class T>
struct is_kernel_value : std::bool_constant<std::is_arithmetic_v<T> || std::is_enum_v<T>> {};
template <class T, std::size_t N>
struct is_kernel_value<std::array<T, N>> : is_kernel_value<T> {};
template <class S, int R, int C, int O, int MR, int MC>
struct is_kernel_value<Eigen::Matrix<S, R, C, O, MR, MC>>
    : std::bool_constant<R != Eigen::Dynamic && C != Eigen::Dynamic && is_kernel_value<S>::value> {
};
template <class T>
requires(std::is_class_v<T>&& T::kernel_value) struct is_kernel_value<T>
    : std::is_trivially_copyable<T> {
};

template <class T>
inline constexpr bool is_device_view_v = false;
template <class D, class L>
inline constexpr bool is_device_view_v<View<D, L, DeviceSpace>> = true;

/// What a kernel may capture: a DeviceSpace View, a plain value, or a std::array of either.
template <class T>
struct is_kernel_capturable : std::bool_constant<is_device_view_v<T> || is_kernel_value<T>::value> {
};
template <class T, std::size_t N>
struct is_kernel_capturable<std::array<T, N>> : is_kernel_capturable<T> {};
template <class T>
inline constexpr bool is_kernel_capturable_v = is_kernel_capturable<std::remove_cv_t<T>>::value;

/// The gate of CTRFE_LAMBDA's captures: returns its argument, or fails to compile.
template <class T>
constexpr const T& capture(const T& value) {
  static_assert(!is_view_v<T> || is_device_view_v<std::remove_cv_t<T>>,
                "a kernel may not capture a HostSpace View: deep_copy it into a DeviceSpace View");
  static_assert(is_view_v<T> || is_kernel_capturable_v<T>,
                "a kernel captures only DeviceSpace Views and plain values (arithmetic, enum, "
                "fixed-size Eigen, std::array, structs marked kernel_value): no containers, "
                "pointers or references to host data; put it in a View");
  return value;
}

/// A kernel body made by CTRFE_LAMBDA; dispatches take only these.
template <class F>
struct Kernel {
  F body;
};

template <class T>
inline constexpr bool is_kernel_v = false;
template <class F>
inline constexpr bool is_kernel_v<Kernel<F>> = true;

namespace detail {
struct KernelMark {};
template <class F>
Kernel<std::decay_t<F>> operator|(KernelMark, F&& f) {
  return {std::forward<F>(f)};
}

// CTRFE_LAMBDA's capture list: each name n becomes `n = ::ctrfe::exec::capture(n)` (up to 24).
#define CTRFE_DETAIL_CAP(n) n = ::ctrfe::exec::capture(n)
#define CTRFE_DETAIL_FE1(m, a) m(a)
#define CTRFE_DETAIL_FE2(m, a, ...) m(a), CTRFE_DETAIL_FE1(m, __VA_ARGS__)
#define CTRFE_DETAIL_FE3(m, a, ...) m(a), CTRFE_DETAIL_FE2(m, __VA_ARGS__)
#define CTRFE_DETAIL_FE4(m, a, ...) m(a), CTRFE_DETAIL_FE3(m, __VA_ARGS__)
#define CTRFE_DETAIL_FE5(m, a, ...) m(a), CTRFE_DETAIL_FE4(m, __VA_ARGS__)
#define CTRFE_DETAIL_FE6(m, a, ...) m(a), CTRFE_DETAIL_FE5(m, __VA_ARGS__)
#define CTRFE_DETAIL_FE7(m, a, ...) m(a), CTRFE_DETAIL_FE6(m, __VA_ARGS__)
#define CTRFE_DETAIL_FE8(m, a, ...) m(a), CTRFE_DETAIL_FE7(m, __VA_ARGS__)
#define CTRFE_DETAIL_FE9(m, a, ...) m(a), CTRFE_DETAIL_FE8(m, __VA_ARGS__)
#define CTRFE_DETAIL_FE10(m, a, ...) m(a), CTRFE_DETAIL_FE9(m, __VA_ARGS__)
#define CTRFE_DETAIL_FE11(m, a, ...) m(a), CTRFE_DETAIL_FE10(m, __VA_ARGS__)
#define CTRFE_DETAIL_FE12(m, a, ...) m(a), CTRFE_DETAIL_FE11(m, __VA_ARGS__)
#define CTRFE_DETAIL_FE13(m, a, ...) m(a), CTRFE_DETAIL_FE12(m, __VA_ARGS__)
#define CTRFE_DETAIL_FE14(m, a, ...) m(a), CTRFE_DETAIL_FE13(m, __VA_ARGS__)
#define CTRFE_DETAIL_FE15(m, a, ...) m(a), CTRFE_DETAIL_FE14(m, __VA_ARGS__)
#define CTRFE_DETAIL_FE16(m, a, ...) m(a), CTRFE_DETAIL_FE15(m, __VA_ARGS__)
#define CTRFE_DETAIL_FE17(m, a, ...) m(a), CTRFE_DETAIL_FE16(m, __VA_ARGS__)
#define CTRFE_DETAIL_FE18(m, a, ...) m(a), CTRFE_DETAIL_FE17(m, __VA_ARGS__)
#define CTRFE_DETAIL_FE19(m, a, ...) m(a), CTRFE_DETAIL_FE18(m, __VA_ARGS__)
#define CTRFE_DETAIL_FE20(m, a, ...) m(a), CTRFE_DETAIL_FE19(m, __VA_ARGS__)
#define CTRFE_DETAIL_FE21(m, a, ...) m(a), CTRFE_DETAIL_FE20(m, __VA_ARGS__)
#define CTRFE_DETAIL_FE22(m, a, ...) m(a), CTRFE_DETAIL_FE21(m, __VA_ARGS__)
#define CTRFE_DETAIL_FE23(m, a, ...) m(a), CTRFE_DETAIL_FE22(m, __VA_ARGS__)
#define CTRFE_DETAIL_FE24(m, a, ...) m(a), CTRFE_DETAIL_FE23(m, __VA_ARGS__)
#define CTRFE_DETAIL_PICK(_1, _2, _3, _4, _5, _6, _7, _8, _9, _10, _11, _12, _13, _14, _15, _16, \
                          _17, _18, _19, _20, _21, _22, _23, _24, name, ...)                     \
  name
#define CTRFE_DETAIL_FOR_EACH(m, ...)                                                           \
  CTRFE_DETAIL_PICK(__VA_ARGS__, CTRFE_DETAIL_FE24, CTRFE_DETAIL_FE23, CTRFE_DETAIL_FE22,       \
                    CTRFE_DETAIL_FE21, CTRFE_DETAIL_FE20, CTRFE_DETAIL_FE19, CTRFE_DETAIL_FE18, \
                    CTRFE_DETAIL_FE17, CTRFE_DETAIL_FE16, CTRFE_DETAIL_FE15, CTRFE_DETAIL_FE14, \
                    CTRFE_DETAIL_FE13, CTRFE_DETAIL_FE12, CTRFE_DETAIL_FE11, CTRFE_DETAIL_FE10, \
                    CTRFE_DETAIL_FE9, CTRFE_DETAIL_FE8, CTRFE_DETAIL_FE7, CTRFE_DETAIL_FE6,     \
                    CTRFE_DETAIL_FE5, CTRFE_DETAIL_FE4, CTRFE_DETAIL_FE3, CTRFE_DETAIL_FE2,     \
                    CTRFE_DETAIL_FE1)                                                           \
  (m, __VA_ARGS__)
}  // namespace detail
}  // namespace ctrfe::exec

/// A kernel lambda capturing the named variables by value, each checked by exec::capture; the
/// parameter list and body follow: CTRFE_LAMBDA(a, x)(std::size_t i) { ... }.
#define CTRFE_LAMBDA(...)               \
  ::ctrfe::exec::detail::KernelMark{} | \
      [__VA_OPT__(CTRFE_DETAIL_FOR_EACH(CTRFE_DETAIL_CAP, __VA_ARGS__))] CTRFE_DEVICE_FUNCTION
